"""Small helpers shared by the analytic and the numerical stability analyses."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi


def _sort(eig) -> np.ndarray:
    """Eigenvalues by decreasing real part, then decreasing imaginary part."""
    eig = np.asarray(eig, complex)
    return eig[np.lexsort((-eig.imag, -eig.real))]


def leading_pair(eig) -> complex | None:
    """The eigenvalue with Im > 0 of the complex pair with the largest real part."""
    osc = [z for z in eig if z.imag > 1e-9 * max(abs(z), 1e-300)]
    return max(osc, key=lambda z: z.real) if osc else None


def _f(x):
    """float, or None for None."""
    return None if x is None else float(x)


def _efold(rate: float) -> float:
    return 1.0 / abs(rate) if rate != 0.0 else math.inf


@dataclass(frozen=True)
class _Parts:
    valve: object
    fluid: object
    circuit: object
