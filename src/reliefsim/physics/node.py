"""The valve's inlet as the end node of a line: no volume, its pressure set by the line and the valve.

At the end of a line whose arriving characteristic is C⁺ (method of characteristics, [W93]_ §3.3),
the flow into the end is Q = (C⁺ − p)/Z. A valve inlet of no volume takes exactly what arrives, so
its pressure p solves the algebraic equation ([W93]_ eq. 3.29 for an orifice at a pipe's end)::

    G(p) = p − C⁺(t) + Z·Q_out(p, t, x, ẋ) = 0          Q_out = K₁·f(p − p₁) + K₂·f(p − p₂) + Q₀

with f the orifice law of :func:`reliefsim.physics.orifice.orifice_flow_k` (its laminar blend
included) and Q₀ a flow that does not depend on p (the poppet's displacement A_p·ẋ). G is
increasing in p, so the root is unique (:func:`node_pressure`). The engines take the root at every
evaluation of the valve's equations; they also carry the node's pressure as a state whose rate is
the implicit derivative dG/dt = 0 along the motion (:func:`node_pressure_rate`), for the outputs and
as the root's guess, and project that state back onto the equation where the line steps and at
impacts.

References
----------
.. [W93] Wylie, E. B. & Streeter, V. L. (1993). *Fluid Transients in Systems*. Prentice Hall.
.. [HW96] Hairer, E. & Wanner, G. (1996). *Solving Ordinary Differential Equations II*, 2nd ed.
   Springer. §VII.2: index reduction and projection onto the constraint.
"""

from __future__ import annotations

import math

from .orifice import orifice_flow_k, orifice_flow_k_dp


def node_pressure_rate(c_plus_rate: float, impedance: float, flow_slope: float, flow_rate: float) -> float:
    r"""dp/dt of a line's end node of no volume (the implicit derivative of G(p) = 0).

    .. math::

        \dot p = \frac{\dot C^+ - Z\,\dot Q_{out}\big|_p}{1 + Z\,\partial Q_{out}/\partial p}

    Parameters
    ----------
    c_plus_rate : float
        dC⁺/dt of the arriving characteristic [Pa/s].
    impedance : float
        Z = ρa/A of the line's last reach [Pa·s/m³], > 0.
    flow_slope : float
        ∂Q_out/∂p at the node's pressure [m³/(s·Pa)], ≥ 0.
    flow_rate : float
        dQ_out/dt at fixed p [m³/s²]: the valve's opening C_d·A_F'(x)·sqrt(2Δp/ρ)·ẋ, the poppet's
        displacement A_p·ẍ, a time-varying orifice.

    Returns
    -------
    float
        dp/dt [Pa/s].

    Examples
    --------
    A closed valve at rest follows the arriving wave; a poppet accelerating into its seat at
    ẍ = −10 m/s² with A_p = 1 cm² on Z = 4e9 Pa·s/m³ (no flow through the seat) raises it by
    Z·A_p·10 = 4e6 Pa/s:

    >>> node_pressure_rate(2e8, 4e9, 0.0, 0.0)
    200000000.0
    >>> node_pressure_rate(0.0, 4e9, 0.0, 1e-4 * -10.0)
    4000000.0
    """
    return (c_plus_rate - impedance * flow_rate) / (1.0 + impedance * flow_slope)


def node_pressure(c_plus: float, impedance: float, k1: float, p1: float, k2: float, p2: float, q0: float,
                  laminar_pressure: float, guess: float) -> float:
    r"""The pressure of a line's end node of no volume that discharges through two orifices.

    The root of :math:`p + Z\,[K_1 f(p - p_1) + K_2 f(p - p_2) + Q_0] = C^+`, f the orifice law
    (:func:`~reliefsim.physics.orifice.orifice_flow_k`, laminar blend ``laminar_pressure``). The
    left side increases with p; Newton's method from ``guess``, and where that does not converge in
    six steps, Newton inside a bracket that shrinks with every step (bisection where Newton leaves
    it), to 1e-13 of the pressure scale.

    Parameters
    ----------
    c_plus : float
        C⁺ arriving at the node [Pa].
    impedance : float
        Z [Pa·s/m³], > 0.
    k1, k2 : float
        The orifices' constants K = C_d·A·sqrt(2/ρ) [m³/(s·Pa^0.5)], ≥ 0 (0: closed).
    p1, p2 : float
        The pressures they discharge into [Pa].
    q0 : float
        A flow out of the node that does not depend on p [m³/s].
    laminar_pressure : float
        The orifice law's laminar transition [Pa], ≥ 0.
    guess : float
        A first estimate [Pa] (the integrator's state).

    Returns
    -------
    float
        p [Pa].

    Examples
    --------
    With Z·K₁ = 1 Pa^0.5 and p₁ = 0, p + sqrt(p) = C⁺: C⁺ = 6 Pa gives sqrt(p) = 2, p = 4 Pa;
    a closed node (K = 0) takes C⁺ − Z·Q₀:

    >>> node_pressure(6.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 6.0)
    4.0
    >>> node_pressure(5e6, 4e9, 0.0, 0.0, 0.0, 0.0, 1e-4, 0.0, 5e6)
    4600000.0
    """
    z = impedance
    base = c_plus - z * q0
    scale = abs(base) + abs(p1) + abs(p2) + 1.0
    tol = 1e-13 * scale
    # from a guess near the root (the integrator's state), Newton's method alone: a few steps. It converges
    # quadratically, so a step below 1e-3 of the one before and 1e-7 of the scale leaves an error below
    # 1e-6 of itself, under tol
    p = guess
    previous = math.inf
    for _ in range(6):
        g, slope = _residual(p, c_plus, z, k1, p1, k2, p2, q0, laminar_pressure)
        if math.isinf(slope):
            break
        step = g / slope
        p -= step
        size = abs(step)
        if size <= tol or (size <= 1e-3 * previous and size <= 1e-7 * scale):
            return p
        previous = size
    # else within a bracket: G(c_plus − z·q0 ± bound) brackets the root, the orifice flows bounded by their values there
    lo = min(base, p1, p2) - scale
    hi = max(base, p1, p2) + scale
    while _residual(hi, c_plus, z, k1, p1, k2, p2, q0, laminar_pressure)[0] < 0.0:
        hi += 2.0 * (hi - lo)
    while _residual(lo, c_plus, z, k1, p1, k2, p2, q0, laminar_pressure)[0] > 0.0:
        lo -= 2.0 * (hi - lo)
    p = guess if lo < guess < hi else 0.5 * (lo + hi)
    for _ in range(200):
        g, slope = _residual(p, c_plus, z, k1, p1, k2, p2, q0, laminar_pressure)
        if g == 0.0:
            return p
        if g > 0.0:
            hi = p
        else:
            lo = p
        p_new = p - g / slope
        if not (lo < p_new < hi) or math.isinf(slope):
            p_new = 0.5 * (lo + hi)
        if abs(p_new - p) <= tol or hi - lo <= tol:
            return p_new
        p = p_new
    return p


def _residual(p, c_plus, z, k1, p1, k2, p2, q0, laminar_pressure):
    """G(p) of :func:`node_pressure` and its slope dG/dp (``inf`` at an orifice's Δp = 0 without a blend)."""
    q, dq = _flow_and_slope(k1, p - p1, laminar_pressure)
    if k2 != 0.0:
        q2, dq2 = _flow_and_slope(k2, p - p2, laminar_pressure)
        q += q2
        dq += dq2
    return p - c_plus + z * (q + q0), 1.0 + z * dq


def _flow_and_slope(k, dp, laminar_pressure):
    """:func:`~reliefsim.physics.orifice.orifice_flow_k` and its slope in Δp, from one square root."""
    if k == 0.0:
        return 0.0, 0.0
    a = abs(dp)
    if laminar_pressure > 0.0 and a < laminar_pressure:
        return orifice_flow_k(k, dp, laminar_pressure), orifice_flow_k_dp(k, dp, laminar_pressure)
    if a == 0.0:
        return 0.0, math.inf
    r = math.sqrt(a)
    return (k * r if dp > 0.0 else -k * r), 0.5 * k / r
