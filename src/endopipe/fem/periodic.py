"""Periodic constraints: u_slave = u_master + (F - I) a for matching nodes of opposite faces.

A periodic unit (one cell of a hexagonal lattice, a block of a homogeneous material) stands for
an infinite layer when each node of one face moves as its periodic image on the opposite face,
shifted by the macroscopic deformation: u(X + a) = u(X) + (F - I) a, with a the lattice vector
between the faces and F the macroscopic deformation gradient of the load step (the substrate
stretch, or the identity under pure shear flow).  Translations only: rotations stay free.

The constraints are eliminated, not enforced by multipliers (docs/solver.md, "Periodic
constraints"): each slave translation is an alias of its master's, u = T u_r + g with T a 0/1
matrix, so the reduced tangent T^T K T and residual T^T R are assembled directly by summing
every element's slave entries into its master's (`alias`), on the one sparsity pattern of the
aliased DOF maps.  The slave rows stay in the system as identity rows; a Newton correction
copies each master's correction to its slaves (`expand`), and the offsets g = (F - I) a move
with the load by an affine motion of the whole body (`moved_affinely`), which keeps every
constraint and strains no element.

Face pairs that meet at an edge (the hexagon's vertical edges, a block's edges and corners)
make chains: a node may be the slave of one pair and the master of another.  The nodes tied
together form classes (connected components of the pair graph); every class has one master
(its member that is no pair's slave, else its lowest index) and u_s - u_m = (F - I)(X_s - X_m),
which is the chain's sum of lattice vectors, checked to `tol_um`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

MATCH_TOL_UM = 1e-9  # a slave node's distance from its master's translated position


class PeriodicMeshError(ValueError):
    """A face pair whose nodes do not match under its lattice vector."""


@dataclass(frozen=True)
class FacePair:
    """Node pairs of two opposite faces: X[slave_nodes] = X[master_nodes] + lattice_um."""

    name: str  # e.g. "side 3 / side 0", used in every error about the pair
    slave_nodes: np.ndarray
    master_nodes: np.ndarray
    lattice_um: np.ndarray  # (3,) a, from the master face to the slave face


def pair_face_nodes(x0_um: np.ndarray, slave_face_nodes, master_face_nodes, lattice_um, name: str,
                    tol_um: float = MATCH_TOL_UM) -> FacePair:
    """Match every node of the slave face with the master-face node at X - a (within `tol_um`).

    Raises `PeriodicMeshError` naming the face pair if the faces have different node counts,
    or a slave node has no master at its translated position (a mesh that is not periodic, or
    a lattice vector that does not match it).
    """
    x0 = np.asarray(x0_um, float)
    slave = np.unique(np.asarray(slave_face_nodes, dtype=np.int64))
    master = np.unique(np.asarray(master_face_nodes, dtype=np.int64))
    a = np.asarray(lattice_um, float).reshape(3)
    if slave.size == 0 or slave.size != master.size:
        raise PeriodicMeshError(f"face pair {name!r}: the faces have {slave.size} and {master.size} nodes; a periodic "
                                "mesh has the same nodes on both (mesh them with gmsh's setPeriodic)")
    distance, nearest = cKDTree(x0[master]).query(x0[slave] - a)
    worst = int(np.argmax(distance))
    if distance[worst] > tol_um:
        raise PeriodicMeshError(
            f"face pair {name!r}: node {int(slave[worst])} at {np.round(x0[slave[worst]], 6).tolist()} um has no "
            f"node of the opposite face at X - a (a = {np.round(a, 6).tolist()} um; nearest {distance[worst]:.3g} um away, "
            f"tolerance {tol_um:g} um): the mesh is not periodic under this lattice vector")
    if np.unique(nearest).size != nearest.size:
        raise PeriodicMeshError(f"face pair {name!r}: two slave nodes share one master node")
    return FacePair(name, slave, master[nearest], a)


class PeriodicConstraints:
    """u_s = u_m + (F - I)(X_s - X_m) for every slave node s of its class's master m."""

    def __init__(self, x0_um: np.ndarray, pairs: list[FacePair], tol_um: float = MATCH_TOL_UM):
        x0 = np.asarray(x0_um, float)
        self.n_nodes = x0.shape[0]
        self.pairs = list(pairs)
        for pair in self.pairs:
            gap = np.linalg.norm(x0[pair.slave_nodes] - x0[pair.master_nodes] - pair.lattice_um, axis=1)
            if gap.size and gap.max() > tol_um:
                raise PeriodicMeshError(f"face pair {pair.name!r}: X_slave - X_master differs from the lattice vector "
                                        f"{np.round(pair.lattice_um, 6).tolist()} um by up to {gap.max():.3g} um")
        slaves = np.concatenate([p.slave_nodes for p in self.pairs]) if self.pairs else np.zeros(0, np.int64)
        masters = np.concatenate([p.master_nodes for p in self.pairs]) if self.pairs else np.zeros(0, np.int64)
        graph = sp.coo_matrix((np.ones(slaves.size), (slaves, masters)), shape=(self.n_nodes, self.n_nodes))
        _, label = connected_components(graph, directed=False)
        tied = np.unique(np.concatenate([slaves, masters]))
        # each class's master: a member that is no pair's slave, else its lowest index
        is_slave = np.zeros(self.n_nodes, dtype=bool)
        is_slave[slaves] = True
        rank = np.where(is_slave, self.n_nodes, 0) + np.arange(self.n_nodes)  # non-slaves first, then by index
        order = tied[np.lexsort((rank[tied], label[tied]))]
        first = np.r_[True, label[order][1:] != label[order][:-1]]
        root_of_label = dict(zip(label[order][first].tolist(), order[first].tolist()))
        root = np.array([root_of_label[k] for k in label[tied]], dtype=np.int64)
        keep = root != tied
        self.slave_nodes = tied[keep]
        self.master_nodes = root[keep]
        self.offsets_um = x0[self.slave_nodes] - x0[self.master_nodes]  # (m, 3): the chain's lattice vector
        self.slave_dofs = (3 * self.slave_nodes[:, None] + np.arange(3)).ravel()
        self.master_dofs = (3 * self.master_nodes[:, None] + np.arange(3)).ravel()

    def alias(self, n_dofs: int) -> np.ndarray:
        """(n_dofs,) the DOF each DOF is assembled into: a slave translation's master's, else itself."""
        out = np.arange(n_dofs, dtype=np.int64)
        out[self.slave_dofs] = self.master_dofs
        return out

    def slave_mask(self, n_dofs: int) -> np.ndarray:
        mask = np.zeros(n_dofs, dtype=bool)
        mask[self.slave_dofs] = True
        return mask

    def expand(self, du: np.ndarray) -> np.ndarray:
        """du with every slave translation set to its master's (T du_r), in place."""
        du[self.slave_dofs] = du[self.master_dofs]
        return du

    def moved_affinely(self, state, displacement_gradient: np.ndarray):
        """`state` moved by u += (dF) X at every node (rotations unchanged): the offsets of every
        constraint change by dF (X_s - X_m), and no element is strained."""
        grad = np.asarray(displacement_gradient, float)
        n = state.x0_um.size
        du = np.zeros(n + 3 * state.rot.shape[0])
        du[:n] = (state.x0_um @ grad.T).ravel()
        return state.updated(du)

    def violation_um(self, state, deformation_gradient: np.ndarray) -> float:
        """Largest |u_s - u_m - (F - I)(X_s - X_m)| (um): 0 up to round-off in every solver state."""
        g = self.offsets_um @ (np.asarray(deformation_gradient, float) - np.eye(3)).T
        gap = state.u_um[self.slave_nodes] - state.u_um[self.master_nodes] - g
        return float(np.abs(gap).max(initial=0.0))

    def check_not_prescribed(self, dofs: np.ndarray, what: str) -> None:
        """Error if a prescribed DOF is a slave translation: a node is constrained or prescribed,
        never both (prescribe its master, which carries the pair)."""
        clash = np.intersect1d(np.asarray(dofs, dtype=np.int64), self.slave_dofs)
        if clash.size:
            nodes = np.unique(clash // 3)
            names = sorted({p.name for p in self.pairs if np.isin(p.slave_nodes, nodes).any()}) or ["a chain"]
            raise ValueError(f"{what} prescribes {nodes.size} node(s) that are periodic slaves (first: node "
                             f"{int(nodes[0])}; face pair {', '.join(map(repr, names))}): a node is either constrained "
                             "periodically or prescribed; prescribe its master (which carries the pair) and leave "
                             "the slave out")

    def seam_forces_pN(self, element_sets, state, load: dict) -> np.ndarray:
        """(m, 3) the internal force f_int at each slave node with the element sets' own DOF maps
        (not aliased): the force the constraint carries across the seam onto the slave side."""
        n = 3 * state.x0_um.shape[0] + 3 * state.rot.shape[0]
        f = np.zeros(n)
        for es in element_sets:
            fe, _ = es.evaluate(state, load)
            dofs = np.asarray(es.dofs, dtype=np.int64)
            if dofs.size:
                f += np.bincount(dofs.ravel(), weights=np.asarray(fe).ravel(), minlength=n)
        return f[self.slave_dofs].reshape(-1, 3)
