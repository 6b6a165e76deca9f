"""Writing results: timeseries.csv, events.csv, summary.json (SI), in US or SI columns."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .result import SERIES_QUANTITIES
from .units import column_suffix, si_factor

_QUANTITY_NAME_ALIASES = {"acceleration": "acceleration"}


def series_table(result, units: str = "si") -> tuple[list[str], list[np.ndarray]]:
    """Column names with unit suffixes and the converted columns.

    SI: ``time_s, lift_m, velocity_m_s, acceleration_m_s2, pressure_pa,
    valve_flow_m3_s, flow_area_m2, ...``; US: ``lift_in, velocity_in_s,
    pressure_psi, valve_flow_gpm, flow_area_in2, ...``.
    """
    names, cols = [], []
    for key, arr in result.series.items():
        base = key.split("__")[0]
        quantity = SERIES_QUANTITIES.get(key) or _guess_quantity(key)
        if quantity is None:
            names.append(key)
            cols.append(np.asarray(arr).astype(int) if arr.dtype == bool else np.asarray(arr))
            continue
        names.append(f"{base}_{column_suffix(quantity, units)}")
        cols.append(np.asarray(arr, float) * si_factor(quantity, units))
    return names, cols


def _guess_quantity(key: str) -> str | None:
    for stem, q in (("lift", "length"), ("velocity", "velocity"), ("acceleration", "acceleration"),
                    ("pressure", "pressure"), ("flow_area", "area"), ("flow", "flow")):
        if key.startswith(stem) or key.endswith(stem) or f"_{stem}" in key:
            return q
    return None


def write_timeseries(result, path: Path, units: str = "si") -> None:
    names, cols = series_table(result, units)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for row in zip(*cols):
            w.writerow([f"{v:.10g}" if isinstance(v, (float, np.floating)) else int(v) for v in row])


def write_events(result, path: Path, units: str = "si") -> None:
    fv, fl, fp = si_factor("velocity", units), si_factor("length", units), si_factor("pressure", units)
    sv, sl, sp = column_suffix("velocity", units), column_suffix("length", units), column_suffix("pressure", units)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "kind", "body", "contact", f"velocity_before_{sv}", f"velocity_after_{sv}",
                    f"lift_{sl}", f"pressure_{sp}"])
        for e in result.events:
            w.writerow([f"{e.time:.12g}", e.kind, e.body, e.contact, f"{e.velocity_before * fv:.10g}",
                        f"{e.velocity_after * fv:.10g}", f"{e.lift * fl:.10g}", f"{e.pressure * fp:.10g}"])


def json_ready(obj):
    """``obj`` with numpy scalars as Python numbers, non-finite floats as None, keys as str."""
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_summary(summary: dict, path: Path) -> None:
    path.write_text(json.dumps(json_ready(summary), indent=2) + "\n")


def write_all(result, outdir: Path, units: str = "si", plot: bool = True, plot_worker=None) -> list[Path]:
    """Write the four result files (the summary before the plot is drawn)."""
    files, finish = start_writing(result, outdir, units, plot, plot_worker)
    finish()
    return files


def start_writing(result, outdir: Path, units: str = "si", plot: bool = True, plot_worker=None):
    """Write the CSV and JSON files and hand the plot to ``plot_worker``, if any.

    Returns ``(files, finish)``: call ``finish()`` to wait for the plot. A
    :class:`reliefsim.plotting.worker.PlotWorker` draws it in its own process
    meanwhile; if it cannot, ``finish`` draws it here, so it is never lost.
    """
    outdir = Path(outdir)
    files = [outdir / "timeseries.csv", outdir / "events.csv", outdir / "summary.json"]
    png = outdir / "plot.png"
    submitted = plot and plot_worker is not None and plot_worker.submit(result, png, units)
    write_timeseries(result, files[0], units)
    write_events(result, files[1], units)
    write_summary(result.summary, files[2])
    if not plot:
        if plot_worker is not None:
            plot_worker.cancel()
        return files, lambda: None
    files.append(png)

    def finish():
        if not (submitted and plot_worker.wait()):
            from .plotting.transient import plot_transient

            plot_transient(result, png, units=units)

    return files, finish


def write_markdown_and_json(outdir: Path, stem: str, markdown: str, data) -> list[Path]:
    """``stem.md`` and ``stem.json`` (via :func:`json_ready`) in ``outdir``."""
    outdir = Path(outdir)
    md, js = outdir / f"{stem}.md", outdir / f"{stem}.json"
    md.write_text(markdown)
    js.write_text(json.dumps(json_ready(data), indent=1))
    return [md, js]
