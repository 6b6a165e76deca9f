"""Figures (matplotlib, Agg backend): static characteristic and transients.

Import the submodules (:mod:`.static`, :mod:`.transient`); they import
matplotlib only when a plot is made.
"""
