"""Total-Lagrangian neo-Hookean tetrahedra (tet10 default, tet4 optional; paper Section 2.1).

For element e with nodes a, quadrature points q (reference weight w_q):

    F_iJ      = sum_a x_ai dN_a/dX_J                      (deformation gradient)
    fe_ai     = sum_q P_iJ dN_a/dX_J  det(J0) w_q          (internal force, pN)
    ke_aibk   = sum_q dN_a/dX_J A_iJkL dN_b/dX_L det(J0) w_q   (tangent, pN/um)
    energy    = sum_q W(F) det(J0) w_q                     (pN um)

with P = dW/dF and A = d2W/dF dF from `endopipe.fem.materials.NeoHookean`, J0 = dX/dxi.
Local DOF order is node-major (x, y, z per node), as `DofMap.solid_element_dofs`.
The reference gradients dN/dX and det(J0) w_q are computed once at construction.

Linear tetrahedra lock at the paper's K/G ~ 16 (nu ~ 0.47); tet10 is the default element
(the locking error is measured in the tests).
"""
from __future__ import annotations

import numpy as np

from endopipe.fem.materials import NeoHookean
from endopipe.fem.strain import principal_log_strains
from endopipe.fem.elements.quadrature import element_kind, shape_functions, tet_rule

DEFAULT_DEGREE = {"tet4": 1, "tet10": 2}


def _check_common(name, conn, x0_um, dofs, dim, ndof_node, what):
    conn = np.asarray(conn)
    kind = element_kind(conn, dim, f"{what} {name!r}")
    if conn.size and not np.issubdtype(conn.dtype, np.integer):
        raise ValueError(f"{what} {name!r}: conn must hold integer node indices, got dtype {conn.dtype}")
    conn = conn.astype(np.int64)
    x0 = np.asarray(x0_um, float)
    if x0.ndim != 2 or x0.shape[1] != 3:
        raise ValueError(f"{what} {name!r}: x0_um must be the (n_nodes, 3) reference coordinates, got shape {x0.shape}")
    if conn.size and (conn.min() < 0 or conn.max() >= len(x0)):
        raise ValueError(
            f"{what} {name!r}: conn refers to nodes outside 0..{len(x0) - 1} "
            f"(min {conn.min()}, max {conn.max()}); pass the global x0_um the conn indexes"
        )
    dofs = np.asarray(dofs)
    if dofs.shape != (len(conn), ndof_node * conn.shape[1]):
        raise ValueError(
            f"{what} {name!r}: dofs must have shape {(len(conn), ndof_node * conn.shape[1])}, got {dofs.shape}; "
            "build it with DofMap.solid_element_dofs(conn)"
        )
    return kind, conn, x0, dofs.astype(np.int64)


class SolidElementSet:
    """Neo-Hookean tetrahedra of one material (see the module docstring for the formulas).

    name: label of the set; conn (n_elem, 10) VTK-ordered tet10 or (n_elem, 4) tet4;
    x0_um (n_nodes, 3) global reference coordinates; dofs (n_elem, 3 nen) from
    `DofMap.solid_element_dofs(conn)`; moduli in Pa; quadrature_degree: polynomial degree
    integrated exactly (default 2, i.e. 4 points, for tet10 and 1, one point, for tet4).
    """

    def __init__(self, name, conn, x0_um, dofs, shear_modulus_Pa, bulk_modulus_Pa, quadrature_degree=None):
        self.name = str(name)
        self.kind, self.conn, x0, self.dofs = _check_common(name, conn, x0_um, dofs, 3, 3, "SolidElementSet")
        self.material = NeoHookean(shear_modulus_Pa, bulk_modulus_Pa)
        degree = DEFAULT_DEGREE[self.kind] if quadrature_degree is None else quadrature_degree
        self.quadrature_degree = degree
        self.qp_ref, self.qw_ref = tet_rule(degree)
        _, dN_ref = shape_functions(self.kind, self.qp_ref)  # (q, a, alpha)
        X = x0[self.conn]  # (e, a, i)
        J0 = np.einsum("eai,qaj->eqij", X, dN_ref)  # dX_i / dxi_j
        det0 = np.linalg.det(J0)
        bad = ~(det0 > 0)
        if np.any(bad):
            e_bad = np.unique(np.nonzero(bad)[0])
            raise ValueError(
                f"SolidElementSet {self.name!r}: {e_bad.size} reference element(s) have det J0 <= 0 "
                f"(first: {e_bad[:5].tolist()}); reorder their nodes to positive orientation "
                "(swap nodes 1 and 2; for tet10 also 4 and 6, and 8 and 9) or fix the mesh"
            )
        # dN_a/dX_J = dN_a/dxi_j (J0^-1)_jJ, stored (e, q, a, J)
        self.dN_dX = np.einsum("qaj,eqjJ->eqaJ", dN_ref, np.linalg.inv(J0))
        self.dV_um3 = det0 * self.qw_ref  # (e, q)
        self.reference_volume_um3 = self.dV_um3.sum(axis=1)

    @property
    def n_elem(self) -> int:
        return len(self.conn)

    def deformation_gradient(self, state) -> np.ndarray:
        """F (n_elem, n_qp, 3, 3) at every quadrature point."""
        x = np.asarray(state.x_um)[self.conn]  # (e, a, i)
        return np.matmul(x.transpose(0, 2, 1)[:, None], self.dN_dX)

    #: elements per block in `evaluate` (keeps the temporaries in cache; the result is the same)
    block_size = 256

    def evaluate(self, state, load=None):
        """Internal forces fe (n_elem, 3 nen) in pN and tangent ke (n_elem, 3 nen, 3 nen) in pN/um.

        The tangent is assembled from the factored form of A (`NeoHookean.tangent_terms`):
        with f_ai = F_iJ dN_aJ and h_ai = H_iJ dN_aJ (the spatial gradient of N_a),

        ke_aibk = sum_q dV [ g (dN_a . dN_b) d_ik + c_fh (f_ai h_bk + h_ai f_bk)
                             + c_hh h_ai h_bk + c_x h_ak h_bi ].
        """
        F = self.deformation_gradient(state)
        ne, nq, nen = self.dN_dX.shape[:3]
        n = 3 * nen
        fe = np.empty((ne, n))
        ke = np.empty((ne, n, n))
        for start in range(0, ne, self.block_size):
            sl = slice(start, min(start + self.block_size, ne))
            self._evaluate_block(F[sl], self.dN_dX[sl], self.dV_um3[sl], fe[sl], ke[sl])
        return fe, ke

    def _evaluate_block(self, F, D, dV, fe, ke):
        """Fill fe (m, n) and ke (m, n, n) of a block of elements (see `evaluate`)."""
        t = self.material.tangent_terms(F)
        ne, nq, nen = D.shape[:3]
        n = 3 * nen
        fe[:] = np.matmul(D, (t["P"] * dV[:, :, None, None]).swapaxes(-1, -2)).sum(axis=1).reshape(ne, n)
        f = np.matmul(D, F.swapaxes(-1, -2)).reshape(ne, nq, n)  # f_(ai)
        h = np.matmul(D, t["H"].swapaxes(-1, -2)).reshape(ne, nq, n)  # h_(ai)
        # rank-2 part per point: [f h] [[0, c_fh], [c_fh, c_hh]] [f h]^T, stacked over q
        Ut = np.ascontiguousarray(np.concatenate([f, h], axis=1).swapaxes(1, 2))  # (m, n, 2q)
        c_fh = (t["c_fh"] * dV)[:, :, None]
        c_hh = (t["c_hh"] * dV)[:, :, None]
        MU = np.concatenate([c_fh * h, c_fh * f + c_hh * h], axis=1)  # (m, 2q, n)
        np.matmul(Ut, MU, out=ke)  # rows (a i), columns (b k)
        # c_x h_ak h_bi: R_(ak),(bi), added with i <-> k swapped
        R = np.matmul(np.ascontiguousarray(h.swapaxes(1, 2)), (t["c_x"] * dV)[:, :, None] * h)
        ke5 = ke.reshape(ne, nen, 3, nen, 3)
        ke5 += R.reshape(ne, nen, 3, nen, 3).transpose(0, 1, 4, 3, 2)
        Dt = D.transpose(0, 2, 1, 3).reshape(ne, nen, 3 * nq)
        gD = (D * (t["g"] * dV)[:, :, None, None]).transpose(0, 1, 3, 2).reshape(ne, 3 * nq, nen)
        Gab = np.matmul(Dt, gD)  # sum_q g dV dN_a . dN_b
        for i in range(3):
            ke5[:, :, i, :, i] += Gab

    def internal_forces(self, state, load=None) -> np.ndarray:
        """fe (n_elem, 3 nen) in pN without the tangent."""
        F = self.deformation_gradient(state)
        P = self.material.first_piola(F)
        ne, nq, nen = self.dN_dX.shape[:3]
        return np.matmul(self.dN_dX, (P * self.dV_um3[:, :, None, None]).swapaxes(-1, -2)).sum(axis=1).reshape(ne, 3 * nen)

    def energy(self, state, load=None) -> float:
        """Stored energy sum_q W dV (pN um); NaN if any point is inverted."""
        F = self.deformation_gradient(state)
        return float(np.sum(self.material.energy_density(F) * self.dV_um3))

    def admissible(self, state) -> bool:
        """False if any quadrature point has J <= 0 or a non-finite J."""
        J = np.linalg.det(self.deformation_gradient(state))
        return bool(np.all(J > 0) and np.all(np.isfinite(J)))

    def outputs(self, state, load=None) -> dict:
        """Per-element results.

        deformation_gradient (n_elem, n_qp, 3, 3); log_strain_max / log_strain_min (n_elem,):
        largest first / smallest third principal Hencky strain over the element's points;
        volume_ratio_min / volume_ratio_max (n_elem,): extreme J over the points;
        volume_ratio (n_elem,): current / reference volume; reference_volume_um3 (n_elem,).
        """
        F = self.deformation_gradient(state)
        eps = principal_log_strains(F)
        J = np.linalg.det(F)
        return {
            "deformation_gradient": F,
            "log_strain_max": eps[..., 2].max(axis=1),
            "log_strain_min": eps[..., 0].min(axis=1),
            "volume_ratio_min": J.min(axis=1),
            "volume_ratio_max": J.max(axis=1),
            "volume_ratio": (J * self.dV_um3).sum(axis=1) / self.reference_volume_um3,
            "reference_volume_um3": self.reference_volume_um3.copy(),
        }
