"""Forces on the poppet: spring (eqs. 5, 20–21) and jet/flow force (eq. 17)."""

from __future__ import annotations

import math


def spring_force(lift: float, spring_rate: float, preload: float) -> float:
    r"""Spring force with preload, :math:`F_S = k x + F_{MTG}` (thesis eq. 21).

    Parameters
    ----------
    lift : float
        Poppet lift x from the seated (mounting) position [m].
    spring_rate : float
        k [N/m].
    preload : float
        Mounting force F_MTG = k·x_MTG [N] (eq. 20).

    Returns
    -------
    float
        Spring force [N], acting to close the valve.

    Examples
    --------
    Spring no. 2 (1030 lbf/in) at the thesis's mounting deflection of
    0.131 in gives its 135 lbf preload (US units):

    >>> round(spring_force(0.0, 1030.0, 1030.0 * 0.131), 2)
    134.93
    """
    return spring_rate * lift + preload


def flow_force(discharge_coefficient: float, velocity_coefficient: float, area: float,
               pressure_drop: float, jet_angle: float) -> float:
    r"""Steady flow (jet) force on a poppet, acting to close it.

    .. math::

        F_{flow} = 2 C_d C_v A_F \,\Delta p \cos\theta

    from the momentum flux :math:`\rho Q v_j \cos\theta` of the jet leaving
    the metering edge at angle θ to the axis, with
    :math:`Q = C_d A_F \sqrt{2\Delta p/\rho}` and
    :math:`v_j = C_v\sqrt{2\Delta p/\rho}`. The thesis neglects it (its
    momentum term, eqs. 17–19); reliefsim includes it on request.

    Parameters
    ----------
    discharge_coefficient : float
        C_d [-].
    velocity_coefficient : float
        C_v [-], jet velocity over the ideal Bernoulli velocity (≈ 0.98).
    area : float
        Flow area A_F [m²].
    pressure_drop : float
        Δp across the metering edge [Pa]; no force for Δp ≤ 0.
    jet_angle : float
        θ [rad] between jet and valve axis (69° for a sharp-edged spool
        port, about the cone half angle for a poppet).

    Returns
    -------
    float
        Closing force [N].

    References
    ----------
    Merritt, H. E., *Hydraulic Control Systems*, Wiley, 1967, eq. 5-40.

    Examples
    --------
    >>> round(flow_force(0.6, 1.0, 1e-5, 1e7, math.radians(60)), 6)
    60.0
    """
    if pressure_drop <= 0.0 or area <= 0.0:
        return 0.0
    return 2.0 * discharge_coefficient * velocity_coefficient * area * pressure_drop * math.cos(jet_angle)
