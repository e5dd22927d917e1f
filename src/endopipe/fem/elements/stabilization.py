"""Numerical stabilisation of nearly neutral modes, as an element set of one DOF per element.

A spring of stiffness c from every listed translational DOF to its value at the start of the
load increment, i.e. a pseudo-viscous force

    f = c (u - u_start),   k = c   (pN, pN/um)

that vanishes as the increment shrinks.  It pins nearly neutral modes (a buckled microtubule
star: centrosome and MT inner nodes, held by nothing else; a sphere's tilt between plates
touching its poles) so that Newton can converge.  Its forces are numerical, not internal forces
of the body: the set is left out of the solver's internal force scale (`in_force_reference`).
"""
from __future__ import annotations

import numpy as np

__all__ = ["PseudoViscousStabilization"]


class PseudoViscousStabilization:
    """Springs c (pN/um) from translational DOFs to their values at the start of the increment.

    Parameters
    ----------
    dofs : int array, translational DOFs (each at most once)
    c_pN_per_um : scalar or one value per DOF; DOFs with c <= 0 are left out
    n_nodes : number of nodes of the model (translational DOFs are 0 .. 3 n_nodes - 1)
    """

    name = "stabilization"
    in_force_reference = False

    def __init__(self, dofs, c_pN_per_um, n_nodes: int):
        dofs = np.asarray(dofs, dtype=np.int64).reshape(-1)
        c = np.broadcast_to(np.asarray(c_pN_per_um, dtype=float), dofs.shape)
        if np.unique(dofs).size != dofs.size:
            raise ValueError("stabilization: a DOF is listed twice")
        if dofs.size and dofs.max() >= 3 * n_nodes:
            raise ValueError("stabilization acts on translational DOFs only")
        self.stabilized_dofs, self.c_pN_per_um = dofs[c > 0.0], c[c > 0.0].copy()
        self.dofs = self.stabilized_dofs[:, None]
        self.u_start_um = None

    @classmethod
    def from_option(cls, stabilization, n_nodes: int):
        """The set of a `SolverOptions.stabilization` pair (dofs, c), or None for None."""
        if stabilization is None:
            return None
        return cls(stabilization[0], stabilization[1], n_nodes)

    def start_increment(self, state):
        self.u_start_um = state.u_um.reshape(-1)[self.stabilized_dofs].copy()

    def _travel_um(self, state) -> np.ndarray:
        """u - u_start at every stabilised DOF (um); zero before the first increment."""
        u = state.u_um.reshape(-1)[self.stabilized_dofs]
        return u - (u if self.u_start_um is None else self.u_start_um)

    def force_pN(self, state) -> np.ndarray:
        """c (u - u_start) at every stabilised DOF (pN)."""
        return self.c_pN_per_um * self._travel_um(state)

    # protocol -------------------------------------------------------------------------------
    def evaluate(self, state, load=None):
        """(fe (n, 1) pN, ke (n, 1, 1) pN/um) for the n stabilised DOFs."""
        return self.force_pN(state).reshape(-1, 1), self.c_pN_per_um.reshape(-1, 1, 1)

    def energy(self, state, load=None):
        """Energy of the springs, sum c (u - u_start)^2 / 2 (pN um)."""
        return float(np.sum(0.5 * self.c_pN_per_um * self._travel_um(state) ** 2))

    def admissible(self, state):
        return True

    def outputs(self, state, load=None):
        """The pseudo-viscous force at every stabilised DOF (pN)."""
        return {"force_pN": self.force_pN(state)}
