"""Turbulent orifice flow (thesis eqs. 30–34) with an optional laminar blend."""

from __future__ import annotations

import math


def orifice_flow_coefficient(discharge_coefficient: float, area: float, density: float) -> float:
    r"""The constant :math:`K = C_d A \sqrt{2/\rho}` of :math:`Q = K\sqrt{\Delta p}`.

    Parameters
    ----------
    discharge_coefficient : float
        C_d [-].
    area : float
        Flow area A [m²].
    density : float
        Mass density ρ [kg/m³].

    Returns
    -------
    float
        K [m³/s/Pa^0.5].

    Examples
    --------
    The thesis's constant Cd·sqrt(2g/γ) = 0.6 × 157.89 = 94.73 in US units
    (in³/s per in² per psi^0.5): with γ = 0.031 lbf/in³ and g = 386.4 in/s²,
    the mass density is γ/g [lbf·s²/in⁴], and

    >>> round(orifice_flow_coefficient(0.6, 1.0, 0.031 / 386.4), 2)
    94.73
    """
    return discharge_coefficient * area * math.sqrt(2.0 / density)


def orifice_flow(discharge_coefficient: float, area: float, pressure_drop: float,
                 density: float, laminar_pressure: float = 0.0) -> float:
    r"""Flow through a sharp-edged orifice (thesis eq. 34).

    .. math::

        Q = C_d A \sqrt{2 \Delta p / \rho}\ \operatorname{sign}(\Delta p)

    With ``laminar_pressure`` :math:`p_t > 0` the square root is replaced, for
    :math:`|\Delta p| < p_t`, by the odd cubic
    :math:`\sqrt{p_t}\,(5u - u^3)/4` with :math:`u = \Delta p / p_t`, which
    matches value and slope at :math:`|\Delta p| = p_t` and has a finite slope
    :math:`\tfrac54 K/\sqrt{p_t}` at :math:`\Delta p = 0` (a laminar,
    Hagen–Poiseuille-like regime). With :math:`p_t = 0` eq. 34 is exact.

    Parameters
    ----------
    discharge_coefficient : float
        C_d [-], 0 < C_d ≤ 1.
    area : float
        Flow area [m²].
    pressure_drop : float
        Δp = p_upstream − p_downstream [Pa]; negative gives reverse flow.
    density : float
        Mass density ρ [kg/m³].
    laminar_pressure : float, optional
        Transition pressure p_t [Pa], default 0 (pure turbulent law).

    Returns
    -------
    float
        Volume flow Q [m³/s], positive from upstream to downstream.

    References
    ----------
    Merritt, H. E., *Hydraulic Control Systems*, Wiley, 1967, §3.

    Examples
    --------
    Thesis Run 1's steady point, 766.81 psi across 0.0293 in² with Cd 0.6 and
    γ = 0.031 lbf/in³ (US units: in, s, lbf), passes
    0.6 × 0.0293 × 157.89 × 27.691 = 76.86 in³/s, i.e. 19.96 US gpm (the
    thesis's printed 19.57 gpm comes from its factor 24.12 instead of 24.61):

    >>> q = orifice_flow(0.6, 0.0293, 766.81, 0.031 / 386.4)
    >>> round(q, 2), round(q * 60 / 231, 2)     # in³/s, US gpm
    (76.86, 19.96)
    """
    return orifice_flow_k(orifice_flow_coefficient(discharge_coefficient, area, density), pressure_drop,
                          laminar_pressure)


def orifice_flow_dp(discharge_coefficient: float, area: float, pressure_drop: float,
                    density: float, laminar_pressure: float = 0.0) -> float:
    r"""∂Q/∂Δp of :func:`orifice_flow` [m³/s/Pa].

    Infinite at Δp = 0 without a laminar blend (returned as ``inf``).

    >>> round(orifice_flow_dp(0.6, 1.0, 100.0, 2.0), 6)   # K/(2 sqrt(dp)) with K = 0.6
    0.03
    """
    return orifice_flow_k_dp(orifice_flow_coefficient(discharge_coefficient, area, density), pressure_drop,
                             laminar_pressure)


def orifice_flow_k_dp(flow_coefficient: float, pressure_drop: float, laminar_pressure: float = 0.0) -> float:
    r"""∂Q/∂Δp of :func:`orifice_flow_k` [m³/s/Pa]: K/(2 sqrt|Δp|), or the laminar blend's slope
    :math:`K\sqrt{p_t}\,(5 - 3u^2)/(4 p_t)` below p_t; ``inf`` at Δp = 0 without a blend (0 for K = 0).

    >>> orifice_flow_k_dp(2.0, 9.0), orifice_flow_k_dp(2.0, 0.0, 4.0)   # K/(2·3); the blend's 5K/(4 sqrt p_t)
    (0.3333333333333333, 1.25)
    """
    k = flow_coefficient
    if k == 0.0:
        return 0.0
    dp = abs(pressure_drop)
    if laminar_pressure > 0.0 and dp < laminar_pressure:
        u = dp / laminar_pressure
        return k * math.sqrt(laminar_pressure) * (5.0 - 3.0 * u * u) * 0.25 / laminar_pressure
    if dp == 0.0:
        return math.inf
    return 0.5 * k / math.sqrt(dp)


def orifice_flow_k(flow_coefficient: float, pressure_drop: float, laminar_pressure: float = 0.0) -> float:
    r"""Orifice flow :math:`Q = K\sqrt{|\Delta p|}\,\operatorname{sign}(\Delta p)` by its
    constant K, with the laminar blend of :func:`orifice_flow`.

    Parameters
    ----------
    flow_coefficient : float
        K = C_d A sqrt(2/ρ) [m³/s/Pa^0.5] (:func:`orifice_flow_coefficient`).
    pressure_drop : float
        Δp [Pa]; negative gives reverse flow.
    laminar_pressure : float, optional
        Transition pressure p_t [Pa] of the laminar blend, default 0 (none).

    Returns
    -------
    float
        Q [m³/s].

    Examples
    --------
    K sqrt(Δp) above the blend, (5u − u³)/4·K sqrt(p_t) below it (u = Δp/p_t):

    >>> orifice_flow_k(2.0, 9.0), orifice_flow_k(2.0, -9.0)
    (6.0, -6.0)
    >>> orifice_flow_k(2.0, 2.0, 4.0)     # u = 0.5: 2·2·(2.5 − 0.125)/4
    2.375
    """
    k = flow_coefficient
    dp = pressure_drop
    if laminar_pressure > 0.0 and abs(dp) < laminar_pressure:
        u = dp / laminar_pressure
        return k * math.sqrt(laminar_pressure) * (5.0 * u - u * u * u) * 0.25
    if dp >= 0.0:
        return k * math.sqrt(dp)
    return -k * math.sqrt(-dp)
