"""3D corotational two-node Euler-Bernoulli beams for microtubules (6 DOFs a node).

Corotational split (Rankin & Nour-Omid 1988, Comput. Struct. 30:257; Crisfield 1990, Comput.
Methods Appl. Mech. Eng. 81:131; Battini & Pacoste 2002, CMAME 191:1755; Felippa & Haugen 2005,
CMAME 194:2285): the rigid motion of the element is carried by a co-rotating frame whose first
axis is the current chord e = (x_b - x_a) / l; what is left, the local deformation, is small and
enters the linear Euler-Bernoulli energy of a straight beam of length L.  Local quantities:

    u_l   = l - L                                   axial elongation (um)
    s_i   = e x d_i,  d_i = R_i t0                  sine-type local bending rotation of node i
                                                    (Rankin & Nour-Omid; Crisfield), t0 the
                                                    reference chord, i = a, b
    b_i   = asin(|s_i|) s_i / |s_i|                 the same rotation with its true angle
    phi   = (n_a . m_b - m_a . n_b) / 2             twist (sine-type), m_i = R_i m0, n_i = R_i n0
    U     = EA/(2L) u_l^2 + GJ/(2L) phi^2 + 2EI/L (b_a.b_a + b_a.b_b + b_b.b_b)

For a section with equal second moments about both local axes (a tube) the two bendings only
need the chord: the components of b_i in any co-rotating frame (e, e2, e3) are the two local
bending rotations, and U does not depend on how e2, e3 are chosen.  phi equals
t0 . vec(R_a^T R_b) and so does not depend on the reference vector either (m0, n0 only make it
cheap to evaluate).  Using the angle (not its sine) in b_i makes a constant moment bend every
element into an exact circular arc (a tip moment 2 pi EI / L closes a cantilever into a
circle); the twist keeps the sine measure, accurate to O(phi^2) per element.  In the
small-displacement limit b_i -> theta_i - t0 x (u_b - u_a) / L, phi -> t0 . (theta_b -
theta_a), and U is the classical 12 x 12 Euler-Bernoulli stiffness (EA/L, GJ/L, 12EI/L^3,
6EI/L^2, 4EI/L, 2EI/L).

Rotations are the nodal rotation matrices R_i, varied spatially: dR_i = skew(dw_i) R_i
(see `endopipe.fem.state`).  With the stresses sig = (N, J_a g_a, J_b g_b, T) conjugate to
(u_l, s_a, s_b, phi), g_i = dU/db_i, J_i = db_i/ds_i, and B = d(u_l, s_a, s_b, phi) /
d(dx_a, dw_a, dx_b, dw_b):

    fe = B^T sig
    fe_xb = -fe_xa = N e + sum_i P (d_i x J_i g_i) / l             P = I - e e^T
    fe_wa = d_a x (J_a g_a x e) - T tau,  fe_wb = d_b x (J_b g_b x e) + T tau,
    tau = (m_a x n_b + m_b x n_a) / 2
    ke = B^T (d sig / d(u_l, s_a, s_b, phi)) B + sum_k sig_k d(B_k)/d(dx, dw)

fe is exactly the gradient of U along the spatial increments; ke is the consistent derivative
of fe.  Because spatial spins do not commute, ke - ke^T = -skew(fe_w,i) on the rotation block
of node i (zero elsewhere): the assembled tangent is symmetric wherever the nodal moments
balance (no applied moment).  Valid while local rotations stay below 90 degrees (see
`admissible`); the nodal rotations themselves may be arbitrarily large.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np

from endopipe.fem.state import skew

from endopipe.fem.elements import per_element

__all__ = ["BeamElementSet", "TubeSection", "tube_section"]


@dataclass(frozen=True)
class TubeSection:
    """Section properties of a hollow circular tube (um^2, um^4)."""

    area_um2: float
    second_moment_um4: float  # about either bending axis
    polar_moment_um4: float  # torsion constant J = 2 I of a circular tube


def tube_section(outer_diameter_um: float, inner_diameter_um: float = 0.0) -> TubeSection:
    """Tube of outer diameter D and inner diameter d (um): A = pi (D^2 - d^2) / 4,
    I = pi (D^4 - d^4) / 64, J = 2 I.  Microtubule (SPEC) D = 25 nm, d = 17 nm:
    A = 2.639e-4 um^2, I = 1.507e-8 um^4, EI = 18.1 pN um^2 for E = 1.2 GPa."""
    D, d = float(outer_diameter_um), float(inner_diameter_um)
    if not (np.isfinite(D) and D > 0.0):
        raise ValueError(f"outer_diameter_um must be positive, got {outer_diameter_um!r}")
    if not (np.isfinite(d) and 0.0 <= d < D):
        raise ValueError(f"inner_diameter_um must satisfy 0 <= inner < outer ({D}), got {inner_diameter_um!r}")
    area = np.pi * (D**2 - d**2) / 4.0
    second = np.pi * (D**4 - d**4) / 64.0
    return TubeSection(area, second, 2.0 * second)


def _cross(a, b):
    return np.cross(a, b)


def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _outer(a, b):
    return a[..., :, None] * b[..., None, :]


# Taylor coefficients of asin(r) / r = sum_n c_n q^n, q = r^2: c_n = C(2n, n) / (4^n (2n + 1))
_ASIN_SERIES = np.array([comb(2 * n, n) / (4.0**n * (2 * n + 1)) for n in range(10)])


def _asin_ratio(q):
    """F(q) = asin(sqrt q) / sqrt q and its first two derivatives in q (0 <= q < 1).

    F' = (1 / sqrt(1 - q) - F) / (2 q), F'' = ((1 - q)^(-3/2) / 2 - 3 F') / (2 q); the
    Taylor series (10 terms) is used for q < 1e-2 where these lose digits.  q >= 1 (a local rotation
    of 90 degrees) is clipped; `admissible` rejects such states."""
    q = np.clip(np.asarray(q, float), 0.0, 1.0 - 1e-12)
    c = _ASIN_SERIES
    n = np.arange(c.size)
    small = q < 1e-2
    qs = np.where(small, q, 0.0)
    F_s = np.polynomial.polynomial.polyval(qs, c)
    F1_s = np.polynomial.polynomial.polyval(qs, (n * c)[1:])
    F2_s = np.polynomial.polynomial.polyval(qs, (n * (n - 1) * c)[2:])
    ql = np.where(small, 0.5, q)
    r = np.sqrt(ql)
    F_l = np.arcsin(r) / r
    F1_l = (1.0 / np.sqrt(1.0 - ql) - F_l) / (2.0 * ql)
    F2_l = (0.5 * (1.0 - ql) ** -1.5 - 3.0 * F1_l) / (2.0 * ql)
    return np.where(small, F_s, F_l), np.where(small, F1_s, F1_l), np.where(small, F2_s, F2_l)


class BeamElementSet:
    """Corotational Euler-Bernoulli beams of one section (microtubules).

    Parameters
    ----------
    name : str
    conn : (n, 2) int, node indices (a, b)
    x0_um : (n_nodes, 3) float, global reference coordinates (um); elements straight
    dofs : (n, 12) int, `DofMap.beam_element_dofs(conn)`, order [u_a, theta_a, u_b, theta_b]
    rot_index : (n, 2) int, rows of the nodes in `State.rot` (`DofMap.rot_index_of_node[conn]`)
    youngs_modulus_Pa, shear_modulus_Pa : scalars or (n,) (Pa = pN/um^2)
    area_um2, second_moment_um4 (both bending axes), polar_moment_um4 : scalars or (n,)
    reference_vectors : (n, 3) or None, a vector not parallel to each element fixing its
        reference local y axis (m0); results do not depend on it (equal bending moments).
    """

    def __init__(self, name, conn, x0_um, dofs, rot_index, youngs_modulus_Pa, shear_modulus_Pa,
                 area_um2, second_moment_um4, polar_moment_um4, reference_vectors=None):
        self.name = str(name)
        conn = np.asarray(conn)
        if conn.ndim != 2 or conn.shape[1] != 2 or not np.issubdtype(conn.dtype, np.integer):
            raise ValueError(f"beam set {self.name!r}: conn must be integer node indices of shape (n, 2), got {conn.shape}")
        self.conn = conn.astype(np.int64)
        n = len(self.conn)
        x0 = np.asarray(x0_um, float)
        if x0.ndim != 2 or x0.shape[1] != 3:
            raise ValueError(f"beam set {self.name!r}: x0_um must be the (n_nodes, 3) reference coordinates, got {x0.shape}")
        if n and (self.conn.min() < 0 or self.conn.max() >= len(x0)):
            raise ValueError(f"beam set {self.name!r}: conn refers to nodes outside 0..{len(x0) - 1}")
        self.dofs = np.asarray(dofs, dtype=np.int64)
        if self.dofs.shape != (n, 12):
            raise ValueError(f"beam set {self.name!r}: dofs must have shape ({n}, 12); use DofMap.beam_element_dofs(conn)")
        rot_index = np.asarray(rot_index)
        if rot_index.shape != (n, 2) or (n and not np.issubdtype(rot_index.dtype, np.integer)):
            raise ValueError(f"beam set {self.name!r}: rot_index must be integer of shape ({n}, 2); use DofMap.rot_index_of_node[conn]")
        if n and rot_index.min() < 0:
            raise ValueError(f"beam set {self.name!r}: some beam nodes have no rotation (rot_index -1); add them to DofMap rot_nodes")
        self.rot_index = rot_index.astype(np.int64)
        E = per_element(youngs_modulus_Pa, n, "youngs_modulus_Pa", positive=True)
        G = per_element(shear_modulus_Pa, n, "shear_modulus_Pa", positive=True)
        A = per_element(area_um2, n, "area_um2", positive=True)
        I = per_element(second_moment_um4, n, "second_moment_um4", positive=True)
        J = per_element(polar_moment_um4, n, "polar_moment_um4", positive=True)
        self.EA_pN, self.EI_pN_um2, self.GJ_pN_um2 = E * A, E * I, G * J

        chord = x0[self.conn[:, 1]] - x0[self.conn[:, 0]]
        self.L_um = np.linalg.norm(chord, axis=1)
        if np.any(self.L_um <= 0.0):
            bad = np.flatnonzero(self.L_um <= 0.0)[:5]
            raise ValueError(f"beam set {self.name!r}: elements {bad.tolist()} have zero reference length; merge their nodes")
        self.t0 = chord / self.L_um[:, None]
        if reference_vectors is None:
            # the global axis least aligned with the element: never parallel
            ref = np.eye(3)[np.argmin(np.abs(self.t0), axis=1)]
        else:
            ref = np.asarray(reference_vectors, float)
            if ref.shape != (n, 3):
                raise ValueError(f"beam set {self.name!r}: reference_vectors must have shape ({n}, 3), got {ref.shape}")
        m0 = ref - _dot(ref, self.t0)[:, None] * self.t0
        norm = np.linalg.norm(m0, axis=1)
        scale = np.linalg.norm(ref, axis=1)
        if np.any(~(norm > 1e-8 * np.maximum(scale, 1e-300))):
            bad = np.flatnonzero(~(norm > 1e-8 * np.maximum(scale, 1e-300)))[:5]
            raise ValueError(f"beam set {self.name!r}: reference_vectors of elements {bad.tolist()} are zero or parallel "
                             "to the element; give any vector not along the element (or None)")
        self.m0 = m0 / norm[:, None]
        self.n0 = _cross(self.t0, self.m0)

    # kinematics --------------------------------------------------------------------------
    def _kinematics(self, state):
        # reference chord plus relative displacement: keeps the digits of l - L when the
        # coordinates are large next to the element
        a, b = self.conn[:, 0], self.conn[:, 1]
        chord = (state.x0_um[b] - state.x0_um[a]) + (state.u_um[b] - state.u_um[a])
        l = np.linalg.norm(chord, axis=1)
        e = chord / np.where(l > 0.0, l, 1.0)[:, None]
        R = state.rot[self.rot_index]  # (n, 2, 3, 3)
        d = np.einsum("nkij,nj->nki", R, self.t0)
        m = np.einsum("nkij,nj->nki", R, self.m0)
        nn = np.einsum("nkij,nj->nki", R, self.n0)
        s = _cross(e[:, None, :], d)  # (n, 2, 3), |s| = sin(angle between chord and d_i)
        q = _dot(s, s)
        F, F1, F2 = _asin_ratio(q)
        beta = F[..., None] * s  # angle times unit axis
        phi = 0.5 * (_dot(nn[:, 0], m[:, 1]) - _dot(m[:, 0], nn[:, 1]))
        return dict(l=l, e=e, d=d, m=m, n=nn, s=s, q=q, F=F, F1=F1, F2=F2, beta=beta, phi=phi)

    def _stresses(self, k):
        """Generalised stresses N (pN), moments g_a, g_b conjugate to b_a, b_b (pN um,
        vectors), and T (pN um)."""
        N = self.EA_pN * (k["l"] - self.L_um) / self.L_um
        c = (2.0 * self.EI_pN_um2 / self.L_um)[:, None]
        ba, bb = k["beta"][:, 0], k["beta"][:, 1]
        g = np.stack([c * (2.0 * ba + bb), c * (2.0 * bb + ba)], axis=1)
        T = self.GJ_pN_um2 * k["phi"] / self.L_um
        return N, g, T

    @staticmethod
    def _to_sine_measure(k, g):
        """Jacobian J = d b / d s = F I + 2 F' s s^T (symmetric), the stresses g_s = J g
        conjugate to s = e x d, and H = d(J g)/ds at fixed g."""
        s, F, F1, F2 = k["s"], k["F"], k["F1"], k["F2"]
        eye = np.eye(3)
        J = F[..., None, None] * eye + 2.0 * F1[..., None, None] * _outer(s, s)
        gs = np.einsum("nkij,nkj->nki", J, g)
        sg = _dot(s, g)[..., None, None]
        H = (2.0 * F1[..., None, None] * (_outer(g, s) + _outer(s, g) + sg * eye)
             + 4.0 * F2[..., None, None] * sg * _outer(s, s))
        return J, gs, H

    def _B(self, k):
        """B (n, 8, 12) = d(u_l, s_a, s_b, phi) / d(dx_a, dw_a, dx_b, dw_b), s_i = e x d_i."""
        n = len(self.L_um)
        l, e, d = k["l"], k["e"], k["d"]
        P = np.eye(3) - _outer(e, e)
        tau = 0.5 * (_cross(k["m"][:, 0], k["n"][:, 1]) + _cross(k["m"][:, 1], k["n"][:, 0]))
        B = np.zeros((n, 8, 12))
        B[:, 0, 0:3], B[:, 0, 6:9] = -e, e
        se = skew(e)
        for i in range(2):  # the two end nodes, not the elements
            sd = skew(d[:, i])
            dx = sd @ P / l[:, None, None]
            rows = slice(1 + 3 * i, 4 + 3 * i)
            B[:, rows, 0:3] = dx
            B[:, rows, 6:9] = -dx
            cw = slice(3 + 6 * i, 6 + 6 * i)
            B[:, rows, cw] = -se @ sd
        B[:, 7, 3:6], B[:, 7, 9:12] = -tau, tau
        return B

    def _material_moduli(self, J, Hs):
        """d(N, J g_a, J g_b, T) / d(u_l, s_a, s_b, phi): J_i C_ij J_j + delta_ij H_i."""
        n = len(self.L_um)
        H = np.zeros((n, 8, 8))
        H[:, 0, 0] = self.EA_pN / self.L_um
        c = (self.EI_pN_um2 / self.L_um)[:, None, None]
        Ja, Jb = J[:, 0], J[:, 1]
        H[:, 1:4, 1:4] = 4.0 * c * Ja @ Ja + Hs[:, 0]
        H[:, 4:7, 4:7] = 4.0 * c * Jb @ Jb + Hs[:, 1]
        H[:, 1:4, 4:7] = 2.0 * c * Ja @ Jb
        H[:, 4:7, 1:4] = 2.0 * c * Jb @ Ja
        H[:, 7, 7] = self.GJ_pN_um2 / self.L_um
        return H

    def _geometric_stiffness(self, k, N, g, T):
        """sum_k s_k d(B_k)/d(dx_a, dw_a, dx_b, dw_b) at fixed stresses s = (N, g_a, g_b, T)
        conjugate to (u_l, s_a, s_b, phi), (n, 12, 12)."""
        n = len(self.L_um)
        l, e, d = k["l"], k["e"], k["d"]
        eye = np.eye(3)
        P = eye - _outer(e, e)
        inv_l = (1.0 / l)[:, None, None]
        K = np.zeros((n, 12, 12))
        xa, wa, xb, wb = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)
        # axial: N d2l, d2l = P / l on the chord difference
        kl = N[:, None, None] * P * inv_l
        K[:, xa, xa] += kl
        K[:, xb, xb] += kl
        K[:, xa, xb] -= kl
        K[:, xb, xa] -= kl
        # bending: g_i . s_i at fixed g_i
        for i, w in ((0, wa), (1, wb)):  # the two end nodes, not the elements
            di, gi = d[:, i], g[:, i]
            c = _cross(di, gi)
            Pc = np.einsum("nij,nj->ni", P, c)
            ec = _dot(e, c)[:, None, None]
            M1 = -(_outer(Pc, e) + ec * P + _outer(e, Pc)) * inv_l**2
            gd = _dot(gi, di)[:, None, None]
            M2 = P @ (_outer(di, gi) - gd * eye) * inv_l
            ge = _cross(gi, e)
            M3 = _outer(di, ge) - _dot(di, ge)[:, None, None] * eye
            M4 = (_outer(gi, di) - gd * eye) @ P * inv_l
            K[:, xb, xb] += M1
            K[:, xb, xa] -= M1
            K[:, xa, xb] -= M1
            K[:, xa, xa] += M1
            K[:, xb, w] += M2
            K[:, xa, w] -= M2
            K[:, w, w] += M3
            K[:, w, xb] += M4
            K[:, w, xa] -= M4
        # twist: T phi at fixed T, d tau = A_a dw_a + A_b dw_b
        ma, mb = k["m"][:, 0], k["m"][:, 1]
        na, nb = k["n"][:, 0], k["n"][:, 1]
        Aa = 0.5 * (_outer(ma, nb) - _outer(na, mb)) + k["phi"][:, None, None] * eye
        Ab = -np.swapaxes(Aa, 1, 2)
        Tn = T[:, None, None]
        K[:, wa, wa] -= Tn * Aa
        K[:, wa, wb] -= Tn * Ab
        K[:, wb, wa] += Tn * Aa
        K[:, wb, wb] += Tn * Ab
        return K

    # protocol -------------------------------------------------------------------------------
    def evaluate(self, state, load=None):
        """(fe (n, 12) in pN and pN um, ke (n, 12, 12)) at `state`, DOF order [u_a, w_a, u_b, w_b]."""
        k = self._kinematics(state)
        N, g, T = self._stresses(k)
        J, gs, Hs = self._to_sine_measure(k, g)
        stress = np.concatenate([N[:, None], gs[:, 0], gs[:, 1], T[:, None]], axis=1)
        B = self._B(k)
        fe = np.einsum("nki,nk->ni", B, stress)
        ke = np.einsum("nki,nkl,nlj->nij", B, self._material_moduli(J, Hs), B)
        ke += self._geometric_stiffness(k, N, gs, T)
        return fe, ke

    def energy(self, state, load=None):
        """Local strain energy sum of EA/(2L) u_l^2 + GJ/(2L) phi^2 + 2EI/L (b_a^2 + b_a.b_b + b_b^2) (pN um)."""
        k = self._kinematics(state)
        ba, bb = k["beta"][:, 0], k["beta"][:, 1]
        u = k["l"] - self.L_um
        w = (0.5 * self.EA_pN / self.L_um * u**2 + 0.5 * self.GJ_pN_um2 / self.L_um * k["phi"] ** 2
             + 2.0 * self.EI_pN_um2 / self.L_um * (_dot(ba, ba) + _dot(ba, bb) + _dot(bb, bb)))
        return float(np.sum(w))

    def admissible(self, state):
        """Current length > 0 and local rotations below 90 degrees (the end tangents d_i and
        the chord make an acute angle; the two end triads differ by less than 90 degrees)."""
        k = self._kinematics(state)
        R = state.rot[self.rot_index]
        rel_trace = np.einsum("nij,nij->n", R[:, 1], R[:, 0])  # trace(R_b R_a^T)
        ok = (k["l"] > 0.0) & np.all(_dot(k["d"], k["e"][:, None, :]) > 0.0, axis=1) & (rel_trace > 1.0)
        return bool(np.all(ok))

    def outputs(self, state, load=None):
        """Per-element axial force (pN), bending moment magnitude at both ends (pN um), torque
        (pN um), current length (um), and the end bending moment vectors (global axes)."""
        k = self._kinematics(state)
        N, g, T = self._stresses(k)
        return {
            "axial_force_pN": N,
            "bending_moment_a_pN_um": np.linalg.norm(g[:, 0], axis=1),
            "bending_moment_b_pN_um": np.linalg.norm(g[:, 1], axis=1),
            "torque_pN_um": T,
            "length_um": k["l"],
            "bending_moment_vector_a_pN_um": g[:, 0],
            "bending_moment_vector_b_pN_um": g[:, 1],
        }
