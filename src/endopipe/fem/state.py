"""Degrees of freedom and the nodal state of a model mixing 3-DOF and 6-DOF nodes.

Numbering (fixed, every module relies on it):

- node i (0 <= i < n_nodes) has translational DOFs 3 i, 3 i + 1, 3 i + 2 (x, y, z; um);
- rotation node k (0 <= k < n_rot) belongs to node `rot_nodes[k]` and has rotational DOFs
  3 n_nodes + 3 k + (0, 1, 2), work-conjugate to moments about the global x, y, z axes.

Rotations are updated multiplicatively, R <- expm(skew(dtheta)) R, with dtheta a spatial
(global-axes) rotation increment; the tangent of a beam is the derivative of its residual
with respect to these spatial increments.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def skew(v: np.ndarray) -> np.ndarray:
    """Skew matrices (..., 3, 3) of vectors (..., 3): skew(a) @ b = a x b."""
    v = np.asarray(v, float)
    s = np.zeros(v.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -v[..., 2], v[..., 1]
    s[..., 1, 0], s[..., 1, 2] = v[..., 2], -v[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -v[..., 1], v[..., 0]
    return s


def rotation_matrix(theta: np.ndarray) -> np.ndarray:
    """Rodrigues' formula expm(skew(theta)) for rotation vectors (..., 3)."""
    theta = np.asarray(theta, float)
    angle = np.linalg.norm(theta, axis=-1)[..., None, None]
    k = skew(theta)
    small = angle < 1e-8
    safe = np.where(small, 1.0, angle)
    a = np.where(small, 1.0 - angle**2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - angle**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    return np.eye(3) + a * k + b * (k @ k)


def rotation_vector(rot: np.ndarray) -> np.ndarray:
    """Inverse of `rotation_matrix` for angles below pi (log map), batched (..., 3, 3)."""
    rot = np.asarray(rot, float)
    cos = np.clip((np.trace(rot, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos)
    w = 0.5 * np.stack([rot[..., 2, 1] - rot[..., 1, 2], rot[..., 0, 2] - rot[..., 2, 0], rot[..., 1, 0] - rot[..., 0, 1]], axis=-1)
    sin = np.sin(angle)
    small = angle < 1e-6
    factor = np.where(small, 1.0 + angle**2 / 6.0, angle / np.where(small, 1.0, sin))
    return w * factor[..., None]


@dataclass
class DofMap:
    """Global DOF numbering for `n_nodes` nodes of which `rot_nodes` also rotate."""

    n_nodes: int
    rot_nodes: np.ndarray  # (n_rot,) node indices carrying rotations, sorted, unique

    def __post_init__(self):
        self.rot_nodes = np.asarray(self.rot_nodes, dtype=np.int64).reshape(-1)
        self.rot_index_of_node = np.full(self.n_nodes, -1, dtype=np.int64)
        self.rot_index_of_node[self.rot_nodes] = np.arange(self.rot_nodes.size)

    @property
    def n_rot(self) -> int:
        return int(self.rot_nodes.size)

    @property
    def n_dofs(self) -> int:
        return 3 * self.n_nodes + 3 * self.n_rot

    def translation_dofs(self, nodes: np.ndarray) -> np.ndarray:
        """(..., 3) translational DOFs of node indices (...)."""
        nodes = np.asarray(nodes, dtype=np.int64)
        return 3 * nodes[..., None] + np.arange(3)

    def rotation_dofs(self, nodes: np.ndarray) -> np.ndarray:
        """(..., 3) rotational DOFs of node indices (...); error if a node does not rotate."""
        nodes = np.asarray(nodes, dtype=np.int64)
        k = self.rot_index_of_node[nodes]
        if np.any(k < 0):
            bad = np.unique(nodes[k < 0])[:5]
            raise ValueError(f"nodes {bad.tolist()} have no rotational DOFs; add them to rot_nodes")
        return 3 * self.n_nodes + 3 * k[..., None] + np.arange(3)

    def solid_element_dofs(self, conn: np.ndarray) -> np.ndarray:
        """(n_elem, 3 n_en) DOFs of elements with translational nodes only, node-major."""
        return self.translation_dofs(conn).reshape(len(conn), -1)

    def beam_element_dofs(self, conn: np.ndarray) -> np.ndarray:
        """(n_elem, 12) DOFs of 2-node beams: [u_a, theta_a, u_b, theta_b]."""
        conn = np.asarray(conn, dtype=np.int64)
        parts = [
            self.translation_dofs(conn[:, 0]),
            self.rotation_dofs(conn[:, 0]),
            self.translation_dofs(conn[:, 1]),
            self.rotation_dofs(conn[:, 1]),
        ]
        return np.concatenate(parts, axis=1)


@dataclass
class State:
    """Reference coordinates, displacements and nodal rotations (um, rad)."""

    x0_um: np.ndarray  # (n_nodes, 3)
    u_um: np.ndarray  # (n_nodes, 3)
    rot: np.ndarray  # (n_rot, 3, 3) rotation matrices of the rotation nodes

    @classmethod
    def initial(cls, x0_um: np.ndarray, n_rot: int) -> "State":
        x0 = np.asarray(x0_um, float)
        return cls(x0, np.zeros_like(x0), np.tile(np.eye(3), (n_rot, 1, 1)))

    @property
    def x_um(self) -> np.ndarray:
        return self.x0_um + self.u_um

    def copy(self) -> "State":
        return State(self.x0_um, self.u_um.copy(), self.rot.copy())

    def updated(self, du: np.ndarray) -> "State":
        """New state after a global increment du (n_dofs,): u += du_u, R <- expm(du_theta) R."""
        n = self.x0_um.size
        u = self.u_um + du[:n].reshape(-1, 3)
        rot = self.rot
        if self.rot.shape[0]:
            rot = rotation_matrix(du[n:].reshape(-1, 3)) @ self.rot
        return State(self.x0_um, u, rot)

    def extrapolated(self, previous: "State", ratio: float) -> "State":
        """The secant predictor: this state moved on by `ratio` times its change since
        `previous`, u + ratio (u - u_prev) and R <- expm(ratio theta) R with theta the spatial
        rotation vector of R R_prev^T (exact on a path linear in u and in a fixed-axis angle)."""
        du = (self.u_um - previous.u_um).reshape(-1)
        theta = rotation_vector(self.rot @ np.swapaxes(previous.rot, -1, -2)).reshape(-1)
        return self.updated(ratio * np.concatenate([du, theta]))
