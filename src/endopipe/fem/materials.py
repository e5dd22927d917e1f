"""Hyperelastic materials of the continuum parts (paper, Section 2.1, eq. (1); Table 1).

Stresses in Pa (= pN/um^2), energy densities in pN um / um^3 = Pa.
"""
from __future__ import annotations

import numpy as np


def _check_F(F: np.ndarray) -> np.ndarray:
    F = np.asarray(F, float)
    if F.ndim < 2 or F.shape[-2:] != (3, 3):
        raise ValueError(f"F must be an array of 3x3 deformation gradients (..., 3, 3), got shape {F.shape}")
    return F


class NeoHookean:
    """Compressible neo-Hookean solid, paper eq. (1) with d = 2 / K.

    W = G/2 (I1bar - 3) + K/2 (J - 1)^2,   I1bar = J^(-2/3) tr C,  C = F^T F,  J = det F.

    With H = F^-T (dJ/dF = J H, dH_iJ/dF_kL = -H_iL H_kJ):

    P = dW/dF = G J^(-2/3) (F - I1/3 H) + K J (J - 1) H

    A_iJkL = d2W/dF_iJ dF_kL
           = G J^(-2/3) [ d_ik d_JL - 2/3 (F_iJ H_kL + H_iJ F_kL)
                          + 2/9 I1 H_iJ H_kL + 1/3 I1 H_iL H_kJ ]
             + K J (2 J - 1) H_iJ H_kL - K J (J - 1) H_iL H_kJ.

    At F = I this is isotropic linear elasticity with mu = G and lambda = K - 2 G / 3.
    Arguments batched over (..., 3, 3); J <= 0 gives NaN energy (the element sets test it).
    """

    def __init__(self, shear_modulus_Pa: float, bulk_modulus_Pa: float):
        G, K = float(shear_modulus_Pa), float(bulk_modulus_Pa)
        if not (np.isfinite(G) and G > 0):
            raise ValueError(f"shear_modulus_Pa must be a positive finite number (Pa), got {shear_modulus_Pa!r}")
        if not (np.isfinite(K) and K > 0):
            raise ValueError(f"bulk_modulus_Pa must be a positive finite number (Pa), got {bulk_modulus_Pa!r}")
        self.shear_modulus_Pa = G
        self.bulk_modulus_Pa = K

    def __repr__(self) -> str:
        return f"NeoHookean(shear_modulus_Pa={self.shear_modulus_Pa!r}, bulk_modulus_Pa={self.bulk_modulus_Pa!r})"

    @property
    def youngs_modulus_Pa(self) -> float:
        """Small-strain E = 9 K G / (3 K + G)."""
        G, K = self.shear_modulus_Pa, self.bulk_modulus_Pa
        return 9.0 * K * G / (3.0 * K + G)

    @property
    def poisson_ratio(self) -> float:
        """Small-strain nu = (3 K - 2 G) / (2 (3 K + G))."""
        G, K = self.shear_modulus_Pa, self.bulk_modulus_Pa
        return (3.0 * K - 2.0 * G) / (2.0 * (3.0 * K + G))

    @staticmethod
    def _inverse_transpose(F, J):
        """F^-T, NaN where F is singular (instead of raising): such states are inadmissible."""
        ok = np.isfinite(J) & (J != 0.0)
        if np.all(ok):
            return np.linalg.inv(F).swapaxes(-1, -2)
        H = np.linalg.inv(np.where(ok[..., None, None], F, np.eye(3))).swapaxes(-1, -2)
        H[~ok] = np.nan
        return H

    @staticmethod
    def _invariants(F):
        J = np.linalg.det(F)
        I1 = np.einsum("...iJ,...iJ->...", F, F)
        with np.errstate(invalid="ignore", divide="ignore"):
            Jm23 = np.where(J > 0, np.abs(J) ** (-2.0 / 3.0), np.nan)
        return J, I1, Jm23

    def energy_density(self, F: np.ndarray) -> np.ndarray:
        """W(F) (...,) in Pa (pN um per um^3 of reference volume)."""
        F = _check_F(F)
        J, I1, Jm23 = self._invariants(F)
        G, K = self.shear_modulus_Pa, self.bulk_modulus_Pa
        return 0.5 * G * (Jm23 * I1 - 3.0) + 0.5 * K * (J - 1.0) ** 2

    def first_piola(self, F: np.ndarray) -> np.ndarray:
        """P = dW/dF (..., 3, 3) in Pa."""
        F = _check_F(F)
        J, I1, Jm23 = self._invariants(F)
        H = self._inverse_transpose(F, J)
        G, K = self.shear_modulus_Pa, self.bulk_modulus_Pa
        a = (G * Jm23)[..., None, None]
        b = (K * J * (J - 1.0) - G * Jm23 * I1 / 3.0)[..., None, None]
        return a * F + b * H

    def stress_and_tangent(self, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(P (..., 3, 3), A (..., 3, 3, 3, 3)) sharing one inversion; A indexed [i, J, k, L]."""
        F = _check_F(F)
        J, I1, Jm23 = self._invariants(F)
        H = self._inverse_transpose(F, J)
        G, K = self.shear_modulus_Pa, self.bulk_modulus_Pa
        g = G * Jm23
        P = g[..., None, None] * F + (K * J * (J - 1.0) - g * I1 / 3.0)[..., None, None] * H

        def c(x):
            return x[..., None, None, None, None]

        FH = np.einsum("...iJ,...kL->...iJkL", F, H)
        HH = np.einsum("...iJ,...kL->...iJkL", H, H)
        A = c(-2.0 / 3.0 * g) * (FH + FH.transpose(tuple(range(F.ndim - 2)) + (-2, -1, -4, -3)))
        A += c(2.0 / 9.0 * g * I1 + K * J * (2.0 * J - 1.0)) * HH
        # H_iL H_kJ: HH with J and L swapped
        A += c(g * I1 / 3.0 - K * J * (J - 1.0)) * HH.swapaxes(-3, -1)
        eye = np.eye(3)
        A += c(g) * np.einsum("ik,JL->iJkL", eye, eye)
        return P, A

    def tangent_terms(self, F: np.ndarray) -> dict:
        """P and the factors of A in the form used by the element sets (no 81-component arrays):

        A_iJkL = g d_ik d_JL + c_fh (F_iJ H_kL + H_iJ F_kL) + c_hh H_iJ H_kL + c_x H_iL H_kJ

        with g = G J^(-2/3), c_fh = -2/3 g, c_hh = 2/9 g I1 + K J (2 J - 1),
        c_x = g I1 / 3 - K J (J - 1).  Returns a dict with P, H (..., 3, 3) and g, c_fh,
        c_hh, c_x (...).
        """
        F = _check_F(F)
        J, I1, Jm23 = self._invariants(F)
        H = self._inverse_transpose(F, J)
        G, K = self.shear_modulus_Pa, self.bulk_modulus_Pa
        g = G * Jm23
        KJ = K * J
        P = g[..., None, None] * F + (KJ * (J - 1.0) - g * I1 / 3.0)[..., None, None] * H
        return {
            "P": P,
            "H": H,
            "g": g,
            "c_fh": -2.0 / 3.0 * g,
            "c_hh": 2.0 / 9.0 * g * I1 + KJ * (2.0 * J - 1.0),
            "c_x": g * I1 / 3.0 - KJ * (J - 1.0),
        }

    def tangent(self, F: np.ndarray) -> np.ndarray:
        """A_iJkL = d2W / dF_iJ dF_kL (..., 3, 3, 3, 3) in Pa."""
        return self.stress_and_tangent(F)[1]
