"""Regime of each run of a batch, from the kernel's streaming window statistics.

This is :func:`reliefsim.analysis.regimes.classify_stats` (the specification
in ``docs/regimes.md``) vectorised over the runs of a batch. The kernel's
samples are the rows the reference solver stores: its output grid (every
``simulation.output_step``) plus one row after every event; its lift maxima
are the downward velocity zero crossings between consecutive free samples
with no impact between them, timed by linear interpolation, as in
:func:`reliefsim.analysis.regimes.lift_maxima`. ``final_mode`` is the mode of
the last sample.
"""

from __future__ import annotations

import numpy as np

from ..analysis.regimes import CHATTER_CV, MIN_IMPACTS, STEADY_TOL


def _contact(st, base):
    count = st[:, base]
    first, last, mean, m2 = st[:, base + 1], st[:, base + 2], st[:, base + 3], st[:, base + 4]
    n_int = np.maximum(count - 1.0, 1.0)
    std = np.sqrt(np.maximum(m2, 0.0) / n_int)
    ok = (count >= 2) & (last > first)
    rate = np.where(ok, (count - 1.0) / np.where(ok, last - first, 1.0), 0.0)
    return count, mean, std, rate


def classify_stats(params: np.ndarray, stats: np.ndarray) -> dict:
    """Columns ``regime``, ``dominant_frequency_hz``, ``impact_rate_hz``,
    ``lift_amplitude_m``, ``pressure_amplitude_pa``, ``regime_window_s``."""
    from . import batch_kernel as K
    from . import batch_physics as P

    st = stats
    n = st.shape[0]
    span = st[:, K.W_TEND] - st[:, K.W_T]
    c_seat, m_seat, s_seat, r_seat = _contact(st, K.W_N_SEAT)
    c_stop, m_stop, s_stop, r_stop = _contact(st, K.W_N_STOP)
    n_imp = c_seat + c_stop
    stop_busier = c_stop > c_seat
    b_count = np.where(stop_busier, c_stop, c_seat)
    b_mean = np.where(stop_busier, m_stop, m_seat)
    b_std = np.where(stop_busier, s_stop, s_seat)
    b_rate = np.where(stop_busier, r_stop, r_seat)
    samples = st[:, K.W_NPTS] > 0
    x_rng = st[:, K.W_XMAX] - st[:, K.W_XMIN]
    p_rng = st[:, K.W_PMAX] - st[:, K.W_PMIN]
    quiet = st[:, K.W_EVENTS] == 0
    all_seat = samples & (st[:, K.W_MODE] == 1)
    all_stop = samples & (st[:, K.W_MODE] == 2)
    final = st[:, K.W_PREV_MODE]
    nmax = st[:, K.W_NMAX]
    dt_max = st[:, K.W_TMAX_LAST] - st[:, K.W_TMAX_FIRST]
    has_f = (nmax >= 2) & (dt_max > 0)
    f_lift = np.where(has_f, (nmax - 1.0) / np.where(has_f, dt_max, 1.0), 0.0)
    still = (x_rng <= STEADY_TOL * params[:, P.XMAX]) & (p_rng <= STEADY_TOL * np.maximum(np.abs(st[:, K.W_PMAX]), 1.0))

    regime = np.empty(n, dtype=object)
    freq = np.zeros(n)
    undecided = np.ones(n, bool)

    def assign(mask, name, f=None):
        m = mask & undecided
        regime[m] = name
        if f is not None:
            freq[m] = f[m]
        undecided[m] = False

    many = n_imp >= MIN_IMPACTS
    regular = (b_count >= MIN_IMPACTS) & (b_mean > 0.0) & (b_std <= CHATTER_CV * b_mean)
    assign(many & regular, "chatter", b_rate)
    assign(many, "irregular", b_rate)
    assign(all_seat & quiet, "closed")
    assign(all_stop & quiet, "pinned")
    assign(final == 1, "closed")
    assign(final == 2, "pinned")
    assign(n_imp > 0, "irregular", b_rate)
    assign(still, "steady")
    assign(undecided, "oscillating", f_lift)
    return {
        "regime": regime,
        "dominant_frequency_hz": freq,
        "impact_rate_hz": np.where(span > 0, n_imp / np.where(span > 0, span, 1.0), 0.0),
        "lift_amplitude_m": np.where(samples, 0.5 * x_rng, 0.0),
        "pressure_amplitude_pa": np.where(samples, 0.5 * p_rng, 0.0),
        "regime_window_s": span,
    }
