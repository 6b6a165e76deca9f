"""An inlet line in the batch engine: the same runs as the reference solver's line model.

The kernel steps the line with the same loops (:mod:`reliefsim.lines.scheme`, compiled) and
couples it to the valve as :class:`reliefsim.lines.coupled.LineValveModel` does; the two
engines integrate with different Runge–Kutta pairs at rtol 1e-8, so they agree as the
agreement matrix asks (peak and final pressure within 1e-5 relative, the same events within
1e-7 s, the same regime), not bit for bit. The volume balance closes to round-off in both
(tests/lines/test_volume_balance.py).
"""

from __future__ import annotations

import pytest

import reliefsim
from helpers import SCENARIOS
from reliefsim.simulation import simulate, simulate_many

pytest.importorskip("numba")

PIPE = SCENARIOS / "thesis-run1-inlet-pipe.toml"
HOSE = SCENARIOS / "si-cartridge-hose.toml"
HOSE_PIPE = SCENARIOS / "si-cartridge-hose-pipe.toml"      # two segments in series
PRESSURE_RTOL = 1e-5
EVENT_ATOL = 1e-7
LINE = {"circuit.inlet_line.length": "0.6 m", "circuit.inlet_line.diameter": "0.5 in",
        "circuit.inlet_line.wave_speed": "1250 m/s"}

# The chattering runs whose line cavitates end on pressure fronts of up to 5e10 Pa/s: there the two Runge–Kutta
# pairs' event times at rtol 1e-8 (1.5e-9 s apart, well inside EVENT_ATOL) already move the final pressure by
# 1e-5. They run at rtol 1e-10, a stricter check of the same model: the events then agree to 2e-11 s and the
# pressures to 3e-7.
TIGHT = {"simulation.rtol": 1e-10}
# The valve's inlet as the line's end node (valve_volume = 0): no cavity softens the chatter, whose impacts then
# amplify a difference of the two pairs' errors some 50-fold from one to the next, and atol (not rtol) bounds the
# poppet's error. These cases run with both at 1e-11 and stop before the fifth impact of the pipe's chatter
# (at 18.4 ms; at 1e-12 the engines agree to 3e-5 on the final pressure after it, 1e-11 to 1e-12 moves it 8e-5).
NODE = {"circuit.inlet_line.valve_volume": "0 in^3", "simulation.rtol": 1e-11, "simulation.atol": 1e-11}

CASES = [
    ("hose, pump supply, friction", HOSE, {"simulation.duration": "30 ms"}),
    ("hose then pipe, two segments", HOSE_PIPE, {"simulation.duration": "20 ms", **TIGHT}),
    # 19 ms, not 20: with the line's vapour cavities the run at 20 ms ends on a pressure front of 3.5e9 Pa/s,
    # where the event tolerance (1e-7 s) alone is 1.8e-4 of the final pressure; at 19 ms the two agree to 5e-7
    ("pipe, chatter", PIPE, {"simulation.duration": "19 ms", **TIGHT}),
    ("hose, unsteady friction (Trikha)", HOSE, {"simulation.duration": "30 ms", "circuit.inlet_line.friction": "trikha"}),
    ("pipe, unsteady friction (Vardy-Brown), chatter", PIPE, {"simulation.duration": "20 ms", **TIGHT,
                                                            "circuit.inlet_line.friction": "unsteady"}),
    ("pipe, reservoir supply", PIPE, {"simulation.duration": "12 ms", "circuit.inlet_line.supply": "reservoir",
                                      "circuit.inlet_line.supply_pressure": "700 psi"}),
    ("pilot valve behind a line", SCENARIOS / "pilot-3000psi.toml", {"simulation.duration": "25 ms", **LINE}),
    ("differential valve behind a line", SCENARIOS / "differential-oring.toml",
     {"simulation.duration": "25 ms", **LINE}),
    # the valve's inlet as the line's end node (valve_volume = 0, physics.node): projected at grid times and impacts
    ("pipe, end node, chatter", PIPE, {"simulation.duration": "16 ms", **NODE}),
    ("pipe, end node, displacement flow, reservoir", PIPE,
     {"simulation.duration": "16 ms", **NODE, "valve.displacement_flow": True,
      "circuit.inlet_line.supply": "reservoir", "circuit.inlet_line.supply_pressure": "700 psi"}),
    ("hose, end node, the load shutting, vapour at the node", HOSE, {"simulation.duration": "30 ms", **NODE}),
    ("differential valve behind a line, end node", SCENARIOS / "differential-oring.toml",
     {"simulation.duration": "25 ms", **LINE, **NODE}),
]


@pytest.mark.parametrize("name,path,over", CASES, ids=[c[0] for c in CASES])
def test_the_batch_engine_runs_a_line_as_the_reference_does(name, path, over):
    sc = reliefsim.load_scenario(path, over)
    assert sc.circuit.inlet_line is not None
    ref = simulate(sc)
    got = simulate(sc, engine="batch")
    r, b = ref.summary, got.summary
    assert r["complete"] and b["complete"], (r["message"], b["message"])
    for key in ("peak_pressure_pa", "final_pressure_pa"):
        assert b[key] == pytest.approx(r[key], rel=PRESSURE_RTOL), key
    assert b["regime"] == r["regime"] and b["impacts"] == r["impacts"]
    for key in ("line_wave_speed_m_s", "line_travel_time_s", "line_quarter_wave_hz", "line_joukowsky_surge_pa"):
        assert b[key] == r[key], key                  # the line's figures in both summaries
    assert [(e.kind, e.body, e.contact) for e in got.events] == [(e.kind, e.body, e.contact) for e in ref.events]
    assert max((abs(e.time - f.time) for e, f in zip(got.events, ref.events)), default=0.0) < EVENT_ATOL
    # round-off in both. An end node stores nothing but its vapour cavity, so the balance's scale falls to its floor,
    # 1e-6 of the volume that passed (physics.balance.balance_error): the round-off of the volume integrals there
    # (3e-22 m³ of 3.7e-6 m³ in the hose's first 12 ms) reads as 1e-10 to 1e-9
    limit = 1e-8 if sc.circuit.inlet_line.valve_volume == 0.0 else 1e-9
    assert r["mass_balance_error"] < limit and b["mass_balance_error"] < limit


def test_the_batch_engine_is_the_automatic_choice_for_a_line_and_much_faster():
    import time

    sc = reliefsim.load_scenario(PIPE, {"simulation.duration": "10 ms"})
    simulate(sc, engine="batch")                         # compiled (or loaded from the cache) outside the timing,
    simulate_many([sc])                                  # the batch kernel of simulate_many too
    t0 = time.process_time()
    (d,) = simulate_many([sc])
    batch = time.process_time() - t0
    t0 = time.process_time()
    simulate(sc)
    reference = time.process_time() - t0
    assert d["engine"] == "batch" and d["status"] == "ok"
    assert batch < reference / 5.0, (batch, reference)


def test_a_line_changes_the_batch_result():
    """The kernel does use the line: the same valve without it peaks elsewhere."""
    sc = reliefsim.load_scenario(PIPE, {"simulation.duration": "20 ms"})
    bare = sc.with_overrides({"circuit.inlet_line.enabled": False})
    a, b = simulate_many([sc, bare], engine="batch")
    assert abs(a["peak_pressure_pa"] / b["peak_pressure_pa"] - 1.0) > 0.05


def test_the_engines_agree_at_the_sweeps_tolerance_on_a_chatter_design_of_the_line_sweep():
    """Design 500 of ``sweeps/inlet-pipe.toml`` (1.251 m, 18.4 GPM, 30 ms, rtol 1e-6): both engines' peak within
    1e-3 and final pressure within 2e-3 of each other (the reference's peak is within 2e-7 of its rtol 1e-10
    value). The batch engine went on after a line's grid time with the step the controller had wished; that step
    misjudged the valve cavity's fast answer to C⁺'s kink there, and the peak came out 1.3e-2 high, the final
    pressure 1.5e-2 off."""
    sc = reliefsim.load_scenario(PIPE, {"circuit.inlet_line.length": "1.2513602199964224 m",
                                        "circuit.pump.flow": "0.0011604436834949823 m^3/s",
                                        "simulation.duration": "30 ms", "simulation.rtol": 1e-6})
    a, b = simulate(sc).summary, simulate(sc, engine="batch").summary
    assert a["regime"] == b["regime"] == "chatter" and a["impacts"] == b["impacts"] == 9
    assert b["peak_pressure_pa"] == pytest.approx(a["peak_pressure_pa"], rel=1e-3)
    assert b["final_pressure_pa"] == pytest.approx(a["final_pressure_pa"], rel=2e-3)
