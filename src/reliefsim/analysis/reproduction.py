"""Reproduction of the thesis's computer runs, Tables 3–7, cell by cell.

Each run is the program of fig. 28 (:mod:`reliefsim.solvers.legacy`) with the
inputs of ch. V; Tables 4 and 7 use the reconstructed program versions
:data:`~reliefsim.solvers.legacy.RUN1A` and :data:`~reliefsim.solvers.legacy.RUN3`.
Every printed cell is compared with the computed value at the printing
tolerance (:data:`TOLERANCES`); a cell outside it is classified as one of the
transcription errors listed in the package's ``data/thesis/NOTES.md`` or as a
real mismatch. :func:`legacy_vs_exact` sets Run 1 beside the event-exact
solver and puts numbers on each difference.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..solvers.legacy import (FIG28, GPM, INCH, LBF, PSI, RUN1A, RUN3, LegacyResult, Variant, run_legacy,
                              variant_dict)

#: table columns: CSV name -> (legacy table key, label, unit)
COLUMN_INFO = {
    "travel_in": ("XE", "travel", "in"),
    "velocity_in_per_s": ("VEL", "velocity", "in/s"),
    "accel_in_per_s2": ("ACC", "acceleration", "in/s²"),
    "pressure_psi": ("P", "pressure", "psi"),
    "flow_gpm": ("Q", "flow", "GPM"),
    "flow_area_in2": ("ARFLO", "flow area", "in²"),
}
#: printing tolerance of each column: absolute, or (relative, absolute floor) for the acceleration
TOLERANCES: dict[str, Any] = {
    "travel_in": 1e-4,
    "velocity_in_per_s": 0.01,
    "accel_in_per_s2": (0.002, 2.0),
    "pressure_psi": 0.1,
    "flow_gpm": 0.002,
    "flow_area_in2": 1e-4,
}
#: NOTES.md column words -> CSV column
NOTE_COLUMNS = {"travel": "travel_in", "velocity": "velocity_in_per_s", "accel.": "accel_in_per_s2",
                "pressure": "pressure_psi", "flow": "flow_gpm", "flow area": "flow_area_in2"}

TRANSCRIPTION = "transcription error"
MISMATCH = "mismatch"


@dataclass(frozen=True)
class TableSpec:
    """One of the thesis's run tables and the program run that should give it."""

    key: str
    number: int
    run: str
    csv: str
    scenario: str
    velocity: str
    variant: Variant
    reproduce: bool
    note: str = ""


TABLES: tuple[TableSpec, ...] = (
    TableSpec("table3", 3, "Run 1", "table3_run1.csv", "thesis-run1.toml", "eq43", FIG28, True,
              "the basic run, fig. 28 as printed"),
    TableSpec("table4", 4, "Run 1-A", "table4_run1a.csv", "thesis-run1.toml", "eq48", RUN1A, False,
              "reconstruction: fixed 0.0005 in trial step, the position is S (eq. 48)"),
    TableSpec("table5", 5, "Run 1-B", "table5_run1b.csv", "thesis-run1.toml", "eq49", FIG28, True,
              "fig. 28 with eq. 49"),
    TableSpec("table6", 6, "Run 2", "table6_run2_shorter_stroke.csv", "thesis-run2.toml", "eq43", FIG28, True,
              "XMAX = 0.029 in, rebound VEL = −.7·VEL"),
    TableSpec("table7", 7, "Run 3", "table7_run3_changed_spring_rate.csv", "thesis-run3.toml", "eq49", RUN3, False,
              "reconstruction: RATE = 500, fixed 0.0005 in step, first trial XS − DX, no ABS(S), eq. 49, "
              "rebound .9, printed after the rebound"),
)
BY_KEY = {t.key: t for t in TABLES}


# ---------------------------------------------------------------- data
def data_dir():
    """The package copy of the thesis data (``reliefsim/data/thesis``)."""
    return files("reliefsim") / "data" / "thesis"


def load_table(name: str) -> dict[str, np.ndarray]:
    """A transcribed table as columns of floats (thesis units), by CSV file name.

    >>> t = load_table("table3_run1.csv")
    >>> len(t["time_s"]), float(t["pressure_psi"][-1])
    (60, 766.81)
    """
    text = (data_dir() / name).read_text()
    rows = list(csv.reader(io.StringIO(text)))
    head, body = rows[0], [r for r in rows[1:] if r]
    out = {}
    for j, h in enumerate(head):
        try:
            out[h] = np.array([float(r[j]) for r in body])
        except ValueError:
            out[h] = np.array([r[j] for r in body])
    return out


def load_table_text(name: str) -> dict[str, list[str]]:
    """A transcribed table's cells as printed (strings), by CSV file name."""
    rows = [r for r in csv.reader(io.StringIO((data_dir() / name).read_text())) if r]
    return {h: [r[j] for r in rows[1:]] for j, h in enumerate(rows[0])}


def misread_hint(printed: str, computed: float, tol: float) -> str | None:
    """Whether a printed cell reads as the computed value with one digit (or the sign) misread.

    >>> misread_hint("726.27", 776.2779, 0.1)
    "one digit: '726.27' reads '776.27' (2 for 7)"
    >>> misread_hint("-14.1926", 14.1963, 0.01)
    'sign'
    >>> misread_hint("0.9847", 6.9677, 0.01) is None
    True
    """
    s = printed.strip()
    try:
        value = float(s)
    except ValueError:
        return None
    if abs(-value - computed) <= tol and value != 0.0:
        return "sign"
    for i, ch in enumerate(s):
        if not ch.isdigit():
            continue
        for d in "0123456789":
            if d == ch:
                continue
            cand = s[:i] + d + s[i + 1:]
            if abs(float(cand) - computed) <= tol:
                return f"one digit: {s!r} reads {cand!r} ({ch} for {d})"
    return None


@dataclass(frozen=True)
class KnownError:
    """A transcription error listed in NOTES.md."""

    table: int
    time: float
    column: str
    printed: float
    program: float | None
    text: str


def _first_number(text: str) -> float | None:
    m = re.search(r"[-+]?\d+(?:\.\d+)?", text.split("(")[0])
    return float(m.group()) if m else None


def _decimals(text: str) -> int:
    m = re.search(r"[-+]?\d+(?:\.(\d+))?", text.split("(")[0])
    return len(m.group(1) or "") if m else 0


def known_errors() -> list[KnownError]:
    """Parse the table of transcription errors in ``data/thesis/NOTES.md``.

    >>> errs = known_errors()
    >>> any(e.table == 3 and e.time == 0.003 and e.column == "pressure_psi" for e in errs)
    True
    """
    text = (data_dir() / "NOTES.md").read_text()
    section = text.split("## Transcription errors", 1)[-1]
    out: list[KnownError] = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5 or not cells[0].isdigit():
            continue
        table, time, cols, printed, program = cells
        names = [c.strip() for c in re.split(r",\s*(?=[a-z])", cols)]
        printed_v = [p.strip() for p in printed.split(",")]
        program_v = [p.strip() for p in program.split(",")] if len(names) > 1 else [program]
        for i, name in enumerate(names):
            col = NOTE_COLUMNS.get(name)
            if col is None:
                continue
            prog = program_v[i] if i < len(program_v) else ""
            out.append(KnownError(int(table), float(time), col, float(_first_number(printed_v[i])),
                                  _first_number(prog), prog))
    return out


def tolerance(column: str, printed: float) -> float:
    """Printing tolerance of one cell (thesis units).

    >>> tolerance("accel_in_per_s2", 8982.11), tolerance("accel_in_per_s2", 10.0), tolerance("flow_gpm", 1.0)
    (17.96422, 2.0, 0.002)
    """
    tol = TOLERANCES[column]
    if isinstance(tol, tuple):
        return max(tol[0] * abs(printed), tol[1])
    return tol


def _within(dev: float, tol: float) -> bool:
    return abs(dev) <= tol * (1 + 1e-9) + 1e-12


# ---------------------------------------------------------------- comparison
def compare_table(spec: TableSpec, result: LegacyResult, table: dict[str, np.ndarray] | None = None,
                  errors: list[KnownError] | None = None) -> dict[str, Any]:
    """Compare a legacy run with its transcribed table, cell by cell.

    Returns
    -------
    dict
        ``columns``: for each column the largest deviation (and its time),
        the largest deviation outside the listed transcription errors, the
        cells outside tolerance, how many of them are transcription errors
        and how many mismatches; ``cells``: every cell outside tolerance, and
        every listed error, with its classification; ``accepted``: all cells
        within tolerance except listed transcription errors.
    """
    table = load_table(spec.csv) if table is None else table
    text = load_table_text(spec.csv)
    errors = known_errors() if errors is None else errors
    listed = {(round(e.time, 6), e.column): e for e in errors if e.table == spec.number}
    n = len(table["time_s"])
    if len(result) < n:
        raise ValueError(f"{spec.key}: the run has {len(result)} rows, the table {n}")
    cells: list[dict] = []
    columns: dict[str, dict] = {}
    for col, (key, label, unit) in COLUMN_INFO.items():
        printed = table[col]
        computed = result.table[key][:n]
        dev = computed - printed
        i_max = int(np.argmax(np.abs(dev)))
        info = {"label": label, "unit": unit, "max_abs_deviation": float(abs(dev[i_max])),
                "max_at_time_s": float(table["time_s"][i_max]), "outside_tolerance": 0,
                "transcription_errors": 0, "mismatches": 0, "max_abs_deviation_unlisted": 0.0,
                "listed_within_tolerance": 0}
        for i in range(n):
            t = round(float(table["time_s"][i]), 6)
            tol = tolerance(col, printed[i])
            ok = _within(dev[i], tol)
            err = listed.get((t, col))
            if err is None:
                info["max_abs_deviation_unlisted"] = max(info["max_abs_deviation_unlisted"], float(abs(dev[i])))
            if ok and err is None:
                continue
            cell = {"time_s": float(table["time_s"][i]), "column": col, "printed": float(printed[i]),
                    "computed": float(computed[i]), "deviation": float(dev[i]), "tolerance": float(tol)}
            if ok:
                cell["classification"] = "listed in NOTES.md, within tolerance"
                info["listed_within_tolerance"] += 1
            else:
                info["outside_tolerance"] += 1
                if err is not None and _program_agrees(err, computed[i], tol):
                    cell["classification"] = TRANSCRIPTION
                    info["transcription_errors"] += 1
                else:
                    cell["classification"] = MISMATCH
                    info["mismatches"] += 1
                    hint = misread_hint(text[col][i], float(computed[i]), tol)
                    if hint:
                        cell["misread_hint"] = hint
                        info["mismatches_reading_as_misprints"] = info.get("mismatches_reading_as_misprints", 0) + 1
            if err is not None:
                cell["note"] = f"NOTES.md: printed {err.printed:g}, program gives {err.text}"
            cells.append(cell)
        columns[col] = info
    mism = [c for c in cells if c["classification"] == MISMATCH]
    return {
        "table": spec.number, "run": spec.run, "velocity": spec.velocity, "variant": variant_dict(spec.variant),
        "variant_text": spec.variant.describe(), "note": spec.note, "rows": n,
        "cells_compared": n * len(COLUMN_INFO),
        "cells_outside_tolerance": sum(c["outside_tolerance"] for c in columns.values()),
        "transcription_errors": sum(c["transcription_errors"] for c in columns.values()),
        "mismatches": len(mism),
        "mismatches_reading_as_misprints": sum(1 for c in mism if c.get("misread_hint")),
        "rows_fully_matching": int(n - len({c["time_s"] for c in mism})),
        "first_mismatch_time_s": min((c["time_s"] for c in mism), default=None),
        "acceptance_applies": spec.reproduce,
        "accepted": len(mism) == 0,
        "columns": columns, "cells": cells,
    }


def _program_agrees(err: KnownError, computed: float, tol: float) -> bool:
    """Whether the computed value is the one NOTES.md says the program gives."""
    if err.program is None:
        return False
    half_digit = 0.5 * 10.0 ** (-_decimals(err.text))
    return abs(computed - err.program) <= max(tol, half_digit) * (1 + 1e-9)


# ---------------------------------------------------------------- scenarios
def scenario_dir(explicit: str | Path | None = None) -> Path:
    """The directory with ``thesis-run1.toml`` … (``--scenarios``, ./scenarios, or the repository's).

    Raises
    ------
    InputError
        If none of them holds the thesis scenarios.
    """
    cands = [Path(explicit)] if explicit is not None else [
        Path.cwd() / "scenarios", Path(__file__).resolve().parents[3] / "scenarios"]
    for c in cands:
        if (c / "thesis-run1.toml").is_file():
            return c
    raise InputError("--scenarios", str(cands[0]), "needs a directory with thesis-run1.toml, thesis-run2.toml "
                     "and thesis-run3.toml")


def run_table(spec: TableSpec, scenarios: str | Path | None = None, steps: int | None = None) -> LegacyResult:
    """The legacy run behind one table (as many rows as the table)."""
    n = steps if steps is not None else len(load_table(spec.csv)["time_s"])
    return run_legacy(scenario_dir(scenarios) / spec.scenario, spec.velocity, spec.variant, steps=n)


def reproduce_tables(scenarios: str | Path | None = None, keys=None) -> tuple[dict, dict]:
    """Run and compare every table. Returns (comparisons by key, legacy results by key)."""
    errors = known_errors()
    comps, runs = {}, {}
    for spec in TABLES:
        if keys is not None and spec.key not in keys:
            continue
        table = load_table(spec.csv)
        res = run_table(spec, scenarios, len(table["time_s"]))
        runs[spec.key] = res
        comps[spec.key] = compare_table(spec, res, table, errors)
        comps[spec.key]["inputs"] = dict(res.inputs.__dict__)
    return comps, runs


# ---------------------------------------------------------------- legacy beside exact
def legacy_static_point(inp) -> dict[str, float]:
    """The legacy program's own steady point: AREA·P = FMTG + RATE·X and
    CFLOW·ARFLO(X)·sqrt(P) = PUMP (eqs. 39–40 with ACC = 0, P = PMTG), thesis units."""
    from scipy.optimize import brentq

    def gap(x):
        p = (inp.FMTG + inp.RATE * x) / inp.AREA
        return inp.CFLOW * (inp.C2 * x * x + inp.C1 * x) * math.sqrt(p) - inp.PUMP

    x = brentq(gap, 1e-12, inp.XMAX)
    return {"lift_in": x, "pressure_psi": (inp.FMTG + inp.RATE * x) / inp.AREA}


def _settles(sc, c: float, duration: float) -> tuple[bool, Any]:
    from ..simulation import simulate

    res = simulate(sc, valve__damping=f"{c!r} N*s/m", simulation__duration=f"{duration!r} s")
    s = res.series
    t, x = s["time"], s["lift"]
    late = t >= 0.5 * duration
    impacts_late = [e for e in res.events if e.kind.endswith("impact") and e.time >= 0.5 * duration]
    end = t >= 0.9 * duration
    xr = float(x[end].max() - x[end].min()) if end.any() else math.inf
    xm = float(np.mean(x[end])) if end.any() else 0.0
    ok = bool(late.any()) and not impacts_late and xm > 0 and xr <= 0.02 * xm
    return ok, res


def damping_to_settle(sc, duration: float = 0.2, hi: float = 200.0, rel: float = 0.02) -> float:
    """Smallest viscous damping [N·s/m] for which the exact run settles.

    *Settles*: within ``duration`` of the Run 1 transient, no impacts in its
    second half, and the lift range over its last 10 % at most 2 % of the
    mean lift there. Found by bisection to ``rel``.
    """
    lo = 0.0
    if _settles(sc, lo, duration)[0]:
        return 0.0
    if not _settles(sc, hi, duration)[0]:
        return math.nan
    while hi - lo > rel * hi:
        mid = 0.5 * (lo + hi)
        if _settles(sc, mid, duration)[0]:
            hi = mid
        else:
            lo = mid
    return hi


def flow_factors(inp, fluid_weight_density_lb_in3: float = 0.031, g: float = 386.4, cd: float = 0.6) -> dict:
    """The printed flow's factor 24.12 against the consistent ones [GPM per in²·sqrt(psi)]."""
    sqrt_2g_gamma = math.sqrt(2 * g / fluid_weight_density_lb_in3)
    return {
        "printed_factor": inp.CGPM,
        "program_consistent_factor": inp.CFLOW * 60.0 / 231.0,
        "cd_sqrt_2g_gamma": cd * sqrt_2g_gamma,
        "thesis_consistent_factor": cd * sqrt_2g_gamma * 60.0 / 231.0,
    }


def legacy_vs_exact(scenarios: str | Path | None = None, legacy: LegacyResult | None = None,
                    settle_duration: float = 0.2) -> tuple[dict, dict]:
    """Run 1 by the legacy program and by the exact solver, with the differences in numbers.

    Returns
    -------
    (dict, dict)
        The numbers (thesis units where the thesis gives them), and the runs
        for plotting: ``legacy``, ``exact`` (undamped), ``damped``.
    """
    from ..scenario.loader import load_scenario
    from ..simulation import simulate

    path = scenario_dir(scenarios) / "thesis-run1.toml"
    sc = load_scenario(path)
    leg = legacy if legacy is not None else run_legacy(sc, "eq43", FIG28)
    inp = leg.inputs
    tab = leg.table
    out: dict[str, Any] = {}

    # 1. the velocity that stays at 33.76 in/s while the lift does not move
    n = len(leg)
    last = slice(int(0.5 * n), n)
    xe = tab["XE"][last]
    out["velocity"] = {
        "final_velocity_in_s": float(tab["VEL"][-1]),
        "final_lift_in": float(tab["XE"][-1]),
        "lift_change_last_half_in": float(xe.max() - xe.min()),
        "time_window_s": [float(tab["T"][last][0]), float(tab["T"][-1])],
        "lift_rate_last_half_in_s": float((xe[-1] - xe[0]) / (tab["T"][-1] - tab["T"][last][0])),
        "final_S_in": float(tab["S"][-1]),
        "S_minus_XE_in": float(tab["S"][-1] - tab["XE"][-1]),
        "tolerance_in": inp.TOL,
        "final_acceleration_in_s2": float(tab["ACC"][-1]),
    }
    # 2. the flow factor
    ff = flow_factors(inp)
    q_printed = float(tab["Q"][-1])
    out["flow"] = dict(ff, final_printed_flow_gpm=q_printed,
                       pump_flow_gpm=inp.PUMP * 60.0 / 231.0,
                       final_flow_with_program_factor_gpm=q_printed * ff["program_consistent_factor"] / inp.CGPM,
                       final_flow_with_thesis_factor_gpm=q_printed * ff["thesis_consistent_factor"] / inp.CGPM,
                       printed_factor_low_by=1.0 - inp.CGPM / ff["program_consistent_factor"])
    # 3. the exact solver, undamped and damped
    exact = simulate(sc, simulation__output_step="0.05 ms")
    es = exact.summary
    t = exact.series["time"]
    win = t >= 0.7 * t[-1]
    out["exact_undamped"] = {
        "regime": es.get("regime"), "impacts": es.get("impacts"), "seat_impacts": es.get("seat_impacts"),
        "stop_impacts": es.get("stop_impacts"),
        "first_impact_time_s": es.get("first_impact_time_s"),
        "peak_pressure_psi": es["peak_pressure_pa"] / PSI,
        "final_window_pressure_psi": [float(exact.series["pressure"][win].min() / PSI),
                                      float(exact.series["pressure"][win].max() / PSI)],
        "final_window_lift_in": [float(exact.series["lift"][win].min() / INCH),
                                 float(exact.series["lift"][win].max() / INCH)],
        "dominant_frequency_hz": es.get("dominant_frequency_hz"),
        "legacy_peak_pressure_psi": float(tab["P"].max()),
    }
    c_min = damping_to_settle(sc, settle_duration)
    c_ref = 2.0 * c_min if c_min > 0 else c_min
    damped = simulate(sc, valve__damping=f"{c_ref!r} N*s/m", simulation__duration="0.3 s",
                      simulation__output_step="0.05 ms")
    ds = damped.summary
    out["exact_damped"] = {
        "settle_definition": (f"no impacts in the second half of a {settle_duration:g} s run and a lift range "
                              "over its last 10 % of at most 2 % of the mean lift"),
        "damping_to_settle_n_s_m": c_min,
        "damping_to_settle_lbf_s_in": c_min / (LBF / INCH),
        "damping_used_n_s_m": c_ref,
        "damping_used_lbf_s_in": c_ref / (LBF / INCH),
        "damping_ratio_used": c_ref / (2 * math.sqrt(sc.valve.spring_rate * sc.valve.mass)),
        "regime": ds.get("regime"),
        "final_pressure_psi": ds["final_pressure_pa"] / PSI,
        "final_lift_in": ds["final_lift_m"] / INCH,
        "final_flow_gpm": ds["final_valve_flow_m3_s"] / GPM,
        "peak_pressure_psi": ds["peak_pressure_pa"] / PSI,
        "thesis_pressure_psi": 766.81, "thesis_lift_in": 0.0342,
    }
    try:  # the linear stability threshold, if issue 4's analysis is available
        from .stability import analyze

        c_lin = analyze(sc).critical_damping_n_s_m
        out["exact_damped"]["linear_critical_damping_n_s_m"] = c_lin
        out["exact_damped"]["linear_critical_damping_lbf_s_in"] = (c_lin / (LBF / INCH)) if c_lin else None
    except Exception:  # pragma: no cover - optional
        pass
    lsp = legacy_static_point(inp)
    out["static"] = {
        "legacy_program_point": lsp,
        "legacy_run_final": {"pressure_psi": float(tab["P"][-1]), "lift_in": float(tab["XE"][-1])},
        "exact_model_point": _exact_static(sc),
        "area_coefficient_program": inp.C2, "area_coefficient_eq13": sc.valve.flow_area.c2,
        "flow_constant_program": inp.CFLOW,
        "flow_constant_exact_us": sc.valve.discharge_coefficient * math.sqrt(2.0 / sc.fluid.density)
        * math.sqrt(PSI) / INCH,
    }
    runs = {"legacy": leg, "exact": exact, "damped": damped}
    return out, runs


def _exact_static(sc) -> dict[str, float]:
    """Exact model's steady point at the pump flow (own force and flow balance)."""
    from ..analysis.bench import static_point

    x, p = static_point(sc, sc.circuit.pump.value)
    return {"lift_in": x / INCH, "pressure_psi": p / PSI}


# ---------------------------------------------------------------- report
def run_reproduction(scenarios: str | Path | None = None, exact: bool = True) -> tuple[dict, dict]:
    """Everything ``reliefsim reproduce`` reports: (report dict, runs for plotting)."""
    comps, runs = reproduce_tables(scenarios)
    report: dict[str, Any] = {
        "tolerances": {k: (v if not isinstance(v, tuple) else {"relative": v[0], "absolute_floor": v[1]})
                       for k, v in TOLERANCES.items()},
        "tables": comps,
        "acceptance": {k: comps[k]["accepted"] for k in comps if comps[k]["acceptance_applies"]},
    }
    report["acceptance_met"] = all(report["acceptance"].values())
    extra = {"tables": runs}
    if exact:
        lve, lruns = legacy_vs_exact(scenarios, legacy=run_table(BY_KEY["table3"], scenarios, 60))
        report["legacy_vs_exact"] = lve
        extra.update(lruns)
    return report, extra


def _f(x, nd=4):
    if x is None:
        return "—"
    if isinstance(x, float) and not math.isfinite(x):
        return "n/a"
    return f"{x:.{nd}g}" if isinstance(x, float) else str(x)


def to_markdown(report: dict) -> str:
    """``reproduction.md`` from the report dict."""
    L = ["# Reproduction of the thesis's computer runs", ""]
    L.append("Each table is rerun with the program of fig. 28 (Tables 4 and 7: a reconstructed version) and "
             "compared cell by cell. Printing tolerances: travel and flow area ±0.0001 in/in², velocity "
             "±0.01 in/s, acceleration ±0.2 % or ±2 in/s² (the larger), pressure ±0.1 psi, flow ±0.002 GPM. "
             "A cell outside them is a *transcription error* if `data/thesis/NOTES.md` lists it and the "
             "program gives the value listed there, otherwise a *mismatch*.")
    L.append("")
    L.append("| table | run | velocity | program | rows | cells outside tol. | transcription errors | mismatches "
             "(reading as one-digit misprints) | rows without mismatch | accepted |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for k, c in report["tables"].items():
        acc = ("yes" if c["accepted"] else "**no**") if c["acceptance_applies"] else "(reconstruction)"
        L.append(f"| {c['table']} | {c['run']} | {c['velocity']} | {c['variant_text']} | {c['rows']} | "
                 f"{c['cells_outside_tolerance']} | {c['transcription_errors']} | {c['mismatches']} "
                 f"({c['mismatches_reading_as_misprints']}) | "
                 f"{c['rows_fully_matching']} | {acc} |")
    L.append("")
    L.append(f"Acceptance (Tables 3, 5, 6 within tolerance except listed transcription errors): "
             f"**{'met' if report['acceptance_met'] else 'NOT met'}**.")
    for k, c in report["tables"].items():
        L += ["", f"## Table {c['table']}: {c['run']} ({c['velocity']}; {c['note']})", ""]
        L.append("| column | largest deviation | at t [s] | largest outside listed errors | outside tol. "
                 "| transcription | mismatch |")
        L.append("|---|---|---|---|---|---|---|")
        for col, i in c["columns"].items():
            L.append(f"| {i['label']} [{i['unit']}] | {i['max_abs_deviation']:.4g} | {i['max_at_time_s']:.4f} | "
                     f"{i['max_abs_deviation_unlisted']:.4g} | {i['outside_tolerance']} | "
                     f"{i['transcription_errors']} | {i['mismatches']} |")
        shown = [x for x in c["cells"] if x["classification"] != MISMATCH] + \
            [x for x in c["cells"] if x["classification"] == MISMATCH][:25]
        if shown:
            L += ["", "| t [s] | column | printed | computed | deviation | classification | note |",
                  "|---|---|---|---|---|---|---|"]
            for x in sorted(shown, key=lambda x: (x["time_s"], x["column"])):
                note = x.get("misread_hint", "")
                note = f"reads as a misprint, {note}" if note else ""
                L.append(f"| {x['time_s']:.4f} | {COLUMN_INFO[x['column']][1]} | {x['printed']:g} | "
                         f"{x['computed']:.6g} | {x['deviation']:+.4g} | {x['classification']} | {note} |")
            nm = c["mismatches"] - len([x for x in shown if x["classification"] == MISMATCH])
            if nm > 0:
                L.append(f"| … | | | | | {nm} more mismatches in reproduction.json | |")
    lve = report.get("legacy_vs_exact")
    if lve:
        v, fl, ex, dm, st = lve["velocity"], lve["flow"], lve["exact_undamped"], lve["exact_damped"], lve["static"]
        L += ["", "## Legacy beside exact (Run 1)", ""]
        L.append(f"**Velocity that does not stop.** Over t = {v['time_window_s'][0]:.3f}–{v['time_window_s'][1]:.3f} s "
                 f"the legacy lift changes by {v['lift_change_last_half_in']:.2g} in (it stays at "
                 f"{v['final_lift_in']:.4f} in) while the printed velocity stays at {v['final_velocity_in_s']:.4f} in/s. "
                 f"Eq. 43 only adds ACC·DT, and ACC has been positive through the opening, so VEL never comes "
                 f"down. The lift nevertheless holds, because the program compares the displacement of the step, "
                 f"S = VEL·DT + ACC·DT²/2 = {v['final_S_in']:.5f} in, with the absolute position XE = "
                 f"{v['final_lift_in']:.5f} in: |S − XE| = {abs(v['S_minus_XE_in']):.5f} in is inside the "
                 f".001 in tolerance, so the same XE is accepted step after step. The steady state of the "
                 f"program is VEL·DT ≈ XE, not VEL = 0. The exact solver's velocity is the derivative of its lift.")
        L.append("")
        L.append(f"**Printed flow.** The program prints Q = {fl['printed_factor']}·ARFLO·sqrt(P) GPM. With its "
                 f"own B-constant 94.9 the consistent factor is 94.9·60/231 = {fl['program_consistent_factor']:.4f}; "
                 f"with C_d·sqrt(2g/γ) = {fl['cd_sqrt_2g_gamma']:.2f} it is {fl['thesis_consistent_factor']:.4f}. "
                 f"24.12 is {100 * fl['printed_factor_low_by']:.2f} % low. The steady printed flow "
                 f"{fl['final_printed_flow_gpm']:.4f} GPM becomes {fl['final_flow_with_program_factor_gpm']:.3f} GPM "
                 f"with the consistent factor: the pump's {fl['pump_flow_gpm']:.2f} GPM, as continuity requires at "
                 f"constant pressure. The 19.57 GPM of the thesis is an artefact of the factor.")
        L.append("")
        L.append(f"**Exact solver, undamped.** At the same parameters (eq. 13's .68, C_d = 0.6, ρ from "
                 f"0.031 lb/in³, V/β = 462/225000) the undamped valve does not settle: regime "
                 f"*{ex['regime']}*, {ex['impacts']} seat impacts in 60 ms (first at "
                 f"{_f(ex['first_impact_time_s'])} s), peak {ex['peak_pressure_psi']:.1f} psi (legacy "
                 f"{ex['legacy_peak_pressure_psi']:.2f}); over the last 30 % the pressure swings "
                 f"{ex['final_window_pressure_psi'][0]:.1f}–{ex['final_window_pressure_psi'][1]:.1f} psi and the "
                 f"lift {ex['final_window_lift_in'][0]:.4f}–{ex['final_window_lift_in'][1]:.4f} in. The legacy "
                 f"program does not integrate the mass–spring dynamics (its position follows S = VEL·DT + …, "
                 f"compared with the absolute XE), so its smooth approach says nothing about the valve's "
                 f"stability.")
        L.append("")
        L.append(f"**Damping needed.** The exact run settles ({dm['settle_definition']}) from "
                 f"c = {dm['damping_to_settle_lbf_s_in']:.4f} lbf·s/in ({dm['damping_to_settle_n_s_m']:.3g} N·s/m)"
                 + (f"; the linearised model (`reliefsim stability`) becomes stable from "
                    f"{dm['linear_critical_damping_lbf_s_in']:.4f} lbf·s/in"
                    if dm.get("linear_critical_damping_lbf_s_in") else "") + ". "
                 f"With twice that, c = {dm['damping_used_lbf_s_in']:.4f} lbf·s/in (damping ratio "
                 f"{dm['damping_ratio_used']:.3f}), it reaches {dm['final_pressure_psi']:.2f} psi and "
                 f"{dm['final_lift_in']:.4f} in at {dm['final_flow_gpm']:.2f} GPM after 0.3 s, against the "
                 f"thesis's 766.81 psi and 0.0342 in.")
        L.append("")
        ep, lp = st["exact_model_point"], st["legacy_program_point"]
        L.append(f"**Steady points.** The legacy program's own static balance (.66, 94.9) gives "
                 f"{lp['pressure_psi']:.2f} psi at {lp['lift_in']:.5f} in, and Run 1 ends at "
                 f"{st['legacy_run_final']['pressure_psi']:.2f} psi, {st['legacy_run_final']['lift_in']:.4f} in. "
                 f"The exact model's (.68, C_d·sqrt(2/ρ) = {st['flow_constant_exact_us']:.2f} in US units) gives "
                 f"{ep['pressure_psi']:.2f} psi at {ep['lift_in']:.5f} in. The difference is the flow-area "
                 f"coefficient and the flow constant, not the dynamics.")
    return "\n".join(L) + "\n"


def _clean(obj):
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_report(report: dict, outdir: Path) -> list[Path]:
    import json

    outdir = Path(outdir)
    md = outdir / "reproduction.md"
    md.write_text(to_markdown(report))
    js = outdir / "reproduction.json"
    js.write_text(json.dumps(_clean(report), indent=1))
    return [md, js]
