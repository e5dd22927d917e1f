"""Strain measures reported by the pipeline (dimensionless), batched over (..., 3, 3).

- Principal logarithmic (Hencky) strains: the eigenvalues of (1/2) ln(F F^T) = ln V, i.e.
  ln of the principal stretches (the paper's "principal logarithmic strain", Section 3).
- Engineering shear strain between material directions e_i and e_j: the decrease of the
  right angle between two fibres that lay along e_i and e_j in the reference configuration,

      gamma_ij = asin( 2 E_ij / sqrt((1 + 2 E_ii)(1 + 2 E_jj)) ) = asin( C_ij / sqrt(C_ii C_jj) ),

  E = (C - I)/2 the Green-Lagrange strain, C = F^T F.  It reduces to 2 eps_ij at small strain,
  and for simple shear x += g z it gives gamma_xz = atan(g).  Use (i, j) = (0, 1) for the
  paper's "shear strain in the xy plane" and (0, 2) for a slab sheared in x on its top face.
"""
from __future__ import annotations

import numpy as np

AXES = {"x": 0, "y": 1, "z": 2}


def _check_F(F):
    F = np.asarray(F, float)
    if F.ndim < 2 or F.shape[-2:] != (3, 3):
        raise ValueError(f"F must be an array of 3x3 deformation gradients (..., 3, 3), got shape {F.shape}")
    return F


def principal_log_strains(F: np.ndarray) -> np.ndarray:
    """Ascending principal Hencky strains (..., 3): eig((1/2) ln(F F^T)) = (1/2) ln eig(F F^T)."""
    F = _check_F(F)
    b = F @ F.swapaxes(-1, -2)
    lam2 = np.linalg.eigvalsh(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        return 0.5 * np.log(lam2)


def axis_index(i, name: str = "axis") -> int:
    """0, 1, 2 or 'x', 'y', 'z' as an axis index; a clear error otherwise."""
    if isinstance(i, str):
        if i not in AXES:
            raise ValueError(f"{name} must be 0, 1, 2 or 'x', 'y', 'z', got {i!r}")
        return AXES[i]
    if i not in (0, 1, 2):
        raise ValueError(f"{name} must be 0, 1, 2 or 'x', 'y', 'z', got {i!r}")
    return int(i)


def engineering_shear_strain(F: np.ndarray, i, j) -> np.ndarray:
    """Angle change gamma_ij (rad, ...) between reference directions e_i and e_j (see module doc)."""
    F = _check_F(F)
    i, j = axis_index(i, "i"), axis_index(j, "j")
    if i == j:
        raise ValueError(f"engineering_shear_strain needs two different directions, got i = j = {i}")
    fi, fj = F[..., :, i], F[..., :, j]
    cij = np.einsum("...k,...k->...", fi, fj)
    cii = np.einsum("...k,...k->...", fi, fi)
    cjj = np.einsum("...k,...k->...", fj, fj)
    return np.arcsin(np.clip(cij / np.sqrt(cii * cjj), -1.0, 1.0))
