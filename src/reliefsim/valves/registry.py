"""Valve types by name: how to build each from scenario values, and its model."""

from __future__ import annotations

from ..errors import InputError


def build_scenario(values, flat, origin, doc, label):
    from ..scenario.build import build_circuit, build_fluid, build_options
    from ..scenario.loader import Scenario

    vtype = values["valve.type"]
    builder = _BUILDERS.get(vtype)
    if builder is None:
        raise InputError("valve.type", vtype, "this valve type is not available yet", label)
    fluid = build_fluid(values, flat, origin)
    valve = builder(values, flat, origin)
    circuit = build_circuit(values, flat, origin, valve.cracking_pressure(values["circuit.tank_pressure"]), fluid)
    options = build_options(values, flat, origin)
    given = {k: flat[k] for k in flat}
    name = values.get("name") or (label.rsplit("/", 1)[-1].removesuffix(".toml") if label else "scenario")
    return Scenario(name=name, path=label, document=doc, values=values, given=given, fluid=fluid,
                    valve=valve, circuit=circuit, options=options)


def build_model(scenario):
    vtype = scenario.valve.type
    if vtype == "direct":
        from .direct import DirectValveModel

        return DirectValveModel(scenario.valve, scenario.fluid, scenario.circuit)
    raise InputError("valve.type", vtype, "no model for this valve type", scenario.path)


def _build_direct(values, flat, origin):
    from ..scenario.build import build_flow_area, build_pressure_area, build_spring, resolve_preload
    from ..scenario.loader import require
    from .direct import DirectValve

    mass = require(values, "valve.mass", origin)
    max_lift = require(values, "valve.max_lift", origin)
    rate, deflection = build_spring(values, flat, origin)
    area = build_pressure_area(values, flat, origin)
    preload = resolve_preload(values, flat, origin, "valve", rate, deflection, area, values["circuit.tank_pressure"])
    return DirectValve(
        mass=mass,
        spring_rate=rate, preload=preload, pressure_area=area,
        discharge_coefficient=values["valve.discharge_coefficient"],
        max_lift=max_lift,
        flow_area=build_flow_area(values, flat, origin, "valve", area),
        stop_restitution=values["valve.stop_restitution"], seat_restitution=values["valve.seat_restitution"],
        damping=values["valve.damping"], flow_force=values["valve.flow_force.enabled"],
        jet_angle=values["valve.flow_force.jet_angle"],
        velocity_coefficient=values["valve.flow_force.velocity_coefficient"],
        stick_velocity=values["valve.stick_velocity"], laminar_pressure=values["valve.laminar_pressure"],
        displacement_flow=values["valve.displacement_flow"], type="direct")


_BUILDERS = {"direct": _build_direct}
