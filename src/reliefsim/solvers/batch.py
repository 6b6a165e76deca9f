"""Batch engine: many transients at once in a compiled numba kernel.

The kernel (:mod:`.batch_physics`, :mod:`.batch_kernel`, :mod:`.batch_contacts`,
:mod:`.batch_roots`, :mod:`.batch_engine`) integrates every valve type with an
adaptive Dormand–Prince 5(4) pair and the event semantics of the reference
solver :mod:`reliefsim.solvers.hybrid`, and keeps only per-run summary
statistics (and, on request, the event log).

Supported: the direct valve with every option of it and its circuit (the
polynomial, conical, linear and table flow areas, flow force, laminar blend,
displacement flow, damping, both restitutions, Coulomb stick–slip friction
with its reversal, stick and slip events, all pump and load profiles, every
initial pressure); the differential valve (a direct valve with friction and
the pressure area A1 − A2); the two-stage pilot-operated valve (two bodies,
11 states, inlet and chamber pressures); any of them at the end of an inlet
line (``[circuit.inlet_line]``, :mod:`.batch_line`: the line stepped on its
grid by the loops of :mod:`reliefsim.lines.scheme`, a reservoir or the
pump-fed volume as its supply); ``rtol``, ``atol``, ``max_step``,
``max_impacts``. ``simulation.method`` does not apply: the kernel is always
Dormand–Prince 5(4); no time series is kept (but the states at the output
times on request, :func:`run_series`), and the regime statistics
are taken over the samples of the reference solver's output grid
(``simulation.output_step``, plus one row at every event), as in
``docs/regimes.md``. The parameter row is laid out by :mod:`.batch_layout`.

Typical use::

    rows = pack([scenario, ...])            # n × (N_PAR + table points) float64
    stats, logs = run_params(rows)          # compiled, parallel over runs
    cols = summarize(rows, stats)           # dict of metric columns
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import Unsupported  # noqa: F401  (re-exported: batch.Unsupported)
from ..physics.balance import balance_error
from ..physics.forces import cracking_pressure

from . import batch_layout as L
from .batch_layout import N_PAR  # noqa: F401  (re-exported: the fixed columns of a row)
from .batch_outlet_rows import outlet_balances, outlet_fields

KIND_NAMES = ("lift-off", "seat impact", "stop impact", "stick", "release", "slip")
CONTACT_NAMES = ("seat", "stop", "friction")
N_LOG = 8
STATUS_OK, STATUS_FAILED = "ok", "failed"
KERNELS = {"poppet": L.VT_DIRECT, "pilot": L.VT_PILOT}   # ValveType.batch_kernel -> the kernel's type code
SERIES_COLUMNS = 1 + L.MAX_STATE + 2   # of run_series: time, the states, the modes of the two bodies


def _kernel_code(vtype: str):
    """The kernel's type code of valve type ``vtype`` (its ``ValveType.batch_kernel``), None if it has none."""
    from ..valves.registry import VALVE_TYPES

    vt = VALVE_TYPES.get(vtype)
    return KERNELS.get(vt.batch_kernel) if vt is not None else None


def unsupported_reason(sc) -> str:
    """Why the kernel cannot run scenario ``sc`` ('' if it can)."""
    vtype = getattr(sc.valve, "type", "direct")
    code = _kernel_code(vtype)
    if code is None:
        return f"valve type {vtype!r} (no batch adapter: ValveType.batch_kernel)"
    c = sc.circuit
    if getattr(c, "outlet_line", None) is not None and c.inlet_line is not None:
        states = L.SHAPES[code][0] + 1 + (2 if c.inlet_line.supply_pressure is None else 0) + len(L.OUTLET_STATES)
        if states > L.MAX_STATE:
            return (f"a {vtype} valve with a pump-fed inlet line and an outlet line ({states} states, the kernel "
                    f"holds {L.MAX_STATE})")
    return ""


def _profile_fields(prefix, prof):
    return {f"{prefix}_code": float(prof.code), f"{prefix}_value": prof.value, f"{prefix}_initial": prof.initial,
            f"{prefix}_start": prof.start_time, f"{prefix}_duration": prof.duration,
            f"{prefix}_tau": prof.time_constant, f"{prefix}_peak": prof.peak}


def _body_fields(prefix, v, friction: bool) -> tuple[dict, tuple]:
    """The BODY fields of poppet ``v`` (a DirectValve) and its table points (lifts + areas, or ())."""
    fa = v.flow_area
    d = {"mass": v.mass, "spring_rate": v.spring_rate, "preload": v.preload, "pressure_area": v.pressure_area,
         "discharge_coefficient": v.discharge_coefficient, "max_lift": v.max_lift,
         "seat_restitution": v.seat_restitution, "stop_restitution": v.stop_restitution, "damping": v.damping,
         "flow_force": float(v.flow_force), "jet_angle": v.jet_angle, "velocity_coefficient": v.velocity_coefficient,
         "stick_velocity": v.stick_velocity, "displacement_flow": float(v.displacement_flow),
         "friction_static": v.friction_static if friction else 0.0,
         "friction_kinetic": v.friction_kinetic if friction else 0.0}
    tail: tuple = ()
    if fa.model == "table":
        d["area_model"] = L.AREA_TABLE
        d["table_n"] = float(len(fa.lifts))
        tail = tuple(fa.lifts) + tuple(fa.areas)
    else:
        d["area_model"] = L.AREA_POLYNOMIAL
        d["area_c2"], d["area_c1"] = fa.as_polynomial()
    return {prefix + k: val for k, val in d.items()}, tail


def pack_one(sc, window: float = 0.3) -> np.ndarray:
    """The parameter row of one scenario (:data:`batch_layout.PARAM_NAMES` order, then its table points)."""
    why = unsupported_reason(sc)
    if why:
        raise Unsupported(why)
    v, f, c, o = sc.valve, sc.fluid, sc.circuit, sc.options
    vt = _kernel_code(v.type)
    fields = {"valve_type": vt, "density": f.density, "volume": c.volume, "bulk_modulus": f.bulk_modulus,
              "tank_pressure": c.tank_pressure, "initial_pressure": c.initial_pressure,
              "vapour_pressure": c.vapour_pressure, "initial_lift": c.initial_lift,
              "initial_pilot_lift": c.initial_pilot_lift, "initial_chamber_pressure": c.initial_chamber_pressure,
              "duration": o.duration, "rtol": o.rtol, "atol": o.atol, "max_step": o.max_step,
              "max_impacts": float(o.max_impacts), "window": window, "output_step": o.output_step}
    fields.update(_profile_fields("pump", c.pump))
    line_tail = _line_fields(sc, fields)
    outlet_tail = outlet_fields(sc, fields)
    if c.load is not None:
        fields.update(_profile_fields("load", c.load.area), load_on=1.0, load_cd=c.load.discharge_coefficient)
    tails = []
    if vt == L.VT_PILOT:
        # the reference's pilot model: frictionless bodies, the main stage's laminar blend for every orifice
        for prefix, body in (("", v.main), ("pilot_", v.pilot)):
            d, tail = _body_fields(prefix, body, friction=False)
            fields.update(d)
            tails.append((prefix, tail))
        fields.update(laminar_pressure=v.main.laminar_pressure, chamber_volume=v.chamber_volume,
                      chamber_area=v.chamber_area, orifice_area=v.orifice_area,
                      orifice_discharge_coefficient=v.orifice_discharge_coefficient)
    else:
        d, tail = _body_fields("", v, friction=True)
        fields.update(d, laminar_pressure=v.laminar_pressure)
        tails.append(("", tail))
    points = []
    for prefix, tail in tails:
        if tail:
            fields[prefix + "table_offset"] = float(N_PAR + len(points))
            points.extend(tail)
    if line_tail:
        fields["line_offset"] = float(N_PAR + len(points))
        points.extend(line_tail)
    if outlet_tail:
        fields["outlet_offset"] = float(N_PAR + len(points))
        points.extend(outlet_tail)
    out = np.zeros(N_PAR + len(points))
    for name, val in fields.items():
        out[L.COLUMN_OF[name]] = val
    out[N_PAR:] = points
    return out


def _line_fields(sc, fields) -> tuple:
    """An inlet line's fields (into ``fields``) and its reaches' arrays for the tail; () without a line.

    As :class:`reliefsim.lines.coupled.LineValveModel` builds it: the valve's own volume is its
    inlet cavity, fed by the line alone (no pump), and the circuit's volume and pump (or a
    reservoir) are the line's supply.
    """
    spec = getattr(sc.circuit, "inlet_line", None)
    if spec is None:
        return ()
    from ..circuit import Profile

    model = sc.model()
    model = getattr(model, "inner", model)     # behind an outlet line's model
    line, grid = model.line, model.line.grid
    fields["line_initial_flow"] = float(model.steady[2]) if model.steady is not None else 0.0
    fields["supply_initial_pressure"] = float(model.line_initial.pressure[0])   # the supply's balance
    from ..lines.coupled import NODE_VOLUME

    node = spec.valve_volume == 0.0     # the valve's inlet is the line's end node (its model's volume: NODE_VOLUME)
    fields.update(volume=NODE_VOLUME if node else spec.valve_volume, line_node=1.0 if node else 0.0, line_on=1.0, line_reaches=float(grid.reaches), line_dt=grid.dt,
                  line_viscosity=line.viscosity, line_vapour_pressure=line.vapour_pressure,
                  line_friction_terms=float(line.terms),
                  supply_volume=sc.circuit.volume)
    fields.update(_profile_fields("pump", Profile("constant", 0.0)))
    if model.supply_pressure is not None:
        fields.update(supply_reservoir=1.0, supply_pressure=model.supply_pressure)
    else:
        fields.update({"supply_" + k: v for k, v in _profile_fields("pump", sc.circuit.pump).items()})
    arrays = {"length": grid.dx, "diameter": grid.diameter, "area": grid.area, "wave_speed": grid.wave_speed,
              "impedance": grid.impedance, "roughness": grid.roughness}
    arrays.update(decay=line.decay, gain=line.gain)
    return tuple(float(v) for name in L.LINE_ARRAYS + L.LINE_FRICTION_ARRAYS for v in arrays[name])


def pack(scenarios, window: float = 0.3) -> np.ndarray:
    """The rows of ``scenarios``, zero-padded to the widest (the longest table tail)."""
    return stack([pack_one(sc, window) for sc in scenarios])


def stack(rows) -> np.ndarray:
    """Packed rows as one array, each zero-padded to the widest (the longest table tail)."""
    width = max((r.size for r in rows), default=N_PAR)
    out = np.zeros((len(rows), width))
    for i, r in enumerate(rows):
        out[i, :r.size] = r
    return out


def set_threads(n: int | None) -> None:
    """Limit the kernel's threads (e.g. to 1 inside a Dask worker)."""
    if n:
        import numba

        numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))


def compile_kernel() -> float:
    """Compile (or load from the cache) the kernel; return the seconds it took."""
    t0 = time.perf_counter()
    from . import batch_engine

    p = np.zeros((0, N_PAR))
    batch_engine.run_batch(p, np.zeros((0, _n_st())), np.zeros((0, 0, N_LOG)))
    return time.perf_counter() - t0


def _n_st() -> int:
    from .batch_kernel import N_ST

    return N_ST


def run_params(params: np.ndarray, events: int = 0, parallel: bool = True):
    """Run the kernel over the rows of ``params``.

    Returns ``(stats, logs)``: the statistics rows (layout ``ST_*``/``W_*`` of
    :mod:`.batch_kernel`) and the first ``events`` events per run
    (n × events × N_LOG: time, kind code, velocity before, after, lift, pressure, body, contact).
    """
    stats, logs, _ = run_series(params, 0, events, parallel)
    return stats, logs


def run_series(params: np.ndarray, rows: int, events: int = 0, parallel: bool = True):
    """:func:`run_params`, and the states at each run's first ``rows`` output times: ``(stats, logs,
    series)``, series n × rows × SERIES_COLUMNS (time, the MAX_STATE states, the two bodies' modes;
    NaN where a run has no such row)."""
    from . import batch_engine

    params = np.ascontiguousarray(params, dtype=np.float64)
    n = params.shape[0]
    stats = np.zeros((n, _n_st()))
    logs = np.zeros((n, int(events), N_LOG))
    series = np.full((n, int(rows), SERIES_COLUMNS), np.nan)
    if n and rows:     # one run at a time (the explorer's, ``run --engine batch``): its own compiled entry
        batch_engine.run_series(params, stats, logs, series)
    elif n and parallel:
        import numba

        # dynamic scheduling in chunks of about 1/32 of a thread's share: the runs differ in cost
        # (chatter takes more steps), and a static split stalls when one core is busy elsewhere
        with numba.parallel_chunksize(max(1, n // (32 * numba.get_num_threads()))):
            batch_engine.run_batch(params, stats, logs)
    elif n:
        batch_engine.run_serial(params, stats, logs)
    return stats, logs, series


def event_list(stats_row, log_rows):
    """The logged events of one run as dicts in the fields of EventRecord."""
    from .batch_kernel import ST_NLOG, ST_VTYPE

    names = L.BODY_NAMES[float(stats_row[ST_VTYPE])]
    n = min(int(stats_row[ST_NLOG]), log_rows.shape[0])
    out = []
    for t, kind, vb, va, x, p, body, contact in log_rows[:n]:
        out.append(dict(time=float(t), kind=KIND_NAMES[int(kind)], body=names[int(body)],
                        contact=CONTACT_NAMES[int(contact)], velocity_before=float(vb), velocity_after=float(va),
                        lift=float(x), pressure=float(p)))
    return out


def _balance(stored, net, through):
    return np.vectorize(balance_error, otypes=[float])(stored, net, through)


def mass_balance(pr: np.ndarray, y: np.ndarray, stats: np.ndarray | None = None) -> np.ndarray:
    """``model.mass_balance_error(y0, y_final)`` of each run: for the pilot valve, the larger of the
    inlet's and the chamber's (``PilotValveModel.mass_balance_error``); with an inlet line (given the
    statistics rows), also the line's and the supply volume's."""
    pilot = pr[:, L.VTYPE] == L.VT_PILOT
    disp = pr[:, L.DISP] != 0.0
    out = np.empty(pr.shape[0])
    d, p = ~pilot, pilot
    if d.any():
        yd, rd = y[d], pr[d]
        stored = rd[:, L.VOL] / rd[:, L.BETA] * (yd[:, 2] - rd[:, L.P_0])
        node = rd[:, L.LN_NODE] != 0.0
        if node.any():   # an end node stores its vapour cavity alone (LineValveModel.mass_balance_errors)
            i_cavity = 6 + np.where(rd[:, L.SU_RES] != 0.0, 1, 3)
            stored = np.where(node, -yd[np.arange(len(yd)), np.where(node, i_cavity, 0)], stored)
        net = yd[:, 3] - yd[:, 4] - yd[:, 5] - np.where(disp[d], rd[:, L.AP] * (yd[:, 0] - rd[:, L.X_0]), 0.0)
        out[d] = _balance(stored, net, np.abs(yd[:, 3]) + np.abs(yd[:, 4]) + np.abs(yd[:, 5]))
    if p.any():
        yp, rp = y[p], pr[p]
        lift = yp[:, 0] - rp[:, L.X_0]          # from rest on the seat, or at the static point (a steady start)
        p_ch0 = np.where(np.isnan(rp[:, L.PC_0]), rp[:, L.P_0], rp[:, L.PC_0])
        net_in = yp[:, 6] - yp[:, 7] - yp[:, 8] - yp[:, 10] - np.where(disp[p], rp[:, L.AP] * lift, 0.0)
        inlet = _balance(rp[:, L.VOL] / rp[:, L.BETA] * (yp[:, 4] - rp[:, L.P_0]), net_in,
                         np.abs(yp[:, 6]) + np.abs(yp[:, 7]) + np.abs(yp[:, 10]))
        net_ch = yp[:, 8] - yp[:, 9] + rp[:, L.A_CH] * lift
        chamber = _balance(rp[:, L.V_CH] / rp[:, L.BETA] * (yp[:, 5] - p_ch0), net_ch,
                           np.abs(yp[:, 8]) + np.abs(yp[:, 9]))
        out[p] = np.maximum(inlet, chamber)
    line = pr[:, L.LN_ON] != 0.0
    if line.any() and stats is not None:
        out[line] = np.maximum(out[line], line_balances(pr[line], y[line], stats[line]))
    outlet = pr[:, L.OL_ON] != 0.0
    if outlet.any() and stats is not None:
        out[outlet] = np.maximum(out[outlet], np.maximum(*outlet_balances(pr[outlet], y[outlet], stats[outlet])))
    return out


def line_balances(pr, y, st):
    """``LineValveModel.mass_balance_errors``: the larger of the line's and (pump supply) the supply volume's."""
    from ..lines.scheme import line_balance_error
    from .batch_kernel import ST_LINE_IN, ST_LINE_OUT, ST_LINE_STORED

    out = np.vectorize(line_balance_error, otypes=[float])(st[:, ST_LINE_STORED], st[:, ST_LINE_IN],
                                                            st[:, ST_LINE_OUT])
    pump = pr[:, L.SU_RES] == 0.0
    if pump.any():
        i = np.array([L.SHAPES[vt][0] for vt in pr[pump, L.VTYPE]], dtype=int)   # the line's inflow volume state
        rows = np.arange(len(i))
        yp, rp = y[pump], pr[pump]
        pumped, left = yp[rows, i + 2], yp[rows, i]
        supply = np.vectorize(line_balance_error, otypes=[float])(   # as the line's: relative to what passed
            rp[:, L.SU_VOL] / rp[:, L.BETA] * (yp[rows, i + 1] - rp[:, L.SU_P0]), pumped, left)
        out[pump] = np.maximum(out[pump], supply)
    return out


def cracking_pressures(pr: np.ndarray) -> np.ndarray:
    """``valve.cracking_pressure(tank)`` of each run: the pilot stage's for the pilot valve."""
    pilot = pr[:, L.VTYPE] == L.VT_PILOT
    return cracking_pressure(pr[:, L.P_T], np.where(pilot, pr[:, L.PL_F0], pr[:, L.F0]),
                             np.where(pilot, pr[:, L.PL_AP], pr[:, L.AP]))


def summarize(params: np.ndarray, stats: np.ndarray) -> dict:
    """Metric columns (numpy arrays) of a batch, named as in ``Result.summary``, for every valve type:
    the pressure is the inlet's, the lift and velocity the main body's (body 0)."""
    from . import batch_kernel as K
    from .batch_regimes import classify_stats

    pr, st = params, stats
    y = st[:, K.ST_Y:K.ST_Y + L.MAX_STATE]
    ip = np.where(pr[:, L.VTYPE] == L.VT_PILOT, 4, 2)
    rows = np.arange(len(pr))
    status = st[:, K.ST_STATUS].astype(int)
    cols = {
        "peak_pressure_pa": st[:, K.ST_PEAK_P].copy(),
        "peak_time_s": st[:, K.ST_PEAK_T].copy(),
        "final_pressure_pa": np.maximum(y[rows, ip], pr[:, L.P_VAP]),   # the liquid's (a cavity: p_v)
        "final_lift_m": y[:, 0].copy(),
        "final_velocity_m_s": y[:, 1].copy(),
        "cracking_pressure_pa": cracking_pressures(pr),
        "impacts": st[:, K.ST_IMPACTS].astype(np.int64),
        "seat_impacts": st[:, K.ST_SEAT_IMP].astype(np.int64),
        "stop_impacts": st[:, K.ST_STOP_IMP].astype(np.int64),
        "lift_off_time_s": st[:, K.ST_LIFTOFF_T].copy(),
        "first_impact_time_s": st[:, K.ST_FIRST_IMP_T].copy(),
        "mass_balance_error": mass_balance(pr, y, st),
        "steps": st[:, K.ST_STEPS].astype(np.int64),
        "rhs_evaluations": st[:, K.ST_NRHS].astype(np.int64),
    }
    cols.update(classify_stats(pr, st))
    line = pr[:, L.LN_ON] != 0.0
    if line.any():    # the line's cavitation, as LineValveModel.summary_extra
        cols["line_max_cavity_volume_m3"] = np.where(line, st[:, K.ST_LINE_CAV_MAX], np.nan)
        cols["line_min_pressure_pa"] = np.where(line, st[:, K.ST_LINE_P_MIN], np.nan)
    outlet = pr[:, L.OL_ON] != 0.0
    if outlet.any():   # OutletLineModel.summary_extra's figure of the run, and its balances
        cols["peak_back_pressure_pa"] = np.where(outlet, st[:, K.ST_OUT_PEAK], np.nan)
        cols["outlet_line_min_pressure_pa"] = np.where(outlet, st[:, K.ST_OUT_P_MIN], np.nan)
        from .batch_stats import ST_OUT_CAV_MAX

        cols["outlet_line_max_cavity_volume_m3"] = np.where(outlet, st[:, ST_OUT_CAV_MAX], np.nan)
        cavity, line = np.full(len(pr), np.nan), np.full(len(pr), np.nan)
        cavity[outlet], line[outlet] = outlet_balances(pr[outlet], y[outlet], st[outlet])
        cols["mass_balance_error_outlet_cavity"], cols["mass_balance_error_outlet_line"] = cavity, line
    ok = status == K.OK
    cols["status"] = np.where(ok, STATUS_OK, STATUS_FAILED).astype(object)
    cols["message"] = np.array([failure_message(pr[i], st[i]) if not ok[i] else "" for i in range(len(ok))],
                               dtype=object)
    return cols


def failure_message(pr_row, st_row) -> str:
    from . import batch_kernel as K

    code = int(st_row[K.ST_STATUS])
    if code == K.FAIL_IMPACTS:
        n = int(pr_row[L.MAX_IMPACTS])
        what = (f"more than {n} impacts (simulation.max_impacts): "
                "the motion accumulates impacts without sticking")
    elif code == K.FAIL_STEP:
        what = "integrator failed: the step size became too small"
    else:
        what = "integrator failed: the state is not finite"
    names = L.STATE_NAMES[float(pr_row[L.VTYPE])]
    y = st_row[K.ST_Y:K.ST_Y + len(names)]
    return f"{what} at t = {st_row[K.ST_FAIL_T]:.9g} s, state = " + ", ".join(
        f"{n}={v:.6g}" for n, v in zip(names, y))
