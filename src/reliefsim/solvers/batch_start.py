"""A row's start for the batch kernel: its tolerance scales, fastest period, initial state and modes.

The same as the reference models' ``state_scales``, ``fastest_period``, ``initial_state`` and
``valves.base.initial_mode``, read from the row (the layout of :mod:`.batch_layout`).
"""

from __future__ import annotations

import math

from numba import njit

from .batch_layout import (AP, F0, K_SPRING, LN_I_IN, LN_I_LI, LN_I_NC, LN_NODE, LN_ON, M, OL_I, OL_ON, OL_P0, P_0, P_IDX, P_T, PC_0,
                           PL_AP, PL_F0, PL_K_SPRING, PL_M, PL_X_0, PL_XMAX, PU_INI, PU_PEAK, PU_VAL, SU_RES, VT_PILOT,
                           X_0, XMAX)
from .batch_physics import FREE, SEAT, STOP, STUCK, cracking_pressure, has_friction, max_lift


@njit(cache=True, error_model="numpy")
def state_scales(pr, out):
    """``model.state_scales()`` of the row's valve type (the absolute tolerance per unit atol)."""
    q_ref = max(abs(pr[PU_VAL]), abs(pr[PU_INI]), abs(pr[PU_PEAK]), 1e-6)
    vol = q_ref * 1e-3
    if pr[0] == VT_PILOT:
        p_ref = max(cracking_pressure(pr[P_T], pr[PL_F0], pr[PL_AP]), abs(pr[P_0]), 1e5)
        out[0] = pr[XMAX]
        out[1] = pr[XMAX] * math.sqrt(pr[K_SPRING] / pr[M])
        out[2] = pr[PL_XMAX]
        out[3] = pr[PL_XMAX] * math.sqrt(pr[PL_K_SPRING] / pr[PL_M])
        out[4] = p_ref
        out[5] = p_ref
        for i in range(6, 11):
            out[i] = vol
    else:
        p_ref = max(cracking_pressure(pr[P_T], pr[F0], pr[AP]), abs(pr[P_0]), 1e5)
        out[0] = pr[XMAX]
        out[1] = pr[XMAX] * math.sqrt(pr[K_SPRING] / pr[M])
        out[2] = p_ref
        out[3] = vol
        out[4] = vol
        out[5] = vol
    if pr[LN_ON] != 0.0:   # LineValveModel.state_scales: the valve's inflow volume's, then p and volume
        i = int(pr[LN_I_LI])
        out[i] = out[int(pr[LN_I_IN])]
        if pr[SU_RES] == 0.0:
            out[i + 1] = out[int(pr[P_IDX])]
            out[i + 2] = out[i]
        if pr[LN_NODE] != 0.0:
            out[int(pr[LN_I_NC])] = out[i]
    if pr[OL_ON] != 0.0:   # OutletLineModel.state_scales: the inlet pressure's, the valve's discharge volume's
        i = int(pr[OL_I])
        out[i] = out[int(pr[P_IDX])]
        out[i + 1] = out[7] if pr[0] == VT_PILOT else out[4]


@njit(cache=True, error_model="numpy")
def fastest_period(pr):
    """``model.fastest_period()``: the shortest natural period of the bodies [s]."""
    if pr[0] == VT_PILOT:
        return 2.0 * math.pi * min(math.sqrt(pr[M] / pr[K_SPRING]), math.sqrt(pr[PL_M] / pr[PL_K_SPRING]))
    return 2.0 * math.pi * math.sqrt(pr[M] / pr[K_SPRING])    # with a line too (LineValveModel.fastest_period)


@njit(cache=True, error_model="numpy", inline="always")
def initial_state(pr, y):
    for i in range(y.shape[0]):
        y[i] = 0.0
    y[int(pr[P_IDX])] = pr[P_0]
    y[0] = pr[X_0]        # the main poppet: on its seat, or at rest at the static lift (a steady start)
    if pr[0] == VT_PILOT:     # its pilot on its seat and the chamber at p0, or at the static point
        y[2] = pr[PL_X_0]
        y[5] = pr[PC_0] if pr[PC_0] == pr[PC_0] else pr[P_0]
    if pr[LN_ON] != 0.0 and pr[SU_RES] == 0.0:
        y[int(pr[LN_I_LI]) + 1] = pr[P_0]
    if pr[OL_ON] != 0.0:
        y[int(pr[OL_I])] = pr[OL_P0]     # the tank's at rest, the line's start pressure in a steady start


@njit(cache=True, error_model="numpy", inline="always")
def start_mode(pr, k):
    """``valves.base.initial_mode`` of body ``k`` at rest at ``X_0`` (the main poppet) or ``PL_X_0`` (the
    pilot): seat, stop, stuck or free."""
    x0 = pr[X_0] if k == 0 else pr[PL_X_0]
    if x0 <= 0.0:
        return SEAT
    if x0 >= max_lift(pr, k):
        return STOP
    return STUCK if has_friction(pr, k) else FREE
