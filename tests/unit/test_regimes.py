"""Regime classifier: constructed cases of each kind, the streaming statistics, the thesis runs."""

from __future__ import annotations

import numpy as np
import pytest

import reliefsim
from helpers import SCENARIOS
from reliefsim.analysis.regimes import (CHATTER_CV, WindowStats, classify, classify_stats, lift_maxima,
                                        window_stats)

XMAX = 1e-3
P0 = 5e6


def _free_sine(freq=150.0, amp=1e-4, x0=5e-4, dur=0.1, n=20001, growth=0.0):
    t = np.linspace(0.0, dur, n)
    env = amp * np.exp(growth * t)
    x = x0 + env * np.sin(2 * np.pi * freq * t)
    v = env * (growth * np.sin(2 * np.pi * freq * t) + 2 * np.pi * freq * np.cos(2 * np.pi * freq * t))
    p = P0 + 1e4 * np.sin(2 * np.pi * freq * t + 0.3)
    return t, x, v, p, np.zeros(n, int)


def _impacting(impact_times, dur, n=20001, contact="seat"):
    """Lift that returns to the seat (or stop) at the given instants: parabolic hops between them."""
    t = np.linspace(0.0, dur, n)
    edges = np.concatenate([[0.0], np.sort(impact_times), [dur]])
    x = np.zeros(n)
    v = np.zeros(n)
    for a, b in zip(edges[:-1], edges[1:]):
        s = (t >= a) & (t < b)
        h = 4 * 0.5 * XMAX * (t[s] - a) * (b - t[s]) / (b - a) ** 2
        x[s] = h if contact == "seat" else XMAX - h
        v[s] = (4 * 0.5 * XMAX * (a + b - 2 * t[s]) / (b - a) ** 2) * (1 if contact == "seat" else -1)
    kind = f"{contact} impact"
    return t, x, v, P0 + 1e5 * x / XMAX, np.zeros(n, int), list(impact_times), [kind] * len(impact_times)


def test_closed():
    t = np.linspace(0, 0.05, 51)
    out = classify(t, 0 * t, P0 * (0.9 + t), np.ones(51, int), [], [], XMAX)
    assert out["regime"] == "closed" and out["dominant_frequency_hz"] == 0.0


def test_pinned_after_early_impacts_and_settling_in_the_window():
    t = np.linspace(0, 0.05, 501)
    mode = np.where(t >= 0.02, 2, 0)
    x = np.where(mode == 2, XMAX, XMAX * t / 0.02)
    ev_t, ev_k = [0.019, 0.0195, 0.02, 0.02], ["stop impact"] * 3 + ["stick"]
    assert classify(t, x, P0 + 0 * t, mode, ev_t, ev_k, XMAX, velocity=np.gradient(x, t))["regime"] == "pinned"
    # the last two impacts and the stick fall inside the window: still pinned (ends stuck, < 3 impacts)
    mode2 = np.where(t >= 0.04, 2, 0)
    out = classify(t, np.where(mode2 == 2, XMAX, 0.5 * XMAX), P0 + 0 * t, mode2, [0.039, 0.04, 0.04],
                   ["stop impact", "stop impact", "stick"], XMAX)
    assert out["regime"] == "pinned"


def test_steady_and_the_steady_tolerance():
    t, x, v, p, m = _free_sine(amp=1e-9)
    p = P0 + 0 * t
    assert classify(t, x, p, m, [], [], XMAX, velocity=v)["regime"] == "steady"
    t, x, v, p, m = _free_sine(amp=1e-6)
    assert classify(t, x, P0 + 0 * t, m, [], [], XMAX, velocity=v)["regime"] == "oscillating"


def test_oscillating_frequency_and_amplitude():
    t, x, v, p, m = _free_sine(freq=173.0, amp=1.5e-4)
    out = classify(t, x, p, m, [], [], XMAX, velocity=v)
    assert out["regime"] == "oscillating"
    assert out["dominant_frequency_hz"] == pytest.approx(173.0, rel=1e-4)
    assert out["lift_amplitude_m"] == pytest.approx(1.5e-4, rel=1e-3)
    assert out["pressure_amplitude_pa"] == pytest.approx(1e4, rel=1e-3)
    assert out["impact_rate_hz"] == 0.0
    # without the velocity the maxima come from the lift's gradient
    assert classify(t, x, p, m, [], [], XMAX)["dominant_frequency_hz"] == pytest.approx(173.0, rel=1e-3)


@pytest.mark.parametrize("contact", ["seat", "stop"])
def test_chatter_at_either_contact(contact):
    times = np.arange(0.002, 0.1, 1 / 240.0)
    t, x, v, p, m, ev_t, ev_k = _impacting(times, 0.1, contact=contact)
    out = classify(t, x, p, m, ev_t, ev_k, XMAX, velocity=v)
    assert out["regime"] == "chatter"
    assert out["dominant_frequency_hz"] == pytest.approx(240.0, rel=1e-9)
    n_win = np.sum(times >= 0.07)
    assert out["impact_rate_hz"] == pytest.approx(n_win / 0.03, rel=1e-9)


def test_irregular_impacts():
    rng = np.random.default_rng(1)
    times = np.cumsum(rng.uniform(0.5e-3, 8e-3, 60))
    times = times[times < 0.1]
    t, x, v, p, m, ev_t, ev_k = _impacting(times, 0.1)
    assert classify(t, x, p, m, ev_t, ev_k, XMAX, velocity=v)["regime"] == "irregular"
    # one or two impacts in the window and a free end: irregular too
    t, x, v, p, m, ev_t, ev_k = _impacting(np.array([0.08, 0.09]), 0.1)
    assert classify(t, x, p, m, ev_t, ev_k, XMAX, velocity=v)["regime"] == "irregular"


@pytest.mark.parametrize("cv,regime", [(0.5 * CHATTER_CV, "chatter"), (2.0 * CHATTER_CV, "irregular")])
def test_chatter_threshold_on_the_interval_spread(cv, regime):
    # intervals alternating d(1 ± cv): population CV is exactly cv
    d = 4e-3 * (1 + cv * np.tile([1.0, -1.0], 20))
    times = 0.001 + np.cumsum(d)
    times = times[times < 0.1]
    t, x, v, p, m, ev_t, ev_k = _impacting(times, 0.1)
    assert classify(t, x, p, m, ev_t, ev_k, XMAX, velocity=v)["regime"] == regime


def test_maxima_skip_impacts_and_contacts():
    # a free-flight maximum, then an impact at the stop with rebound: the stop impact is no maximum
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    x = np.array([0.0, 0.9, 1.0, 0.9, 0.5])
    v = np.array([1.0, 0.5, -0.2, -0.5, -0.5])
    tm, xm = lift_maxima(t, x, v, np.zeros(5, int), [2.0], ["stop impact"])
    assert tm.size == 0
    tm, xm = lift_maxima(t, x, v, np.zeros(5, int))
    assert tm[0] == pytest.approx(1.0 + 0.5 / 0.7)
    tm, _ = lift_maxima(t, x, v, np.array([0, 2, 2, 0, 0]))
    assert tm.size == 0


def test_streaming_accumulation_matches_batch_classification():
    t, x, v, p, m = _free_sine(freq=90.0, amp=2e-4, growth=5.0)
    t_w = t[-1] - 0.3 * (t[-1] - t[0])
    s = WindowStats(t_start=t_w)
    for i in range(1, t.size):   # what a kernel does: one sample at a time
        if t[i] >= t_w:
            s.add_sample(t[i], x[i], p[i], m[i])
        if v[i - 1] > 0.0 >= v[i]:
            tm = t[i - 1] + v[i - 1] / (v[i - 1] - v[i]) * (t[i] - t[i - 1])
            if tm >= t_w:
                s.add_maximum(tm)
    ref = window_stats(t, x, p, m, [], [], v)
    assert (s.n_max, s.t_first_max, s.t_last_max) == (ref.n_max, ref.t_first_max, ref.t_last_max)
    assert classify_stats(s, XMAX) == classify_stats(ref, XMAX)


# ---------------------------------------------------------------- the real solver
def test_thesis_runs():
    r2 = reliefsim.simulate(reliefsim.load_scenario(SCENARIOS / "thesis-run2.toml"))
    assert r2.summary["regime"] == "pinned"
    assert r2.summary["impact_rate_hz"] == 0.0 and r2.summary["lift_amplitude_m"] == 0.0
    r1 = reliefsim.simulate(reliefsim.load_scenario(SCENARIOS / "thesis-run1.toml"))
    s = r1.summary
    assert s["regime"] == "chatter"
    seat = [e.time for e in r1.events if e.kind == "seat impact" and e.time >= 0.7 * s["duration_s"]]
    assert s["dominant_frequency_hz"] == pytest.approx((len(seat) - 1) / (seat[-1] - seat[0]), rel=1e-12)
    for key in ("dominant_frequency_hz", "lift_amplitude_m", "pressure_amplitude_pa", "impact_rate_hz"):
        assert isinstance(s[key], float)
    rd = reliefsim.simulate(reliefsim.load_scenario(SCENARIOS / "thesis-run1-damped.toml"))
    assert rd.summary["regime"] == "steady"


def test_growing_oscillation_without_impacts_is_oscillating():
    from reliefsim.analysis.stability import analyze, perturbation_run

    sc = reliefsim.load_scenario(SCENARIOS / "thesis-run1.toml")
    lin = analyze(sc, damping=0.5 * analyze(sc).critical_damping_n_s_m)
    f = lin.oscillation_frequency_hz
    res, _ = perturbation_run(sc, 1e-3 * lin.operating_point.lift_m, 12 / f, 1 / (100 * f),
                              damping=lin.damping_n_s_m)
    assert res.summary["impacts"] == 0
    assert res.summary["regime"] == "oscillating"
    assert res.summary["dominant_frequency_hz"] == pytest.approx(f, rel=0.01)
