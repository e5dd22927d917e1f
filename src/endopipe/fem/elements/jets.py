"""Second-order forward differentiation in two variables, batched over points.

A `Jet2` carries, at each of m points, a value v, its gradient g = (dv/dx, dv/dy) and its
Hessian H (2 x 2) with respect to two independent variables (x, y).  Sums, products,
quotients, powers and smooth scalar functions propagate them by the chain rule:

    (a b)'' = a'' b + a b'' + a' (x) b' + b' (x) a',      phi(a)'' = phi'(a) a'' + phi''(a) a' (x) a'.

Used where a law is easier to write than to differentiate twice by hand (the smoothed
tension-field membrane, `membrane.py`); the results are checked against finite differences
in the tests.
"""
from __future__ import annotations

import numpy as np


def _outer(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[:, :, None] * b[:, None, :]


class Jet2:
    """Values v (m,), gradients g (m, 2) and Hessians H (m, 2, 2) with respect to (x, y)."""

    __slots__ = ("v", "g", "H")

    def __init__(self, v, g, H):
        self.v, self.g, self.H = v, g, H

    @classmethod
    def variable(cls, value: np.ndarray, index: int) -> "Jet2":
        """The independent variable number `index` (0: x, 1: y), at the values given."""
        value = np.asarray(value, float)
        g = np.zeros(value.shape + (2,))
        g[:, index] = 1.0
        return cls(value, g, np.zeros(value.shape + (2, 2)))

    def apply(self, f: np.ndarray, df: np.ndarray, d2f: np.ndarray) -> "Jet2":
        """phi(self), given phi, phi' and phi'' evaluated at self.v."""
        return Jet2(f, df[:, None] * self.g, df[:, None, None] * self.H + d2f[:, None, None] * _outer(self.g, self.g))

    def __add__(self, other):
        if isinstance(other, Jet2):
            return Jet2(self.v + other.v, self.g + other.g, self.H + other.H)
        return Jet2(self.v + other, self.g, self.H)

    __radd__ = __add__

    def __neg__(self):
        return Jet2(-self.v, -self.g, -self.H)

    def __sub__(self, other):
        return self + (-other)

    def __rsub__(self, other):
        return (-self) + other

    def __mul__(self, other):
        if isinstance(other, Jet2):
            a, b = self, other
            return Jet2(a.v * b.v, a.g * b.v[:, None] + b.g * a.v[:, None],
                        a.H * b.v[:, None, None] + b.H * a.v[:, None, None] + _outer(a.g, b.g) + _outer(b.g, a.g))
        k = np.asarray(other, float)  # a scalar or one per point
        if k.ndim == 0:
            return Jet2(self.v * k, self.g * k, self.H * k)
        return Jet2(self.v * k, self.g * k[:, None], self.H * k[:, None, None])

    __rmul__ = __mul__

    def reciprocal(self) -> "Jet2":
        inv = 1.0 / self.v
        return self.apply(inv, -inv**2, 2.0 * inv**3)

    def __truediv__(self, other):
        if isinstance(other, Jet2):
            return self * other.reciprocal()
        return self * (1.0 / np.asarray(other, float))

    def __rtruediv__(self, other):
        return self.reciprocal() * other

    def power(self, p: float) -> "Jet2":
        v = self.v
        return self.apply(v**p, p * v ** (p - 1.0), p * (p - 1.0) * v ** (p - 2.0))

    def tanh(self) -> "Jet2":
        t = np.tanh(self.v)
        d = 1.0 - t * t
        return self.apply(t, d, -2.0 * t * d)
