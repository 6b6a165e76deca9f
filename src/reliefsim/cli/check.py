"""``reliefsim check``: validate a scenario and show its resolved parameters."""

from __future__ import annotations

from pathlib import Path
from typing import List

import typer

from .common import load


def register(app: typer.Typer) -> None:
    @app.command("check")
    def check(
        scenario: Path = typer.Argument(..., help="Scenario TOML file."),
        sets: List[str] = typer.Option([], "--set", help="Override a key, as for run."),
    ) -> None:
        """Validate a scenario and print every resolved parameter in SI and US units."""
        sc = load(scenario, sets)
        from rich.console import Console
        from rich.table import Table

        from ..report.parameters import parameter_rows

        table = Table(title=f"{sc.label}: valid ({sc.valve.type} valve)", header_style="bold")
        for col in ("key", "SI", "US customary", "meaning"):
            table.add_column(col, overflow="fold")
        for key, si, us, meaning in parameter_rows(sc):
            table.add_row(key, si, us, meaning)
        Console().print(table)
