"""The vectorised regime classifier of the batch engine equals the specification.

Kernel statistics of a set of varied runs are fed both to
:func:`reliefsim.solvers.batch_regimes.classify_stats` and, row by row, to the
reference :func:`reliefsim.analysis.regimes.classify_stats`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reliefsim.analysis.regimes import ContactStats, WindowStats
from reliefsim.analysis.regimes import classify_stats as reference_classify
from reliefsim.scenario.loader import load_scenario

pytest.importorskip("numba")
RUN1 = Path(__file__).resolve().parents[2] / "scenarios" / "thesis-run1.toml"


def _window_stats(st, K):
    def contact(base):
        c = ContactStats(count=int(st[base]), first=st[base + 1], last=st[base + 2],
                         n_int=max(int(st[base]) - 1, 0), mean_int=st[base + 3], m2_int=st[base + 4])
        return c

    mode = st[K.W_MODE]
    return WindowStats(t_start=st[K.W_T], t_end=st[K.W_TEND], n_samples=int(st[K.W_NPTS]),
                       lift_min=st[K.W_XMIN], lift_max=st[K.W_XMAX], p_min=st[K.W_PMIN], p_max=st[K.W_PMAX],
                       all_seat=mode == 1, all_stop=mode == 2, n_events=int(st[K.W_EVENTS]),
                       final_mode=int(st[K.W_PREV_MODE]), seat=contact(K.W_N_SEAT), stop=contact(K.W_N_STOP),
                       n_max=int(st[K.W_NMAX]), t_first_max=st[K.W_TMAX_FIRST], t_last_max=st[K.W_TMAX_LAST])


def test_vectorised_classifier_matches_the_specification():
    from reliefsim.solvers import batch, batch_kernel as K, batch_physics as P
    from reliefsim.solvers.batch_regimes import classify_stats

    sc = load_scenario(RUN1, {"simulation.rtol": 1e-6, "simulation.duration": "40 ms"})
    rng = np.random.default_rng(7)
    rows = np.tile(batch.pack_one(sc), (150, 1))
    rows[:, P.K_SPRING] *= rng.uniform(0.5, 2.0, 150)
    rows[:, P.DAMP] = rng.choice([0.0, 5.0, 50.0, 300.0], 150)
    rows[:, P.XMAX] *= rng.choice([0.05, 0.2, 1.0], 150)
    rows[:, P.PU_VAL] *= rng.uniform(0.2, 1.5, 150)
    stats, _ = batch.run_params(rows)
    got = classify_stats(rows, stats)
    assert len(set(got["regime"])) >= 4
    for i in range(len(rows)):
        want = reference_classify(_window_stats(stats[i], K), rows[i, P.XMAX])
        assert got["regime"][i] == want["regime"], i
        assert got["dominant_frequency_hz"][i] == pytest.approx(want["dominant_frequency_hz"], rel=1e-12)
        for key in ("lift_amplitude_m", "pressure_amplitude_pa", "impact_rate_hz", "regime_window_s"):
            assert got[key][i] == pytest.approx(want[key], rel=1e-12), (i, key)


def _synthetic_cases(n, seed=11):
    """Window statistics that probe each criterion of docs/regimes.md, as kernel rows and WindowStats."""
    from reliefsim.solvers import batch_kernel as K

    rng = np.random.default_rng(seed)
    t0, t1 = 0.042, 0.06
    for _ in range(n):
        st = np.zeros(K.N_ST)
        st[K.W_T], st[K.W_TEND] = t0, t1
        w = WindowStats(t_start=t0, t_end=t1)
        for base, contact in ((K.W_N_SEAT, w.seat), (K.W_N_STOP, w.stop)):
            count = int(rng.choice([0, 0, 0, 1, 2, 3, 4, 6]))
            jitter = rng.choice([0.0, 0.05, 0.15, 0.25, 1.0])   # spread of the intervals around CHATTER_CV
            dts = 1e-3 * (1.0 + jitter * rng.uniform(-1, 1, count))
            t = t0 + 1e-4 * rng.uniform()
            for d in dts:
                K._wimpact(st, t, base)
                contact.add(t)
                t += d
        n_imp = w.impacts
        w.n_events = n_imp + int(rng.choice([0, 0, 1, 2]))
        st[K.W_EVENTS] = w.n_events
        w.n_samples = int(rng.choice([0, 5, 19]))
        st[K.W_NPTS] = w.n_samples
        mode = int(rng.choice([0, 1, 2, 3]))      # 3: the mode changed within the window
        st[K.W_MODE] = mode
        w.all_seat, w.all_stop = mode == 1, mode == 2
        w.final_mode = int(rng.choice([0, 1, 2])) if mode == 3 else (mode if w.n_samples else 0)
        st[K.W_PREV_MODE] = w.final_mode
        x_max = 1e-3
        w.lift_min = rng.uniform(0, x_max)
        w.lift_max = w.lift_min + x_max * STEADY_TOL * rng.choice([0.0, 0.5, 2.0, 1e3])
        w.p_max = rng.choice([-1.0, 1.0]) * rng.choice([0.3, 2.0, 5e6])
        w.p_min = w.p_max - STEADY_TOL * max(abs(w.p_max), 1.0) * rng.choice([0.0, 0.5, 2.0, 1e3])
        st[K.W_XMIN], st[K.W_XMAX], st[K.W_PMIN], st[K.W_PMAX] = w.lift_min, w.lift_max, w.p_min, w.p_max
        w.n_max = int(rng.choice([0, 1, 2, 7]))
        if w.n_max:
            w.t_first_max = t0 + 1e-3 * rng.uniform()
            w.t_last_max = w.t_first_max + (w.n_max - 1) * 3e-3
        st[K.W_NMAX], st[K.W_TMAX_FIRST], st[K.W_TMAX_LAST] = w.n_max, w.t_first_max, w.t_last_max
        yield st, w, x_max


STEADY_TOL = 1e-4


def test_vectorised_classifier_matches_the_specification_on_edge_cases():
    """Busiest contact only, ties to the seat, max(|p_max|, 1 Pa), closed/pinned, frequencies."""
    from reliefsim.solvers import batch, batch_physics as P
    from reliefsim.solvers.batch_regimes import classify_stats

    cases = list(_synthetic_cases(3000))
    stats = np.vstack([c[0] for c in cases])
    rows = np.zeros((len(cases), batch.N_PAR))
    rows[:, P.XMAX] = [c[2] for c in cases]
    got = classify_stats(rows, stats)
    seen = set()
    for i, (st, w, x_max) in enumerate(cases):
        want = reference_classify(w, x_max)
        seen.add(want["regime"])
        for key in ("dominant_frequency_hz", "impact_rate_hz", "lift_amplitude_m", "pressure_amplitude_pa",
                    "regime_window_s"):
            assert got[key][i] == pytest.approx(want[key], rel=1e-12, abs=1e-300), (i, key)
        assert got["regime"][i] == want["regime"], (i, w)
    assert seen == {"closed", "steady", "pinned", "oscillating", "chatter", "irregular"}


def test_grid_times_equal_the_reference_output_grid():
    """The kernel samples the reference's rows: k·output_step to 12 significant digits, plus the end."""
    import math

    from reliefsim.solvers.batch_kernel import grid_time

    for dt in (1e-3, 1e-4, 2.5e-4, 7e-4, 1e-3 / 3, 3.3e-5, 0.0123):
        for duration in (0.06, 0.04, 0.15, 0.0123, 0.1 + 0.2):
            n_out = int(math.floor(duration / dt + 1e-9))
            want = [float(f"{k * dt:.12g}") for k in range(n_out + 1)]
            if duration - want[-1] > 1e-12 * duration:
                want.append(duration)
            got = [grid_time(j, dt, n_out, duration) for j in range(len(want))]
            assert got == want, (dt, duration)
