"""The hybrid-model protocol shared by all valve types, and contact data.

A model exposes

* ``state_names`` and ``initial_state()``: the continuous state vector;
* ``bodies``: the moving parts, each a :class:`Body` with its contacts;
* ``initial_modes()``: one contact mode per body (:data:`FREE`, :data:`SEAT`,
  :data:`STOP`);
* ``derivatives(t, y, modes)``: dy/dt with constrained bodies held still;
* ``net_force(k, t, y)``: the force on body k without contact reactions
  (positive opens);
* ``outputs(t, y, modes)``: the derived quantities written to time series;
* ``breakpoints()``: instants where the forcing is not smooth;
* ``mass_balance_error(y0, y1)``: the volume bookkeeping check.

The solver owns the contact logic (impacts, rebound, sticking, release), so
that every valve type gets the same event semantics.
"""

from __future__ import annotations

from dataclasses import dataclass

FREE, SEAT, STOP = 0, 1, 2
MODE_NAMES = {FREE: "free", SEAT: "seat", STOP: "stop"}


@dataclass(frozen=True)
class Body:
    """A moving part with a seat at x = 0 and a stop at x = max_lift.

    Attributes
    ----------
    name : str
    x_index, v_index : int
        Positions of its lift [m] and velocity [m/s] in the state vector.
    mass : float
        [kg]
    max_lift : float
        Stop position [m].
    seat_restitution, stop_restitution : float
        Coefficients of restitution e in [0, 1]: rebound velocity −e·v.
    stick_velocity : float
        A rebound slower than this [m/s] ends in sticking to the contact.
    """

    name: str
    x_index: int
    v_index: int
    mass: float
    max_lift: float
    seat_restitution: float
    stop_restitution: float
    stick_velocity: float
