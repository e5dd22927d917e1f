"""Zero-length linear springs between node pairs: the junctions between two cells' faces.

Each spring joins node a (one cell's face) to node b (the neighbour's face, at the same
reference position) and carries the force

    f_b = -f_a = K (u_b - u_a),   K = k_n n n^T + k_t (I - n n^T)

with n the fixed reference normal of the junction face and k_n, k_t (pN/um) the spring's normal
and tangential stiffness.  For a cohesive layer of stiffness k per area (Pa/um = pN/um^3), a
node's spring gets k times its share w of the face area (um^2): the traction at the node is
then t = K (u_b - u_a) / w = k [u].  The law is linear in the displacements (small rotations
of the junction), so the tangent is constant and the energy is (1/2) [u] . K [u].

Across a periodic seam (`geometry.monolayer.boundary: periodic`, springs), node b is the periodic
image of the neighbour's node: X_a = X_b + a, a the lattice vector (`image_lattice_um`), and
the neighbour's node moves as u_b + (F - I) a.  The jump is then [u] = u_b + (F - I) a - u_a
with F - I = diag(s_x, s_y, 0), the substrate's biaxial stretch, from the load parameters
"periodic_stretch_x" and "periodic_stretch_y" (0 before the first step and where a step does
not name them).
"""
from __future__ import annotations

import numpy as np

from endopipe.fem.elements import LoadParameter, per_element

PERIODIC_STRETCH_PARAMETERS = ("periodic_stretch_x", "periodic_stretch_y")


class JunctionSpringSet:
    """Zero-length springs of one junction reading (3 translational DOFs a node).

    Parameters
    ----------
    name : str
    conn : (n, 2) int, node indices (a, b) of each spring
    dofs : (n, 6) int, global DOFs, `DofMap.solid_element_dofs(conn)`
    normal_stiffness_pN_per_um, tangential_stiffness_pN_per_um : scalar or (n,), k_n and k_t >= 0
    normals : (n, 3) reference unit normals of the junction face at each spring
    image_lattice_um : (n, 3) or None, a = X_a - X_b of springs across a periodic seam
    """

    load_parameters: dict = {}

    def __init__(self, name, conn, dofs, normal_stiffness_pN_per_um, tangential_stiffness_pN_per_um, normals,
                 image_lattice_um=None):
        self.name = str(name)
        conn = np.asarray(conn)
        if conn.ndim != 2 or conn.shape[1] != 2 or not np.issubdtype(conn.dtype, np.integer):
            raise ValueError(f"spring set {self.name!r}: conn must be (n, 2) integer node indices, got {conn.shape}")
        self.conn = conn.astype(np.int64)
        n = len(self.conn)
        self.dofs = np.asarray(dofs, dtype=np.int64)
        if self.dofs.shape != (n, 6):
            raise ValueError(f"spring set {self.name!r}: dofs must have shape ({n}, 6); use DofMap.solid_element_dofs(conn)")
        self.k_normal = per_element(normal_stiffness_pN_per_um, n, "normal_stiffness_pN_per_um")
        self.k_tangential = per_element(tangential_stiffness_pN_per_um, n, "tangential_stiffness_pN_per_um")
        if np.any(self.k_normal < 0.0) or np.any(self.k_tangential < 0.0):
            raise ValueError(f"spring set {self.name!r}: stiffnesses must be >= 0")
        nrm = np.asarray(normals, float)
        if nrm.shape != (n, 3):
            raise ValueError(f"spring set {self.name!r}: normals must have shape ({n}, 3)")
        length = np.linalg.norm(nrm, axis=1)
        if n and np.any(np.abs(length - 1.0) > 1e-6):
            raise ValueError(f"spring set {self.name!r}: normals must be unit vectors")
        self.normals = nrm / np.where(length > 0.0, length, 1.0)[:, None]
        nnt = self.normals[:, :, None] * self.normals[:, None, :]
        self.K = self.k_normal[:, None, None] * nnt + self.k_tangential[:, None, None] * (np.eye(3) - nnt)
        self.image_lattice_um = None
        if image_lattice_um is not None:
            self.image_lattice_um = np.asarray(image_lattice_um, float).reshape(n, 3)
            self.load_parameters = {name: LoadParameter(initial=0.0, step_default=0.0)
                                    for name in PERIODIC_STRETCH_PARAMETERS}

    def opening_um(self, state, load=None) -> np.ndarray:
        """(n, 3) the jump u_b - u_a of each spring (um), + (F - I) a across a periodic seam."""
        jump = state.u_um[self.conn[:, 1]] - state.u_um[self.conn[:, 0]]
        if self.image_lattice_um is not None:
            load = load or {}
            stretch = np.array([load.get(p, 0.0) for p in PERIODIC_STRETCH_PARAMETERS] + [0.0])
            jump = jump + self.image_lattice_um * stretch
        return jump

    def forces_pN(self, state, load=None) -> np.ndarray:
        """(n, 3) the force on node b, K [u] (pN); node a gets its opposite."""
        return np.einsum("nij,nj->ni", self.K, self.opening_um(state, load))

    def evaluate(self, state, load=None):
        """(fe (n, 6) pN, ke (n, 6, 6) pN/um): internal forces -f, +f and the constant tangent."""
        f = self.forces_pN(state, load)
        fe = np.concatenate([-f, f], axis=1)
        ke = np.empty((len(f), 6, 6))
        ke[:, :3, :3] = self.K
        ke[:, 3:, 3:] = self.K
        ke[:, :3, 3:] = -self.K
        ke[:, 3:, :3] = -self.K
        return fe, ke

    def energy(self, state, load=None):
        """(1/2) sum [u] . K [u] (pN um)."""
        d = self.opening_um(state, load)
        return float(0.5 * np.einsum("ni,nij,nj->", d, self.K, d))

    def admissible(self, state):
        return True

    def outputs(self, state, load=None):
        """Per-spring force on node b (pN), its normal part (pN, positive = pulling the faces
        together resisted: the faces open) and the opening (um)."""
        f = self.forces_pN(state, load)
        d = self.opening_um(state, load)
        return {"force_pN": f, "normal_force_pN": np.einsum("ni,ni->n", f, self.normals), "opening_um": d}
