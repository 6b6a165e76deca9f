"""Flow-area models A_F(x) of the valve's metering edge."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..physics.areas import conical_flow_area, linear_flow_area, polynomial_flow_area

FLOW_AREA_MODELS = ("polynomial", "conical", "linear", "table")


@dataclass(frozen=True)
class FlowArea:
    """A_F(x) [m²] by one of :data:`FLOW_AREA_MODELS`.

    * ``polynomial``: ``c2·x² + c1·x`` (thesis eq. 13: c2 = 0.68, c1 = 0.834 in);
    * ``conical``: truncated cone of ``seat_diameter`` and ``half_angle``
      (eqs. 7–12);
    * ``linear``: ``width·x``;
    * ``table``: piecewise-linear through (``lifts``, ``areas``), starting at
      (0, 0), held constant beyond the last point.
    """

    model: str = "polynomial"
    c2: float = 0.0
    c1: float = 0.0
    seat_diameter: float = 0.0
    half_angle: float = 0.0
    width: float = 0.0
    lifts: tuple[float, ...] = field(default_factory=tuple)
    areas: tuple[float, ...] = field(default_factory=tuple)

    def area(self, x: float) -> float:
        m = self.model
        if m == "polynomial":
            return polynomial_flow_area(x, self.c2, self.c1)
        if m == "conical":
            return conical_flow_area(x, self.seat_diameter, self.half_angle)
        if m == "linear":
            return linear_flow_area(x, self.width)
        if x <= 0.0:
            return 0.0
        return float(np.interp(x, self.lifts, self.areas))

    def slope(self, x: float) -> float:
        """dA_F/dx [m] (right derivative at breakpoints)."""
        m = self.model
        if m == "polynomial":
            return 2.0 * self.c2 * max(x, 0.0) + self.c1
        if m == "conical":
            s = math.sin(self.half_angle)
            return math.pi * s * (self.seat_diameter + 2.0 * max(x, 0.0) * s * math.cos(self.half_angle))
        if m == "linear":
            return self.width
        lifts, areas = self.lifts, self.areas
        i = int(np.searchsorted(lifts, max(x, 0.0), side="right"))
        if i >= len(lifts):
            return 0.0
        i = max(i, 1)
        return (areas[i] - areas[i - 1]) / (lifts[i] - lifts[i - 1])

    def as_polynomial(self) -> tuple[float, float]:
        """(c2, c1) of an exactly equivalent polynomial, for compiled kernels.

        The conical and linear models are quadratics in x; the table is not.
        """
        if self.model == "polynomial":
            return self.c2, self.c1
        if self.model == "conical":
            s, c = math.sin(self.half_angle), math.cos(self.half_angle)
            return math.pi * s * s * c, math.pi * s * self.seat_diameter
        if self.model == "linear":
            return 0.0, self.width
        raise ValueError("a table flow area has no polynomial form")
