"""``reliefsim static``: the steady pressure–flow characteristic."""

from __future__ import annotations

from typing import List, Optional


def register(app) -> None:
    import typer

    @app.command("static")
    def static_cmd(
        scenario: str = typer.Argument(..., help="Scenario TOML file."),
        output: Optional[str] = typer.Option(None, "-o", "--output", help="Output directory (default out/<name>)."),
        flow_max: Optional[str] = typer.Option(None, "--flow-max", help="Largest pump flow, with units "
                                               "(default: 1.5 × the scenario's pump flow)."),
        points: int = typer.Option(41, "--points", help="Number of flows from 0 to --flow-max."),
        units: str = typer.Option("us", "--units", help="Units of the table and plots: us or si."),
        sets: List[str] = typer.Option([], "--set", help="Override a scenario key, KEY=VALUE (repeatable)."),
    ) -> None:
        """Steady operating points over a range of pump flow: cracking pressure, override, stop flow."""
        from .common import bad_option, check_units, load, prepare_outdir

        u = check_units(units)
        sc = load(scenario, sets)
        if points < 2:
            bad_option("--points", points, "needs at least 2 points")
        q_max = _flow_option("--flow-max", flow_max) if flow_max is not None else 1.5 * sc.circuit.pump.value
        if not q_max > 0.0:
            bad_option("--flow-max", flow_max if flow_max is not None else "(scenario pump flow 0)",
                       "needs a flow > 0")
        out = prepare_outdir(output or f"out/{sc.name}")
        if sc.valve.type != "direct":
            bad_option("valve.type", sc.valve.type, "the static characteristic is available for direct valves")
        text, _ = run_static(sc, q_max, points, u, out)
        print(text)


def _flow_option(option: str, value: str) -> float:
    from ..errors import InputError
    from ..units import to_si
    from .common import fail_input

    try:
        return to_si(value, "flow", option)
    except InputError as exc:
        fail_input(exc)


def run_static(sc, q_max: float, points: int, units: str, out) -> tuple[str, dict]:
    """Compute, write ``static.csv`` and the plots; return (printed text, summary dict)."""
    import numpy as np

    from ..analysis.static import static_characteristic, static_summary
    from ..plotting.static import plot_static
    from ..units import column_suffix, si_factor, unit_label

    flows = np.linspace(0.0, q_max, points)
    char = static_characteristic(sc, flows)
    rated = sc.circuit.pump.value if sc.circuit.pump.value > 0.0 else q_max
    summ = static_summary(sc, rated)
    cols = [("flow", "flow", char.flow), ("lift", "length", char.lift), ("pressure", "pressure", char.pressure),
            ("valve_flow", "flow", char.valve_flow), ("load_flow", "flow", char.load_flow)]
    header = [f"{n}_{column_suffix(qty, units)}" for n, qty, _ in cols] + ["stop_limited", "closed"]
    lines = [",".join(header)]
    for i in range(len(char)):
        vals = [f"{arr[i] * si_factor(qty, units):.9g}" for _, qty, arr in cols]
        vals += [str(bool(char.stop_limited[i])).lower(), str(bool(char.closed[i])).lower()]
        lines.append(",".join(vals))
    (out / "static.csv").write_text("\n".join(lines) + "\n")
    q_stop = summ["stop_flow_m3_s"]
    plot_char = char
    if q_stop is not None and 0.0 < q_stop < q_max:   # draw the kink at the stop exactly
        plot_char = static_characteristic(sc, np.union1d(flows, [q_stop]))
    plot_static(plot_char, out / "static.png", units, summ["cracking_pressure_pa"], title=f"{sc.name}: static characteristic")

    ts = "si_eng" if units == "si" else units   # bar, L/min, mm for people
    fp, lp = si_factor("pressure", ts), unit_label("pressure", ts)
    fq, lq = si_factor("flow", ts), unit_label("flow", ts)
    fx, lx = si_factor("length", ts), unit_label("length", ts)
    rep = [f"static characteristic of {sc.name} ({points} flows, 0 to {q_max * fq:.4g} {lq})",
           f"  cracking pressure        {summ['cracking_pressure_pa'] * fp:10.4g} {lp}",
           f"  rated flow               {rated * fq:10.4g} {lq}",
           f"  pressure at rated flow   {summ['rated_pressure_pa'] * fp:10.4g} {lp}"
           f"   (lift {summ['rated_lift_m'] * fx:.4g} {lx})",
           f"  pressure override        {summ['override_pa'] * fp:10.4g} {lp}"
           f"   ({summ['override_percent']:.3g} % of cracking)"]
    if q_stop is not None:
        rep.append(f"  poppet reaches the stop  {q_stop * fq:10.4g} {lq}   (x_max {sc.valve.max_lift * fx:.4g} {lx})")
    else:
        rep.append("  poppet reaches the stop  never (the force balance has no solution below the stop)")
    n_stop = int(np.sum(char.stop_limited))
    if n_stop:
        rep.append(f"note: above {q_stop * fq:.4g} {lq} the valve cannot pass the flow below the stop; "
                   f"{n_stop} of {points} points are stop-limited (stop_limited = true in static.csv): "
                   "the poppet is held on the stop and the pressure rises with the flow")
    if summ["rated_stop_limited"]:
        rep.append(f"note: no free operating point exists at the rated flow; it is held on the stop at "
                   f"{summ['rated_pressure_pa'] * fp:.4g} {lp}")
    rep.append(f"wrote {out / 'static.csv'} and {out / 'static.png'}")
    return "\n".join(rep), {**summ, "points": points, "stop_limited_points": n_stop}
