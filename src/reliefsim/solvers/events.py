"""Events as data: what happened, when, to which body."""

from __future__ import annotations

from dataclasses import dataclass, asdict

LIFT_OFF = "lift-off"
SEAT_IMPACT = "seat impact"
STOP_IMPACT = "stop impact"
STICK = "stick"
RELEASE = "release"
SLIP = "slip"
EVENT_KINDS = (LIFT_OFF, SEAT_IMPACT, STOP_IMPACT, STICK, RELEASE, SLIP)


@dataclass(frozen=True)
class EventRecord:
    """One discrete event of a transient.

    ``contact`` is ``seat``, ``stop`` or ``friction`` (a stick or slip
    mid-stroke, held by Coulomb friction); velocities are those of ``body``
    just before and just after the event [m/s]; ``pressure`` is the inlet
    pressure [Pa] at that instant.
    """

    time: float
    kind: str
    body: str
    contact: str
    velocity_before: float
    velocity_after: float
    lift: float
    pressure: float

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class EventSpec:
    """A root-finding event of the current mode: g(t, y) crosses 0 in ``direction``.

    ``action`` names what the solver does at the root: ``seat``/``stop``
    (impact of body ``body``), ``release`` (leave a contact) or ``peak``
    (record a pressure maximum, non-terminal).
    """

    name: str
    direction: int
    action: str
    body: int
    terminal: bool = True
