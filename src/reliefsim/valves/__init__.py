"""Valve models. Each model is a *hybrid system*: smooth equations of motion
plus contact events, described by the protocol in :mod:`reliefsim.valves.base`."""
