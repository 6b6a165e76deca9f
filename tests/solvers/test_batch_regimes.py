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
                       final_mode=int(st[K.ST_MODE]), seat=contact(K.W_N_SEAT), stop=contact(K.W_N_STOP),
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
        assert got["lift_amplitude_m"][i] == pytest.approx(want["lift_amplitude_m"], rel=1e-12)
