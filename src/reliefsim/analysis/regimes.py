"""Regime of a transient, judged from streaming statistics over the final window.

The criteria are written so that a compiled kernel can evaluate them on the
fly, without storing the series; ``docs/regimes.md`` is the specification
and :func:`classify_stats` its reference implementation. In short, over the
window (the last ``window`` fraction of the run, default 30 %):

1. ``chatter`` / ``irregular``: at least 3 impacts. Chatter if the busiest
   contact had ≥ 3 impacts with a coefficient of variation of its impact
   intervals ≤ 0.2; otherwise irregular.
2. ``closed`` / ``pinned``: on the seat / the stop at every sample and no
   event in the window; or fewer than 3 impacts and the run ends stuck there.
3. ``irregular``: 1–2 impacts and the run ends free.
4. ``steady``: free without impacts, and the lift range ≤ ``steady_tol``·x_max
   and the pressure range ≤ ``steady_tol``·max(|p_max|, 1 Pa).
5. ``oscillating``: free without impacts otherwise.

``dominant_frequency_hz`` is the impact rate at the busiest contact,
(n − 1)/(t_last − t_first), for chatter and irregular; the lift-maxima rate
(n_max − 1)/(t_last_max − t_first_max) for oscillating; 0 otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

REGIMES = ("closed", "steady", "pinned", "oscillating", "chatter", "irregular")
FREE, SEAT, STOP = 0, 1, 2
IMPACT_KINDS = {"seat impact": "seat", "stop impact": "stop"}

WINDOW = 0.3
STEADY_TOL = 1e-4
MIN_IMPACTS = 3
CHATTER_CV = 0.2


@dataclass
class ContactStats:
    """Streaming statistics of the impacts at one contact within the window."""

    count: int = 0
    first: float = math.nan
    last: float = math.nan
    n_int: int = 0
    mean_int: float = 0.0
    m2_int: float = 0.0   # Welford's sum of squared deviations of the intervals

    def add(self, t: float) -> None:
        if self.count:
            d = t - self.last
            self.n_int += 1
            delta = d - self.mean_int
            self.mean_int += delta / self.n_int
            self.m2_int += delta * (d - self.mean_int)
        else:
            self.first = t
        self.last = t
        self.count += 1

    @property
    def std_int(self) -> float:
        """Population standard deviation of the intervals [s]."""
        return math.sqrt(max(self.m2_int, 0.0) / self.n_int) if self.n_int else 0.0

    @property
    def rate(self) -> float:
        """(n − 1)/(t_last − t_first) [Hz], 0 with fewer than 2 impacts."""
        return (self.count - 1) / (self.last - self.first) if self.count >= 2 and self.last > self.first else 0.0


@dataclass
class WindowStats:
    """Everything the classifier needs, accumulated sample by sample (see docs/regimes.md)."""

    t_start: float
    t_end: float = math.nan
    n_samples: int = 0
    lift_min: float = math.inf
    lift_max: float = -math.inf
    p_min: float = math.inf
    p_max: float = -math.inf
    all_seat: bool = True
    all_stop: bool = True
    n_events: int = 0
    final_mode: int = FREE
    seat: ContactStats = field(default_factory=ContactStats)
    stop: ContactStats = field(default_factory=ContactStats)
    n_max: int = 0
    t_first_max: float = math.nan
    t_last_max: float = math.nan

    @property
    def impacts(self) -> int:
        return self.seat.count + self.stop.count

    def busiest(self) -> ContactStats:
        """The contact with more impacts in the window (the seat on a tie)."""
        return self.stop if self.stop.count > self.seat.count else self.seat

    def add_sample(self, t: float, x: float, p: float, mode: int) -> None:
        self.n_samples += 1
        self.t_end = t
        self.lift_min, self.lift_max = min(self.lift_min, x), max(self.lift_max, x)
        self.p_min, self.p_max = min(self.p_min, p), max(self.p_max, p)
        self.all_seat &= mode == SEAT
        self.all_stop &= mode == STOP
        self.final_mode = mode

    def add_event(self, t: float, kind: str) -> None:
        self.n_events += 1
        contact = IMPACT_KINDS.get(kind)
        if contact == "seat":
            self.seat.add(t)
        elif contact == "stop":
            self.stop.add(t)

    def add_maximum(self, t: float) -> None:
        if self.n_max == 0:
            self.t_first_max = t
        self.t_last_max = t
        self.n_max += 1


def classify_stats(s: WindowStats, max_lift: float, steady_tol: float = STEADY_TOL) -> dict:
    """The regime and its measures from window statistics (the specification)."""
    span = s.t_end - s.t_start
    n_imp = s.impacts
    out = {
        "impact_rate_hz": n_imp / span if span > 0.0 else 0.0,
        "lift_amplitude_m": 0.5 * (s.lift_max - s.lift_min) if s.n_samples else 0.0,
        "pressure_amplitude_pa": 0.5 * (s.p_max - s.p_min) if s.n_samples else 0.0,
        "dominant_frequency_hz": 0.0,
        "regime_window_s": span,
    }
    if n_imp >= MIN_IMPACTS:
        b = s.busiest()
        regular = b.count >= MIN_IMPACTS and b.mean_int > 0.0 and b.std_int <= CHATTER_CV * b.mean_int
        out["regime"] = "chatter" if regular else "irregular"
        out["dominant_frequency_hz"] = b.rate
        return out
    if s.n_samples and s.all_seat and s.n_events == 0:
        out["regime"] = "closed"
    elif s.n_samples and s.all_stop and s.n_events == 0:
        out["regime"] = "pinned"
    elif s.final_mode == SEAT:
        out["regime"] = "closed"
    elif s.final_mode == STOP:
        out["regime"] = "pinned"
    elif n_imp > 0:
        out["regime"] = "irregular"
        out["dominant_frequency_hz"] = s.busiest().rate
    else:
        p_ref = max(abs(s.p_max), 1.0)
        still = (s.lift_max - s.lift_min) <= steady_tol * max_lift and (s.p_max - s.p_min) <= steady_tol * p_ref
        if still:
            out["regime"] = "steady"
        else:
            out["regime"] = "oscillating"
            if s.n_max >= 2 and s.t_last_max > s.t_first_max:
                out["dominant_frequency_hz"] = (s.n_max - 1) / (s.t_last_max - s.t_first_max)
    return out


def lift_maxima(time, lift, velocity, mode, event_times=(), event_kinds=()):
    """Times [s] and lifts [m] of the lift maxima in free flight.

    A maximum is a downward zero crossing of the velocity between two
    consecutive samples that are both free (mode 0), with no impact in
    between (t_{k−1} < t_impact ≤ t_k). Its time is interpolated linearly in
    the velocity; its lift by the cubic Hermite polynomial through both
    samples (the lift and velocity there).
    """
    t = np.asarray(time, float)
    x = np.asarray(lift, float)
    v = np.asarray(velocity, float)
    m = np.asarray(mode, int)
    if t.size < 2:
        return np.zeros(0), np.zeros(0)
    ev_t = np.asarray([tt for tt, k in zip(event_times, event_kinds) if k in IMPACT_KINDS], float)
    ok = (v[:-1] > 0.0) & (v[1:] <= 0.0) & (m[:-1] == FREE) & (m[1:] == FREE) & (t[1:] > t[:-1])
    if ev_t.size:
        ev_t.sort()
        # number of impacts in (t_{k-1}, t_k]
        n_between = np.searchsorted(ev_t, t[1:], side="right") - np.searchsorted(ev_t, t[:-1], side="right")
        ok &= n_between == 0
    k = np.flatnonzero(ok)
    t0, t1, v0, v1, x0, x1 = t[k], t[k + 1], v[k], v[k + 1], x[k], x[k + 1]
    h = t1 - t0
    s = v0 / (v0 - v1)
    tm = t0 + s * h
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    xm = h00 * x0 + h10 * h * v0 + h01 * x1 + h11 * h * v1
    return tm, xm


def window_stats(time, lift, pressure, mode, event_times, event_kinds, velocity=None,
                 window: float = WINDOW) -> WindowStats:
    """Accumulate :class:`WindowStats` from stored series (what a kernel does on the fly)."""
    t = np.asarray(time, float)
    x = np.asarray(lift, float)
    p = np.asarray(pressure, float)
    m = np.asarray(mode, int)
    t_start = t[-1] - window * (t[-1] - t[0])
    s = WindowStats(t_start=t_start)
    sel = np.flatnonzero(t >= t_start)
    for i in sel:
        s.add_sample(float(t[i]), float(x[i]), float(p[i]), int(m[i]))
    for tt, kind in sorted(zip(event_times, event_kinds), key=lambda e: e[0]):
        if tt >= t_start:
            s.add_event(float(tt), kind)
    if velocity is None:   # estimate; rows at the same instant (events) give no slope
        velocity = np.zeros_like(x)
        if t.size >= 2:
            with np.errstate(divide="ignore", invalid="ignore"):
                velocity = np.nan_to_num(np.gradient(x, t), nan=0.0, posinf=0.0, neginf=0.0)
    tm, _ = lift_maxima(t, x, velocity, m, event_times, event_kinds)
    for tt in tm[tm >= t_start]:
        s.add_maximum(float(tt))
    return s


def classify(time, lift, pressure, mode, event_times, event_kinds, max_lift, velocity=None,
             window: float = WINDOW, steady_tol: float = STEADY_TOL) -> dict:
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
    velocity : array_like, optional
        [m/s], for the lift maxima; estimated from the lift if omitted.

    Returns
    -------
    dict
        ``regime``, ``impact_rate_hz`` (impacts per second in the window),
        ``dominant_frequency_hz``, ``lift_amplitude_m`` and
        ``pressure_amplitude_pa`` (half peak-to-peak in the window), and
        ``regime_window_s``.

    Examples
    --------
    A poppet that never leaves the seat:

    >>> t = np.linspace(0.0, 0.01, 11)
    >>> classify(t, 0 * t, 1e6 + 0 * t, np.ones(11, int), [], [], 1e-3)["regime"]
    'closed'
    """
    if len(time) == 0:
        return {"regime": "closed", "impact_rate_hz": 0.0, "lift_amplitude_m": 0.0,
                "pressure_amplitude_pa": 0.0, "dominant_frequency_hz": 0.0, "regime_window_s": 0.0}
    s = window_stats(time, lift, pressure, mode, event_times, event_kinds, velocity, window)
    out = classify_stats(s, max_lift, steady_tol)
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in out.items()}
