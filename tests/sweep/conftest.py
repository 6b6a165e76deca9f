from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RUN1 = ROOT / "scenarios" / "thesis-run1.toml"


@pytest.fixture
def write_sweep(tmp_path):
    """Write a sweep file in tmp_path whose base scenario is thesis Run 1 (by absolute path)."""

    def write(body: str, name: str = "s.toml") -> Path:
        p = tmp_path / name
        p.write_text(f'scenario = "{RUN1.as_posix()}"\n' + textwrap.dedent(body))
        return p

    return write
