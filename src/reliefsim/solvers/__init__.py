"""Solvers: ``hybrid`` (event-exact reference, scipy), ``legacy`` (the thesis's
program), ``batch`` (compiled kernel for sweeps)."""
