"""Forcing profiles of time: pump flow and load-orifice area (thesis figs. 19–21).

The law is defined with its data type, :class:`reliefsim.circuit.Profile`, in
the layer below ``physics`` (a profile evaluates itself), and is named here
with the other laws; the batch kernel compiles this same function.
"""

from __future__ import annotations

from ..circuit import PROFILE_KINDS, profile_rate, profile_value

__all__ = ["PROFILE_KINDS", "profile_rate", "profile_value"]
