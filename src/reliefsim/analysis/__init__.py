"""Analyses on models and results: metrics, regimes, static characteristic, stability."""
