"""Incompressible neo-Hookean membranes on surface triangles (cell membrane, actin cortex).

Total Lagrangian, plane stress, no bending (paper, Section 2.1 and Table 1: CM and AC).

Kinematics. At each quadrature point the reference tangent vectors G_alpha = dX/dxi_alpha
give an orthonormal reference basis E_1 = G_1 / |G_1|, E_2 = n x E_1 (n the unit normal
along G_1 x G_2).  With Jm_{beta alpha} = E_beta . G_alpha, the surface gradients are
dN_a/dS_beta = dN_a/dxi_alpha (Jm^-1)_{alpha beta}, the reference area element is
dA = det(Jm) w_q, and

    F_{i beta} = sum_a x_ai dN_a/dS_beta   (3 x 2),   C = F^T F   (2 x 2),   c = det C.

Energy per reference area (pN/um), the thickness stretch 1/sqrt(c) eliminated by
incompressibility, summed over the layers of the stack:

    W = mu_t / 2 (tr C + 1/c - 3),   mu_t = sum_layers G t.

With Q = F C^-1 and Pi = F C^-1 F^T (projector on the deformed tangent plane):

    P_{i alpha} = dW/dF = mu_t (F - Q / c)
    A_{i alpha k beta} = mu_t [ d_ik d_ab + (2 Q_ia Q_kb + Q_ib Q_ka + (Pi_ik - d_ik) Cinv_ab) / c ]

(a, b standing for alpha, beta); fe_ai = sum_q P_ia dN_a/dS_a dA, ke = sum_q dN A dN dA.
In principal stretches l1, l2 the tension per current length is
T_1 = (1/l2) dW/dl1 = mu_t (l1/l2 - (l1 l2)^-3), so equibiaxial stretch l gives
T = mu_t (1 - l^-6) (= Cauchy stress G (l^2 - l^-4) times current thickness t l^-2).

Why no bending stiffness. A plate's bending stiffness is D = E t^3 / (12 (1 - nu^2)),
nu = 1/2 here (incompressible):

- cell membrane, E = 1e6 Pa, t = 0.01 um:  D = 1e6 * 1e-6 / 9  = 0.11 pN um;
- actin cortex,  E = 2e3 Pa, t = 0.2 um:   D = 2e3 * 8e-3 / 9  = 1.8 pN um.

Bending the surface of a cell of size L to a curvature ~1/L stores ~D (energy per area
D / L^2 times area L^2), while straining the cytoplasm by the same order stores ~G L^3 with
G = 170 Pa: 170 pN um at L = 1 um, 5.8e4 pN um at L = 7 um.  The ratio D / (G L^3) is at most
1e-2 (cortex, L = 1 um) and 6e-4 (membrane, L = 1 um), and 3e-5 / 2e-6 at the cell size
L = 7 um.  Against the layers' own stretching, D / (E t L^2) = t^2 / (9 L^2) < 5e-3.
Bending of these layers is therefore negligible, and a membrane (no bending) is used.

Wrinkling (option `wrinkling=True`, the pipeline's default).  Without bending stiffness a
membrane cannot carry compression: under in-plane compression it wrinkles at a vanishing
wavelength, and the plain law above then has unstable modes that stall Newton (at the edge of
a plate's contact, on the side faces of a compressed slab).  The relaxed (tension-field)
energy of this law replaces W where a principal tension would be negative.  With the
eigenvalues c1 >= c2 of C (l_i^2):

    taut       c1 c2^2 >= 1:          W as above
    wrinkled   c1 c2^2 < 1, c1 > 1:   W_w = mu_t / 2 (c1 + 2 c1^-1/2 - 3)   (uniaxial tension,
                                      the natural width c2 = c1^-1/2 substituted)
    slack      c1 <= 1:               W = 0

W is C1 across both boundaries (W_w = W and dW/dc2 = 0 at c1 c2^2 = 1; W_w = W_w' = 0 at
c1 = 1).  In the wrinkled state W_w is written through I = tr C and J = det C,
c1 = (I + s) / 2 with s = sqrt(I^2 - 4 J) > 0, so that P = g_I 2F + g_J 2J Q and
A = g_II 2F(x)2F + g_IJ (2F(x)2JQ + 2JQ(x)2F) + g_JJ 2JQ(x)2JQ + g_I 2 d_ik d_ab + g_J d2J,
d2J_iakb = 4 J Q_ia Q_kb + 2 J ((d_ik - Pi_ik) Cinv_ba - Q_ib Q_ka).
"""
from __future__ import annotations

import numpy as np

from endopipe.fem.elements.solid import _check_common
from endopipe.fem.elements.quadrature import shape_functions, tri_rule

DEFAULT_DEGREE = {"tri3": 1, "tri6": 2}


def _check_layers(name, layers):
    try:
        arr = np.asarray(layers, float).reshape(-1, 2)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.size == 0 or len(arr) != len(layers):
        raise ValueError(
            f"MembraneElementSet {name!r}: layers must be a non-empty list of "
            f"(shear_modulus_Pa, thickness_um) pairs, got {layers!r}"
        )
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(
            f"MembraneElementSet {name!r}: every layer needs shear_modulus_Pa > 0 and thickness_um > 0, got {layers!r}"
        )
    return arr


class MembraneElementSet:
    """Stack of incompressible neo-Hookean layers on tri3 / tri6 surface elements.

    name: label; conn (n_elem, 6) VTK-ordered tri6 or (n_elem, 3) tri3; x0_um (n_nodes, 3)
    global reference coordinates; dofs (n_elem, 3 nen) from `DofMap.solid_element_dofs(conn)`;
    layers: [(shear_modulus_Pa, thickness_um), ...]; quadrature_degree default 2 (3 points)
    for tri6 and 1 (centroid) for tri3.  Formulas in the module docstring.
    """

    def __init__(self, name, conn, x0_um, dofs, layers, quadrature_degree=None, wrinkling=False):
        self.name = str(name)
        self.wrinkling = bool(wrinkling)
        self.kind, self.conn, x0, self.dofs = _check_common(name, conn, x0_um, dofs, 2, 3, "MembraneElementSet")
        self.layers = _check_layers(self.name, layers)
        self.mu_t_pN_per_um = float(np.sum(self.layers[:, 0] * self.layers[:, 1]))
        degree = DEFAULT_DEGREE[self.kind] if quadrature_degree is None else quadrature_degree
        self.quadrature_degree = degree
        self.qp_ref, self.qw_ref = tri_rule(degree)
        _, dN_ref = shape_functions(self.kind, self.qp_ref)  # (q, a, alpha)
        X = x0[self.conn]
        Gt = np.einsum("eai,qaj->eqij", X, dN_ref)  # (e, q, 3, 2) columns G_1, G_2
        g1, g2 = Gt[..., 0], Gt[..., 1]
        cross = np.cross(g1, g2)
        area = np.linalg.norm(cross, axis=-1)
        len1 = np.linalg.norm(g1, axis=-1)
        scale = np.maximum(len1, np.linalg.norm(g2, axis=-1)) ** 2
        bad = ~(area > 1e-12 * scale)
        if np.any(bad):
            e_bad = np.unique(np.nonzero(bad)[0])
            raise ValueError(
                f"MembraneElementSet {self.name!r}: {e_bad.size} reference triangle(s) are degenerate "
                f"(zero area, first: {e_bad[:5].tolist()}); remove or repair them in the surface mesh"
            )
        e1 = g1 / len1[..., None]
        nrm = cross / area[..., None]
        e2 = np.cross(nrm, e1)
        self.reference_basis = np.stack([e1, e2], axis=-1)  # (e, q, 3, 2)
        self.reference_normal = nrm
        Jm = np.einsum("eqib,eqia->eqba", self.reference_basis, Gt)
        self.dN_dS = np.einsum("qaj,eqjb->eqab", dN_ref, np.linalg.inv(Jm))  # (e, q, a, beta)
        self.dA_um2 = np.linalg.det(Jm) * self.qw_ref
        self.reference_area_um2 = self.dA_um2.sum(axis=1)

    @property
    def n_elem(self) -> int:
        return len(self.conn)

    def surface_gradient(self, state) -> np.ndarray:
        """F (n_elem, n_qp, 3, 2) = dx/dS in the reference tangent basis."""
        x = np.asarray(state.x_um)[self.conn]
        return np.matmul(x.transpose(0, 2, 1)[:, None], self.dN_dS)

    def energy_density(self, F: np.ndarray) -> np.ndarray:
        """W (...,) in pN/um (energy per reference area) of surface gradients F (..., 3, 2)."""
        C = F.swapaxes(-1, -2) @ F
        c = C[..., 0, 0] * C[..., 1, 1] - C[..., 0, 1] * C[..., 1, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            w = 0.5 * self.mu_t_pN_per_um * (C[..., 0, 0] + C[..., 1, 1] + np.where(c > 0, 1.0 / c, np.nan) - 3.0)
        if not self.wrinkling:
            return w
        state, c1 = self._tension_state(C)
        w_wrinkled = 0.5 * self.mu_t_pN_per_um * (c1 + 2.0 / np.sqrt(np.maximum(c1, 1e-300)) - 3.0)
        return np.where(state == 0, w, np.where(state == 1, w_wrinkled, 0.0))

    @staticmethod
    def _tension_state(C):
        """0 taut, 1 wrinkled, 2 slack at each point (module docstring), and c1 = max eigenvalue of C."""
        I = C[..., 0, 0] + C[..., 1, 1]
        s = np.sqrt((C[..., 0, 0] - C[..., 1, 1]) ** 2 + 4.0 * C[..., 0, 1] * C[..., 1, 0])  # = sqrt(I^2 - 4 det C), no cancellation
        c1 = 0.5 * (I + s)
        c2 = 0.5 * (I - s)
        # the wrinkled branch divides by s = c1 - c2; where c1 is within 1e-8 of 1 (the
        # stress-free state up to round-off) it is indistinguishable from slack, whose energy
        # there differs from W_w = 3/8 mu_t (c1 - 1)^2 + ... by less than 1e-16 mu_t
        state = np.where(c1 * c2 * c2 >= 1.0, 0, np.where(c1 > 1.0 + 1e-8, 1, 2))
        return state, c1

    def _wrinkled_stress_and_tangent(self, F):
        """P (m, 3, 2) and A (m, 3, 2, 3, 2) of the wrinkled energy W_w(c1(I, J)) (docstring)."""
        mu = self.mu_t_pN_per_um
        C = F.swapaxes(-1, -2) @ F
        I = C[:, 0, 0] + C[:, 1, 1]
        J = C[:, 0, 0] * C[:, 1, 1] - C[:, 0, 1] * C[:, 1, 0]
        s = np.sqrt((C[:, 0, 0] - C[:, 1, 1]) ** 2 + 4.0 * C[:, 0, 1] * C[:, 1, 0])
        c1 = 0.5 * (I + s)
        w1 = 0.5 * mu * (1.0 - c1**-1.5)
        w2 = 0.75 * mu * c1**-2.5
        c_I, c_J = 0.5 * (1.0 + I / s), -1.0 / s
        c_II, c_IJ, c_JJ = -2.0 * J / s**3, I / s**3, -2.0 / s**3
        g_I, g_J = w1 * c_I, w1 * c_J
        g_II = w2 * c_I**2 + w1 * c_II
        g_IJ = w2 * c_I * c_J + w1 * c_IJ
        g_JJ = w2 * c_J**2 + w1 * c_JJ
        Cinv = np.linalg.inv(C)
        Q = F @ Cinv
        Pi = Q @ F.swapaxes(-1, -2)
        dI = 2.0 * F
        dJ = 2.0 * J[:, None, None] * Q
        P = g_I[:, None, None] * dI + g_J[:, None, None] * dJ
        outer = lambda a, b: np.einsum("mia,mkb->miakb", a, b)  # noqa: E731
        A = (g_II[:, None, None, None, None] * outer(dI, dI)
             + g_IJ[:, None, None, None, None] * (outer(dI, dJ) + outer(dJ, dI))
             + g_JJ[:, None, None, None, None] * outer(dJ, dJ))
        A += g_I[:, None, None, None, None] * 2.0 * np.einsum("ik,ab->iakb", np.eye(3), np.eye(2))
        d2J = 4.0 * J[:, None, None, None, None] * outer(Q, Q)
        d2J += 2.0 * J[:, None, None, None, None] * (np.einsum("mik,mba->miakb", np.eye(3) - Pi, Cinv)
                                                     - np.einsum("mib,mka->miakb", Q, Q))
        A += g_J[:, None, None, None, None] * d2J
        return P, A

    def stress_and_tangent(self, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """P (..., 3, 2) in pN/um and A (..., 3, 2, 3, 2) of the module docstring (reference form)."""
        mu = self.mu_t_pN_per_um
        C = F.swapaxes(-1, -2) @ F
        Cinv = np.linalg.inv(C)
        c = np.linalg.det(C)[..., None, None]
        Q = F @ Cinv
        P = mu * (F - Q / c)
        Pi = Q @ F.swapaxes(-1, -2)
        QQ = np.einsum("...ia,...kb->...iakb", Q, Q)
        A = 2.0 * QQ + QQ.swapaxes(-3, -1)  # Q_ib Q_ka from swapping a <-> b
        A += np.einsum("...ik,...ab->...iakb", Pi - np.eye(3), Cinv)
        A /= c[..., None, None]
        A += np.einsum("ik,ab->iakb", np.eye(3), np.eye(2))
        return P, mu * A

    def evaluate(self, state, load=None):
        """fe (n_elem, 3 nen) in pN and ke (n_elem, 3 nen, 3 nen) in pN/um.

        With q_ai = Q_ia dN_a/dS_a and M_ab = dN_a . Cinv dN_b (per point, times dA):
        ke_aibk = sum_q [ d_ik dN_a . (mu_t I - mu_t/c Cinv) dN_b + mu_t/c (2 q_ai q_bk + q_ak q_bi
                          + Pi_ik M_ab) ], the contraction of A above written without the 36-term tensor.
        """
        F = self.surface_gradient(state)
        D = self.dN_dS  # (e, q, a, alpha)
        ne, nq, nen = D.shape[:3]
        n = 3 * nen
        mu = self.mu_t_pN_per_um
        dA = self.dA_um2
        C = F.swapaxes(-1, -2) @ F
        c = C[..., 0, 0] * C[..., 1, 1] - C[..., 0, 1] * C[..., 1, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            Cinv = np.stack([C[..., 1, 1], -C[..., 0, 1], -C[..., 1, 0], C[..., 0, 0]], axis=-1).reshape(C.shape) / c[..., None, None]
            ic = 1.0 / c
        Q = F @ Cinv
        P = mu * (F - Q * ic[..., None, None])
        if self.wrinkling:
            tstate, _ = self._tension_state(C)
            if np.any(tstate != 0):
                # taut points keep the fast contraction below; the others are replaced
                P = np.where((tstate == 0)[..., None, None], P, 0.0)
                dA_full, dA = dA, np.where(tstate == 0, dA, 0.0)
                e_w, q_w = np.nonzero(tstate == 1)
            else:
                e_w = np.zeros(0, dtype=np.int64)
        fe = np.matmul(D, (P * dA[..., None, None]).swapaxes(-1, -2)).sum(axis=1).reshape(ne, n)
        w = mu * ic * dA  # (e, q)
        qv = np.matmul(D, Q.swapaxes(-1, -2)).reshape(ne, nq, n)  # q_(ai)
        qt = np.ascontiguousarray(qv.swapaxes(1, 2))
        ke = np.matmul(qt, 2.0 * w[:, :, None] * qv)  # 2 mu/c q_ai q_bk
        ke5 = ke.reshape(ne, nen, 3, nen, 3)
        R = np.matmul(qt, w[:, :, None] * qv)  # R_(ak),(bi)
        ke5 += R.reshape(ne, nen, 3, nen, 3).transpose(0, 1, 4, 3, 2)
        DC = np.matmul(D, Cinv)  # (e, q, a, beta)
        M = np.matmul(DC, D.swapaxes(-1, -2))  # (e, q, a, b)
        Pi = Q @ F.swapaxes(-1, -2)  # (e, q, 3, 3)
        PM = np.matmul(np.ascontiguousarray((w[:, :, None] * Pi.reshape(ne, nq, 9)).swapaxes(1, 2)), M.reshape(ne, nq, nen * nen))
        ke5 += PM.reshape(ne, 3, 3, nen, nen).transpose(0, 3, 1, 4, 2)
        Gab = (np.matmul(D, D.swapaxes(-1, -2)) * (mu * dA)[:, :, None, None] - M * w[:, :, None, None]).sum(axis=1)
        for i in range(3):
            ke5[:, :, i, :, i] += Gab
        if self.wrinkling and e_w.size:
            Pw, Aw = self._wrinkled_stress_and_tangent(F[e_w, q_w])
            Dw = D[e_w, q_w]  # (m, a, alpha)
            dAw = dA_full[e_w, q_w]
            m = len(e_w)
            fw = np.matmul(Dw, Pw.swapaxes(-1, -2)) * dAw[:, None, None]  # (m, a, i)
            # ke_(a i)(b k) = D_a,alpha A_i alpha k beta D_b,beta dA, as two batched products
            # (a three-operand einsum here took 60% of the membrane's evaluation)
            DA = np.matmul(Dw, Aw.transpose(0, 2, 1, 3, 4).reshape(m, 2, 18))  # (m, a, (i k beta))
            kw = np.matmul(DA.reshape(m, -1, 2) * dAw[:, None, None], Dw.swapaxes(-1, -2))  # (m, (a i k), b)
            kw = kw.reshape(m, nen, 3, 3, nen).transpose(0, 1, 2, 4, 3)  # (m, a, i, b, k)
            fw = fw.reshape(m, n)
            for q in range(nq):  # an element appears at most once per quadrature point
                at = q_w == q
                fe[e_w[at]] += fw[at]
                ke5[e_w[at]] += kw[at]
        return fe, ke

    def energy(self, state, load=None) -> float:
        """Stored energy sum_q W dA (pN um); NaN if det C <= 0 somewhere."""
        return float(np.sum(self.energy_density(self.surface_gradient(state)) * self.dA_um2))

    def admissible(self, state) -> bool:
        """False if det C <= 0 (or not finite) at any quadrature point."""
        F = self.surface_gradient(state)
        c = np.linalg.det(F.swapaxes(-1, -2) @ F)
        return bool(np.all(c > 0) and np.all(np.isfinite(c)))

    def outputs(self, state, load=None) -> dict:
        """Results per element and quadrature point.

        areal_stretch (n_elem, n_qp): dA/dA0 = sqrt(det C); principal_stretches (n_elem, n_qp, 2)
        ascending; tension_pN_per_um (n_elem, n_qp, 2): principal tensions per current length
        T_1 = mu_t (l1/l2 - (l1 l2)^-3), same order; thickness_stretch (n_elem, n_qp) = 1/sqrt(det C);
        reference_area_um2 (n_elem,); tension_state (n_elem, n_qp): 0 taut, 1 wrinkled, 2 slack
        (module docstring; 0 everywhere without wrinkling).
        """
        F = self.surface_gradient(state)
        C = F.swapaxes(-1, -2) @ F
        lam = np.sqrt(np.linalg.eigvalsh(C))
        l1, l2 = lam[..., 0], lam[..., 1]
        js = l1 * l2
        mu = self.mu_t_pN_per_um
        tension = np.stack([mu * (l1 / l2 - js**-3), mu * (l2 / l1 - js**-3)], axis=-1)
        return {
            "areal_stretch": js,
            "principal_stretches": lam,
            "tension_pN_per_um": tension,
            "thickness_stretch": 1.0 / js,
            "reference_area_um2": self.reference_area_um2.copy(),
            "tension_state": self._tension_state(C)[0] if self.wrinkling else np.zeros(js.shape, dtype=np.int64),
        }
