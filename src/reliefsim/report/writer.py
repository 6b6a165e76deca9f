"""The design-review report: Markdown with PNGs, and one self-contained HTML file.

:func:`build_report` computes everything (static characteristic, stability,
a perturbation run that confirms the linear growth rate, the transient, its
regime and the mass-balance check) and returns a list of blocks;
:func:`write_report` renders them to ``report.md`` (next to its PNGs) and
``report.html`` (the PNGs embedded, so the one file can be attached to a
design review).
"""

from __future__ import annotations

import base64
import html
import math
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

MASS_BALANCE_LIMIT = 1e-6


@dataclass
class Block:
    kind: str                 # "h1", "h2", "p", "table", "img", "pre"
    text: str = ""
    header: list = field(default_factory=list)
    rows: list = field(default_factory=list)
    path: str = ""


def _g(x, fmt=".5g", none="—"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return none
    return format(x, fmt)


def _both(x, qty: str, fmt: str = ".5g") -> str:
    """A value in US and SI (bar, L/min, mm for people)."""
    from ..units import si_factor, unit_label

    if x is None:
        return "—"
    return (f"{_g(x * si_factor(qty, 'us'), fmt)} {unit_label(qty, 'us')} "
            f"({_g(x * si_factor(qty, 'si_eng'), fmt)} {unit_label(qty, 'si_eng')})")


def _damping_both(c) -> str:
    from ..units import si_factor

    if c is None:
        return "—"
    return f"{_g(c)} N·s/m ({_g(c * si_factor('damping', 'us'))} lbf·s/in)"


def build_report(sc, out: Path, units: str = "us", flow_max: float | None = None, points: int = 41) -> tuple[list, dict]:
    """All report sections as blocks, the PNGs written into ``out``; also a dict of key results."""
    import numpy as np

    from .. import __version__
    from ..analysis.regimes import lift_maxima
    from ..analysis.stability import perturbation_run, stability_report
    from ..analysis.static import static_characteristic, static_summary
    from ..errors import SolverFailure
    from ..plotting.static import plot_static
    from ..plotting.transient import plot_transient
    from ..simulation import simulate
    from .parameters import parameter_rows

    blocks: list[Block] = []
    key: dict = {}
    now = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    blocks.append(Block("h1", f"Relief-valve design review: {sc.name}"))
    blocks.append(Block("p", f"{sc.values.get('description') or ''} — scenario `{sc.label}`, reliefsim "
                             f"{__version__}, {now}. Values are in US units with SI in parentheses."))
    summary_at = len(blocks)  # the summary goes here once everything is known

    # ---------------------------------------------------------------- parameters
    blocks.append(Block("h2", "Resolved parameters"))
    blocks.append(Block("table", header=["key", "SI", "US", "meaning"],
                        rows=[list(r) for r in parameter_rows(sc)]))

    # ---------------------------------------------------------------- static
    direct = sc.valve.type == "direct"
    rated = sc.circuit.pump.value
    blocks.append(Block("h2", "Static characteristic"))
    friction = getattr(sc.valve, "friction_kinetic", 0.0) > 0.0 or getattr(sc.valve, "friction_static", 0.0) > 0.0
    branch = "up" if friction else None
    if rated > 0 or flow_max:
        q_max = flow_max or 1.5 * rated
        flows = np.linspace(0.0, q_max, points)
        st = static_summary(sc, rated if rated > 0 else q_max, branch)
        q_stop = st["stop_flow_m3_s"]
        plot_flows = np.union1d(flows, [q_stop]) if q_stop is not None and 0 < q_stop < q_max else flows
        char = static_characteristic(sc, plot_flows, branch)
        others = ()
        if friction:
            from ..analysis.static import hysteresis_loop

            loop = hysteresis_loop(sc, plot_flows)
            others = (("closing (down in flow)", loop.down),)
            key["hysteresis_loop_area_w"] = loop.area_pa_m3_s
        plot_static(char, out / "static.png", units, st["cracking_pressure_pa"], f"{sc.name}: static characteristic",
                    label="opening (up in flow)" if friction else "steady operating points", others=others)
        key["static"] = st
        rows = [["cracking pressure", _both(st["cracking_pressure_pa"], "pressure")],
                ["rated flow", _both(st["rated_flow_m3_s"], "flow")],
                ["pressure at rated flow", _both(st["rated_pressure_pa"], "pressure")],
                ["lift at rated flow", _both(st["rated_lift_m"], "length")],
                ["pressure override", f"{_both(st['override_pa'], 'pressure')}, "
                                      f"{_g(st['override_percent'], '.3g')} % of cracking"],
                ["poppet reaches the stop at", _both(q_stop, "flow") if q_stop is not None else "never"]]
        if friction:
            rows.append(["hysteresis loop area ∮p dQ (o-ring friction)", f"{_g(key['hysteresis_loop_area_w'])} W"])
            rows[0][0] = "breakaway pressure (opening branch)"
        blocks.append(Block("table", header=["quantity", "value"], rows=rows))
        if st["rated_stop_limited"]:
            blocks.append(Block("p", "**No free operating point exists at the rated flow**: the valve cannot pass it "
                                     "below the stop, so the poppet is held on the stop and the pressure rises "
                                     "to the value above."))
        blocks.append(Block("img", "Pressure against flow and against lift (thesis figs. 6, 30, 33); "
                                   "crosses: stop-limited points.", path="static.png"))
    else:
        blocks.append(Block("p", "Not available: the scenario has no pump flow."))

    # ---------------------------------------------------------------- stability
    blocks.append(Block("h2", "Linear stability"))
    stab = None
    if rated > 0:
        if direct:
            stab = stability_report(sc, None, table_points=8, flow_max=flow_max)
        else:
            from ..analysis.stability import generic_stability_report

            try:
                stab = generic_stability_report(sc)
            except ValueError as exc:
                blocks.append(Block("p", f"No free operating point to linearise: {exc}."))
    if stab is not None:
        key["stability"] = stab
        op = stab["operating_point"]
        state = "held on the stop" if op["stop_limited"] else ("closed" if op["closed"] else "free")
        rows = [["operating point", f"x = {_both(op['lift_m'], 'length')}, p = {_both(op['pressure_pa'], 'pressure')}"
                                    f" ({state})"],
                ["eigenvalues [1/s]", ", ".join(f"{re:.5g}{im:+.5g}j" for re, im in stab["eigenvalues"])],
                ["undamped natural frequency sqrt(k/m)", f"{_g(stab['natural_frequency_hz'])} Hz"],
                ["damping ratio of the oscillatory pair", _g(stab["damping_ratio"], ".4g")],
                ["oscillation frequency", f"{_g(stab['oscillation_frequency_hz'])} Hz"],
                ["leading growth (+) / decay (−) rate", f"{_g(stab['growth_rate_1_s'])} 1/s, e-folding time "
                                                       f"{_g((stab['e_folding_time_s'] or math.nan) * 1e3)} ms"],
                ["verdict", f"**{stab['verdict'].upper()}**"],
                ["critical damping c_crit", _damping_both(stab["critical_damping_n_s_m"])],
                ["Hopf frequency", f"{_g(stab['hopf_frequency_hz'])} Hz"],
                ["damping in the scenario", _damping_both(stab["damping_n_s_m"])]]
        blocks.append(Block("table", header=["quantity", "value"], rows=rows))
        if stab.get("note"):
            blocks.append(Block("p", stab["note"]))
        off, on = stab.get("flow_force_off"), stab.get("flow_force_on")
        if off is not None and on is not None:
            blocks.append(Block("p", "Flow force off and on:"))
            blocks.append(Block("table", header=["", "flow force off", "flow force on"], rows=[
                ["pressure", _both(off["operating_point"]["pressure_pa"], "pressure"),
                 _both(on["operating_point"]["pressure_pa"], "pressure")],
                ["leading Re λ [1/s]", _g(off["growth_rate_1_s"]), _g(on["growth_rate_1_s"])],
                ["damping ratio", _g(off["damping_ratio"], ".4g"), _g(on["damping_ratio"], ".4g")],
                ["verdict", off["verdict"], on["verdict"]],
                ["c_crit", _damping_both(off["critical_damping_n_s_m"]),
                 _damping_both(on["critical_damping_n_s_m"])],
                ["Hopf frequency [Hz]", _g(off["hopf_frequency_hz"]), _g(on["hopf_frequency_hz"])]]))
        table = stab.get("critical_damping_table") or []
        if table:
            from ..units import si_factor

            fc = si_factor("damping", "us")
            rows = []
            for r in table:
                def cells(tag):
                    if r[f"stop_limited_{tag}"]:
                        return ["on stop", ""]
                    c = r[f"critical_damping_n_s_m_{tag}"]
                    return [f"{_g(c)} ({_g(c * fc if c is not None else None)})", _g(r[f"hopf_frequency_hz_{tag}"])]
                rows.append([_both(r["flow_m3_s"], "flow", ".4g")] + cells("off") + cells("on"))
            blocks.append(Block("p", "Critical damping against pump flow, N·s/m (lbf·s/in), and Hopf frequency:"))
            blocks.append(Block("table", header=["Q", "c_crit, off", "f_H [Hz], off", "c_crit, on", "f_H [Hz], on"],
                                rows=rows))
        # confirmation by the exact transient solver
        if direct and not (op["stop_limited"] or op["closed"]) and stab["oscillation_frequency_hz"]:
            f_lin = stab["oscillation_frequency_hz"]
            try:
                res, opp = perturbation_run(sc, 1e-4 * max(op["lift_m"], 1e-9), 12.0 / f_lin, 1.0 / (200 * f_lin))
                s = res.series
                tm, xm = lift_maxima(s["time"], s["lift"], s["velocity"], s["mode"],
                                     [e.time for e in res.events], [e.kind for e in res.events])
                keep = tm > 4.0 / f_lin
                if keep.sum() >= 3 and not res.events:
                    rate = float(np.polyfit(tm[keep], np.log(np.abs(xm[keep] - opp.lift_m)), 1)[0])
                    freq = float(1.0 / np.mean(np.diff(tm[keep])))
                    pair_re = next(re for re, im in stab["eigenvalues"] if im > 0)
                    blocks.append(Block("p", f"Confirmed by the exact transient solver: a lift offset of 1e-4·x from "
                                             f"the operating point grows at {rate:.5g} 1/s (linear: {pair_re:.5g}) "
                                             f"and oscillates at {freq:.5g} Hz (linear: {f_lin:.5g})."))
                    key["perturbation"] = {"growth_rate_1_s": rate, "frequency_hz": freq}
            except SolverFailure as exc:  # pragma: no cover - reported, not fatal
                blocks.append(Block("p", f"Perturbation run failed: {exc}"))
    elif rated <= 0:
        blocks.append(Block("p", "Not available without a pump flow."))

    # ---------------------------------------------------------------- transient
    blocks.append(Block("h2", "Transient"))
    step = sc.options.output_step
    period = sc.model().fastest_period()
    fine = min(step, period / 50.0)   # smooth plots; the regime does not depend on it
    try:
        result = simulate(sc, simulation__output_step=f"{fine!r} s") if fine < step else simulate(sc)
        failed = ""
    except SolverFailure as exc:
        result, failed = exc.partial, str(exc)
    summ = result.summary if result is not None else {}
    key["summary"] = summ
    if failed:
        blocks.append(Block("p", f"**The transient could not be completed**: {failed}"))
    if result is not None and len(result.series.get("time", [])):
        plot_transient(result, out / "transient.png", units)
        blocks.append(Block("img", "Pressure, lift and flows against time (dots: impacts).", path="transient.png"))
    rows = [["duration", f"{_g(summ.get('duration_s', 0) * 1e3)} ms"],
            ["output step", f"{_g(min(fine, step) * 1e3, '.3g')} ms"],
            ["peak pressure", f"{_both(summ.get('peak_pressure_pa'), 'pressure')} at "
                              f"{_g((summ.get('peak_time_s') or 0) * 1e3)} ms"],
            ["final pressure", _both(summ.get("final_pressure_pa"), "pressure")],
            ["final lift", _both(summ.get("final_lift_m"), "length")],
            ["impacts (seat / stop)", f"{summ.get('impacts')} ({summ.get('seat_impacts')} / {summ.get('stop_impacts')})"]]
    blocks.append(Block("table", header=["quantity", "value"], rows=rows))

    blocks.append(Block("h2", "Regime"))
    blocks.append(Block("table", header=["quantity", "value"], rows=[
        ["regime (last 30 % of the run, docs/regimes.md)", f"**{summ.get('regime')}**"],
        ["dominant frequency", f"{_g(summ.get('dominant_frequency_hz'))} Hz"],
        ["lift amplitude (half peak-to-peak)", _both(summ.get("lift_amplitude_m"), "length")],
        ["pressure amplitude (half peak-to-peak)", _both(summ.get("pressure_amplitude_pa"), "pressure")],
        ["impact rate", f"{_g(summ.get('impact_rate_hz'))} 1/s"]]))

    blocks.append(Block("h2", "Mass-balance check"))
    mb = summ.get("mass_balance_error")
    ok = mb is not None and mb <= MASS_BALANCE_LIMIT
    blocks.append(Block("p", f"Relative error of the volume balance ∫(Q_pump − Q_valve − Q_load)dt against (V/β)·Δp: "
                             f"{_g(mb, '.3g')} — **{'PASS' if ok else 'FAIL'}** (limit {MASS_BALANCE_LIMIT:g})."))
    key["mass_balance_ok"] = ok

    # ---------------------------------------------------------------- summary at the top
    verdict = []
    if stab is not None:
        verdict.append(f"the operating point is **{stab['verdict']}**")
        c = stab["critical_damping_n_s_m"]
        if c is not None and not stab["stable"]:
            verdict.append(f"viscous damping above {_damping_both(c)} would stabilise it")
    if "static" in key:
        st = key["static"]
        verdict.append(f"override {_both(st['override_pa'], 'pressure', '.4g')} "
                       f"({_g(st['override_percent'], '.3g')} % of cracking) at the rated flow")
    verdict.append(f"the transient ends **{summ.get('regime')}**")
    blocks[summary_at:summary_at] = [Block("h2", "Summary"), Block("p", "; ".join(verdict) + ".")]
    return blocks, key


# ---------------------------------------------------------------- rendering
def _md_cell(x) -> str:
    return str(x).replace("|", "\\|").replace("\n", " ")


def to_markdown(blocks) -> str:
    out = []
    for b in blocks:
        if b.kind == "h1":
            out.append(f"# {b.text}\n")
        elif b.kind == "h2":
            out.append(f"## {b.text}\n")
        elif b.kind == "p":
            out.append(b.text + "\n")
        elif b.kind == "pre":
            out.append("```\n" + b.text + "\n```\n")
        elif b.kind == "img":
            out.append(f"![{b.text}]({b.path})\n\n*{b.text}*\n")
        elif b.kind == "table":
            out.append("| " + " | ".join(_md_cell(h) for h in b.header) + " |")
            out.append("|" + "---|" * len(b.header))
            out.extend("| " + " | ".join(_md_cell(c) for c in r) + " |" for r in b.rows)
            out.append("")
    return "\n".join(out)


def _inline(text: str) -> str:
    """Escape, then render **bold** and `code`."""
    import re

    t = html.escape(text)
    t = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", t)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", t)


def to_html(blocks, image_dir: Path) -> str:
    css = ("body{font-family:sans-serif;max-width:60em;margin:2em auto;color:#222}"
           "table{border-collapse:collapse;margin:0.5em 0 1em}td,th{border:1px solid #bbb;padding:2px 6px;"
           "font-size:90%;text-align:left}th{background:#eee}img{max-width:100%}figcaption{font-style:italic}")
    title = next((b.text for b in blocks if b.kind == "h1"), "reliefsim report")
    out = ["<!DOCTYPE html>", "<html><head><meta charset=\"utf-8\">", f"<title>{html.escape(title)}</title>",
           f"<style>{css}</style></head><body>"]
    for b in blocks:
        if b.kind in ("h1", "h2"):
            out.append(f"<{b.kind}>{_inline(b.text)}</{b.kind}>")
        elif b.kind == "p":
            out.append(f"<p>{_inline(b.text)}</p>")
        elif b.kind == "pre":
            out.append(f"<pre>{html.escape(b.text)}</pre>")
        elif b.kind == "img":
            data = base64.b64encode((image_dir / b.path).read_bytes()).decode("ascii")
            out.append(f"<figure><img alt=\"{html.escape(b.text)}\" src=\"data:image/png;base64,{data}\">"
                       f"<figcaption>{_inline(b.text)}</figcaption></figure>")
        elif b.kind == "table":
            out.append("<table><tr>" + "".join(f"<th>{_inline(str(h))}</th>" for h in b.header) + "</tr>")
            out.extend("<tr>" + "".join(f"<td>{_inline(str(c))}</td>" for c in r) + "</tr>" for r in b.rows)
            out.append("</table>")
    out.append("</body></html>")
    return "\n".join(out)


def write_report(sc, out, units: str = "us", flow_max: float | None = None) -> dict:
    """Write ``report.md``, ``report.html``, ``static.png`` and ``transient.png`` into ``out``.

    Returns the key results (static summary, stability report, transient
    summary, mass-balance verdict) and the paths written.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    blocks, key = build_report(sc, out, units, flow_max)
    (out / "report.md").write_text(to_markdown(blocks))
    (out / "report.html").write_text(to_html(blocks, out))
    key["files"] = [str(out / n) for n in ("report.html", "report.md", "static.png", "transient.png")
                    if (out / n).exists()]
    return key
