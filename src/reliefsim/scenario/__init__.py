"""Scenario files: the schema (one place for every parameter) and the loader."""

from .loader import Scenario, load_scenario

__all__ = ["Scenario", "load_scenario"]
