"""The reference solver against closed-form limits."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import reliefsim
from helpers import GPM, INCH, PSI, spring_mass_doc


def test_closed_valve_pressure_rises_at_q_beta_over_v(run1_doc):
    # a preload the pressure never reaches: dp/dt = Q·β/V exactly
    run1_doc["valve"]["preload"] = "10000 lbf"
    res = reliefsim.simulate(run1_doc)
    sc = res.scenario
    rate = sc.circuit.pump.value * sc.fluid.bulk_modulus / sc.circuit.volume
    t, p = res.series["time"], res.series["pressure"]
    np.testing.assert_allclose(p, sc.circuit.initial_pressure + rate * t, rtol=1e-12)
    assert res.summary["regime"] == "closed" and res.summary["impacts"] == 0
    # 77 in³/s · 225000 psi / 462 in³ = 37 500 psi/s
    assert rate / PSI == pytest.approx(37500.0, rel=1e-12)


def test_spring_mass_frequency_with_pressure_held():
    res = reliefsim.simulate(spring_mass_doc(pressure="700 psi"))
    sc = res.scenario
    p = sc.circuit.initial_pressure
    assert p == pytest.approx(700 * PSI, rel=1e-12)
    m, k, a, f0 = sc.valve.mass, sc.valve.spring_rate, sc.valve.pressure_area, sc.valve.preload
    w = math.sqrt(k / m)
    x_eq = (p * a - f0) / k
    s = res.series
    assert np.all(s["pressure"] == p)
    # first half period: x(t) = x_eq (1 − cos ωt), from the seat
    half = s["time"] < math.pi / w
    np.testing.assert_allclose(s["lift"][half], x_eq * (1 - np.cos(w * s["time"][half])), atol=1e-9 * x_eq)
    # the lift maxima come every 2π/ω: frequency sqrt(k/m)/2π (maxima refined by a parabola)
    x, t = s["lift"], s["time"]
    i = np.where((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1
    dt = t[1] - t[0]
    t_max = t[i] + 0.5 * dt * (x[i - 1] - x[i + 1]) / (x[i - 1] - 2 * x[i] + x[i + 1])
    assert len(t_max) >= 3
    assert 1 / np.diff(t_max).mean() == pytest.approx(w / (2 * math.pi), rel=1e-4)
    assert w / (2 * math.pi) == pytest.approx(sc.valve.natural_frequency())


def test_drop_onto_stop_impact_time_and_rebound():
    doc = spring_mass_doc(pressure="700 psi", max_lift="0.03 in", stop_restitution=0.7)
    res = reliefsim.simulate(doc)
    sc = res.scenario
    m, k, a, f0 = sc.valve.mass, sc.valve.spring_rate, sc.valve.pressure_area, sc.valve.preload
    w = math.sqrt(k / m)
    x_eq = (700 * PSI * a - f0) / k
    xm = sc.valve.max_lift
    assert xm < 2 * x_eq                                   # it does reach the stop
    t_hit = math.acos(1 - xm / x_eq) / w
    v_hit = x_eq * w * math.sin(w * t_hit)
    stop = [e for e in res.events if e.kind == "stop impact"][0]
    assert abs(stop.time - t_hit) < 1e-9
    assert stop.velocity_before == pytest.approx(v_hit, rel=1e-8)
    assert stop.velocity_after == pytest.approx(-0.7 * v_hit, rel=1e-8)


def _equilibrium(sc, flow):
    """Static operating point by root finding: force balance and Q_valve = Q."""
    v, fl = sc.valve, sc.fluid

    def residual(x):
        p = (v.preload + v.spring_rate * x) / v.pressure_area
        return v.discharge_coefficient * v.flow_area.area(x) * math.sqrt(2 * p / fl.density) - flow

    x = brentq(residual, 1e-12, v.max_lift, xtol=1e-16, rtol=1e-15)
    return x, (v.preload + v.spring_rate * x) / v.pressure_area


def test_overdamped_run_settles_at_the_closed_form_equilibrium(run1_doc):
    run1_doc["valve"]["damping"] = "3 lbf*s/in"      # far above the Hopf value (~0.145 lbf·s/in)
    run1_doc["simulation"]["duration"] = "1.5 s"
    run1_doc["simulation"]["output_step"] = "10 ms"
    res = reliefsim.simulate(run1_doc)
    x_eq, p_eq = _equilibrium(res.scenario, 77 * INCH**3)
    s = res.summary
    assert s["regime"] == "steady" and s["impacts"] == 0
    assert s["final_lift_m"] == pytest.approx(x_eq, rel=1e-6)
    assert s["final_pressure_pa"] == pytest.approx(p_eq, rel=1e-6)
    assert s["final_valve_flow_m3_s"] == pytest.approx(77 * INCH**3, rel=1e-6)


@pytest.mark.parametrize("name", ["thesis-run1", "thesis-run2"])
def test_mass_balance(scenarios_dir, name):
    res = reliefsim.simulate(scenarios_dir / f"{name}.toml")
    assert res.summary["complete"]
    assert res.summary["mass_balance_error"] <= 1e-8


def test_mass_balance_check_detects_a_leak(run1_doc):
    """The check must be able to fail: remove pumped volume behind the solver's back."""
    from reliefsim.solvers.hybrid import integrate

    sc = reliefsim.load_scenario(run1_doc)
    model = sc.model()
    raw = integrate(model, sc.options)
    y1 = raw.y_final.copy()
    y1[3] *= 1 + 1e-6                                     # 1 ppm more pumped volume than the pressure shows
    assert model.mass_balance_error(raw.y_initial, y1) > 1e-6


def test_undamped_thesis_valve_does_not_settle(scenarios_dir):
    """With zero damping the operating point is unstable: the exact solver chatters."""
    res = reliefsim.simulate(scenarios_dir / "thesis-run1.toml")
    assert res.summary["regime"] in ("chatter", "irregular")
    assert res.summary["seat_impacts"] > 5


def test_run2_ends_pinned_on_the_stop(scenarios_dir):
    res = reliefsim.simulate(scenarios_dir / "thesis-run2.toml")
    s = res.summary
    assert s["regime"] == "pinned"
    assert s["final_lift_m"] == pytest.approx(0.029 * INCH, rel=1e-12)
    kinds = [e.kind for e in res.events]
    assert "stop impact" in kinds and kinds[-1] == "stick"


def test_pump_gpm_matches_in3_per_s():
    assert 20 * GPM / INCH**3 == pytest.approx(77.0, rel=1e-3)
