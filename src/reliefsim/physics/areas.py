"""Geometric areas of a poppet relief valve (thesis ch. III, eqs. 6–13)."""

from __future__ import annotations

import math


def circle_area(diameter: float) -> float:
    r"""Area of a circle, :math:`A = \pi D^2 / 4` (thesis eq. 6).

    Parameters
    ----------
    diameter : float
        Diameter D [m].

    Returns
    -------
    float
        Area [m²].

    Examples
    --------
    The thesis's sealing-ring diameter of 0.531 in gives its effective pressure
    area of 0.222 in² (eq. 6):

    >>> inch = 0.0254
    >>> round(circle_area(0.531 * inch) / inch**2, 4)
    0.2215
    """
    return 0.25 * math.pi * diameter * diameter


def conical_flow_area(lift: float, seat_diameter: float, half_angle: float) -> float:
    r"""Flow area of a conical poppet: the lateral surface of the truncated cone
    between poppet and seat (thesis eqs. 7–12).

    .. math::

        S = x \sin\theta, \quad h = S\cos\theta, \quad D = d + 2h, \\
        A_F = \tfrac12 \pi S (D + d) = \pi x \sin\theta\,(d + x\sin\theta\cos\theta)

    Parameters
    ----------
    lift : float
        Poppet lift x ≥ 0 [m].
    seat_diameter : float
        Contact (sealing ring) diameter d [m].
    half_angle : float
        Cone half angle θ [rad], the angle of the thesis's figs. 15–16
        (30° for the thesis's valve).

    Returns
    -------
    float
        Flow area A_F [m²]; 0 for x ≤ 0.

    Notes
    -----
    Valid while the gap S is small against the cone length, i.e. for lifts up
    to a fraction of the seat diameter. For θ = 30° and d = 0.531 in it is
    ``0.680 x² + 0.834 x`` (x in inches), the thesis's eq. 13.

    Examples
    --------
    Eq. 13's coefficients, recovered at x = 1 in and x = 2 in:

    >>> inch = 0.0254
    >>> a1 = conical_flow_area(1 * inch, 0.531 * inch, math.radians(30)) / inch**2
    >>> a2 = conical_flow_area(2 * inch, 0.531 * inch, math.radians(30)) / inch**2
    >>> c2 = (a2 - 2 * a1) / 2; c1 = a1 - c2
    >>> round(c2, 3), round(c1, 3)
    (0.68, 0.834)
    """
    if lift <= 0.0:
        return 0.0
    s = lift * math.sin(half_angle)
    return math.pi * s * (seat_diameter + s * math.cos(half_angle))


def polynomial_flow_area(lift: float, c2: float, c1: float) -> float:
    r"""Quadratic flow area :math:`A_F = c_2 x^2 + c_1 x` (thesis eq. 13).

    Parameters
    ----------
    lift : float
        Poppet lift x [m]; the area is 0 for x ≤ 0.
    c2 : float
        Quadratic coefficient [m²/m² = 1].
    c1 : float
        Linear coefficient, a circumference [m].

    Returns
    -------
    float
        Flow area [m²].

    Examples
    --------
    Eq. 13 in inches at the thesis's steady lift of 0.0342 in gives the
    printed flow area of 0.0293 in²:

    >>> round(polynomial_flow_area(0.0342, 0.66, 0.834), 4)
    0.0293
    """
    if lift <= 0.0:
        return 0.0
    return (c2 * lift + c1) * lift


def linear_flow_area(lift: float, width: float) -> float:
    r"""Flow area of a sharp-edged slot or ported sleeve, :math:`A_F = w x`.

    Parameters
    ----------
    lift : float
        Poppet lift x [m]; 0 for x ≤ 0.
    width : float
        Area gradient w [m] (the circumference for a flat-seat poppet, π d).

    Returns
    -------
    float
        Flow area [m²].

    Examples
    --------
    >>> linear_flow_area(0.001, 0.01)
    1e-05
    """
    if lift <= 0.0:
        return 0.0
    return width * lift


def polynomial_flow_area_slope(lift: float, c2: float, c1: float) -> float:
    """d A_F/dx of :func:`polynomial_flow_area` [m]; the right derivative at x = 0.

    >>> polynomial_flow_area_slope(0.0, 0.68, 0.834)
    0.834
    """
    if lift < 0.0:
        return 0.0
    return 2.0 * c2 * lift + c1
