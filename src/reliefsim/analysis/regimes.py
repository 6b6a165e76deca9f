"""Regime of a transient, judged over the last part of the run.

Criteria (also in ``docs/regimes.md``), over the *window*, the last
``window`` fraction (default 30 %) of the run, for the main poppet:

* ``chatter``     -- at least 3 impacts in the window, at a regular rate
  (coefficient of variation of the intervals between impacts at the same
  contact ≤ 0.2, or the intervals repeat with a period of 2–4 impacts);
* ``irregular``   -- at least 3 impacts in the window, not regular;
* ``closed``      -- on the seat for the whole window (no impact);
* ``pinned``      -- on the stop for the whole window;
* ``steady``      -- free, and lift and pressure vary by less than
  ``steady_tol`` (relative to max_lift and to the mean pressure);
* ``oscillating`` -- otherwise: free motion without impacts (a limit cycle or
  a slowly decaying oscillation).
"""

from __future__ import annotations

import numpy as np

REGIMES = ("closed", "steady", "pinned", "oscillating", "chatter", "irregular")


def classify(time, lift, pressure, mode, event_times, event_kinds, max_lift,
             window: float = 0.3, steady_tol: float = 1e-4) -> dict:
    """Classify and measure the end of a transient.

    Parameters
    ----------
    time, lift, pressure : array_like
        Time series [s, m, Pa] (grid plus event rows).
    mode : array_like of int
        Contact mode of the main poppet per row (0 free, 1 seat, 2 stop).
    event_times, event_kinds : sequence
        All events of the main poppet.
    max_lift : float
        [m]

    Returns
    -------
    dict
        ``regime``, ``impact_rate_hz`` (impacts per second in the window),
        ``dominant_frequency_hz`` and ``lift_amplitude_m``,
        ``pressure_amplitude_pa`` (half peak-to-peak in the window).
    """
    t = np.asarray(time, float)
    x = np.asarray(lift, float)
    p = np.asarray(pressure, float)
    m = np.asarray(mode, int)
    t_end = t[-1]
    t_win = t_end - window * (t_end - t[0])
    sel = t >= t_win
    xs, ps, ms, ts = x[sel], p[sel], m[sel], t[sel]
    ev_t = np.asarray(event_times, float)
    kinds = np.asarray(event_kinds, object)
    impacts = (kinds == "seat impact") | (kinds == "stop impact") if len(kinds) else np.zeros(0, bool)
    win_imp = impacts & (ev_t >= t_win) if len(kinds) else impacts
    n_imp = int(win_imp.sum())
    span = max(t_end - t_win, 1e-300)
    out = {
        "impact_rate_hz": n_imp / span,
        "lift_amplitude_m": 0.5 * float(xs.max() - xs.min()) if xs.size else 0.0,
        "pressure_amplitude_pa": 0.5 * float(ps.max() - ps.min()) if ps.size else 0.0,
        "dominant_frequency_hz": dominant_frequency(ts, xs),
    }
    if n_imp >= 3:
        it = ev_t[win_imp]
        ik = kinds[win_imp]
        regular = _regular(it, ik)
        out["regime"] = "chatter" if regular else "irregular"
        if regular:
            out["dominant_frequency_hz"] = _impact_frequency(it, ik)
        return out
    events_in_window = len(ev_t) and bool(np.any(ev_t >= t_win))
    if ms.size and np.all(ms == 1) and not events_in_window:
        out["regime"] = "closed"
    elif ms.size and np.all(ms == 2) and not events_in_window:
        out["regime"] = "pinned"
    else:
        p_ref = max(abs(float(ps.mean())), 1.0) if ps.size else 1.0
        still = (xs.max() - xs.min()) <= steady_tol * max_lift and (ps.max() - ps.min()) <= steady_tol * p_ref
        if still and n_imp == 0:
            out["regime"] = "steady"
        elif n_imp == 0:
            out["regime"] = "oscillating"
        else:
            out["regime"] = "irregular"
    return out


def _regular(times, kinds) -> bool:
    for kind in ("seat impact", "stop impact"):
        tk = times[kinds == kind]
        if tk.size >= 3:
            d = np.diff(tk)
            if d.mean() > 0 and d.std() <= 0.2 * d.mean():
                return True
            for per in (2, 3, 4):  # period-n chatter: intervals repeat every n impacts
                if d.size >= 2 * per:
                    dd = d[per:] - d[:-per]
                    if np.all(np.abs(dd) <= 0.05 * d.mean()):
                        return True
    return False


def _impact_frequency(times, kinds) -> float:
    best = 0.0
    for kind in ("seat impact", "stop impact"):
        tk = times[kinds == kind]
        if tk.size >= 2:
            best = max(best, (tk.size - 1) / (tk[-1] - tk[0]))
    return best


def dominant_frequency(t, x) -> float:
    """Frequency [Hz] of the largest spectral peak of x(t) (resampled uniformly)."""
    if len(t) < 8 or t[-1] <= t[0]:
        return 0.0
    n = max(64, 1 << int(np.ceil(np.log2(len(t)))))
    tu = np.linspace(t[0], t[-1], n)
    xu = np.interp(tu, t, x)
    xu = xu - xu.mean()
    if not np.any(xu):
        return 0.0
    spec = np.abs(np.fft.rfft(xu * np.hanning(n)))
    freqs = np.fft.rfftfreq(n, tu[1] - tu[0])
    k = int(np.argmax(spec[1:]) + 1)
    return float(freqs[k])
