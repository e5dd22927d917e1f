"""Prestrained, tension-only trusses: actin filaments, intermediate filaments, actin bundles.

Law (paper, eq. (3) and Table 2; SPEC "Cytoskeleton"): with L the meshed (reference) length,
l the current length and e = (x_b - x_a) / l the current unit vector from node a to node b,

    eps = (l - L) / L                      engineering strain against the meshed length
    N   = EA (eps - s eps0)                axial force (pN), s = load["prestrain_scale"]
    N   = 0  where N < 0 (slack)           if the set is tension only

A negative eps0 is a prestress (N = -s eps0 EA at zero displacement); a positive eps0 is a
wavy filament, slack until stretched by eps0.  The scale s is the set's load-step parameter
"prestrain_scale" (`load_parameters`): 0 before the first step, ramped to 1 by a step that does
not name it (so a first step ramps the prestress in), or to the value a step gives it.

Internal forces and consistent tangent (e.g. Crisfield, "Non-linear Finite Element Analysis of
Solids and Structures", vol. 1, section 3.3; Bonet & Wood, "Nonlinear Continuum Mechanics for
FE Analysis", section 7.4):

    fe_a = -N e,  fe_b = +N e
    k    = EA / L e e^T + N / l (I - e e^T),   ke = [[k, -k], [-k, k]]   (0 where slack)
    energy = EA L / 2 max(eps - s eps0, 0)^2   (tension only; no max otherwise)
"""
from __future__ import annotations

import numpy as np

from endopipe.fem.elements import LoadParameter, per_element

__all__ = ["TrussElementSet", "solid_circle_area_um2", "axial_stiffness_pN"]


def solid_circle_area_um2(diameter_um):
    """Area pi d^2 / 4 (um^2) of a solid circular filament of diameter d (um)."""
    d = np.asarray(diameter_um, float)
    if np.any(~np.isfinite(d)) or np.any(d <= 0.0):
        raise ValueError(f"diameter_um must be positive and finite, got {diameter_um!r}")
    return np.pi * d**2 / 4.0


def axial_stiffness_pN(youngs_modulus_Pa, diameter_um):
    """EA (pN) of a solid circular filament: E (Pa = pN/um^2) times pi d^2 / 4 (um^2).

    SPEC numbers: AF E = 2.2e9 Pa, d = 4.5 nm -> 3.50e4 pN; IF 2.0e9 Pa, 10 nm -> 1.57e5 pN;
    AB 0.34e6 Pa, 250 nm -> 1.67e4 pN.
    """
    e = np.asarray(youngs_modulus_Pa, float)
    if np.any(~np.isfinite(e)) or np.any(e <= 0.0):
        raise ValueError(f"youngs_modulus_Pa must be positive and finite, got {youngs_modulus_Pa!r}")
    return e * solid_circle_area_um2(diameter_um)


class TrussElementSet:
    """Two-node trusses of one filament family (3 translational DOFs a node).

    Parameters
    ----------
    name : str
    conn : (n, 2) int, node indices (a, b) of each truss
    x0_um : (n_nodes, 3) float, global reference coordinates (um); L = |X_b - X_a|
    dofs : (n, 6) int, global DOFs, `DofMap.solid_element_dofs(conn)`
    EA_pN : scalar or (n,), axial stiffness E A (pN)
    prestrain : scalar or (n,), eps0 (negative: prestress; positive: slack until stretched)
    tension_only : bool, drop compression (N = 0 where eps < s eps0)
    slack_smoothing_strain : float delta >= 0; 0 is the exact tension-only law.  With delta > 0
        the kink at the slack point is rounded (C1) over an elastic strain band of width
        delta: N = EA x^2 / (2 delta) for 0 < x < delta, N = EA (x - delta / 2) beyond
        (x = eps - s eps0).  The force then differs from the exact law by at most EA delta / 2;
        Newton no longer chatters on trusses sitting at their slack point.
    """

    load_parameters = {"prestrain_scale": LoadParameter(initial=0.0, step_default=1.0)}

    def __init__(self, name, conn, x0_um, dofs, EA_pN, prestrain, tension_only=True, slack_smoothing_strain=0.0):
        self.name = str(name)
        conn = np.asarray(conn)
        if conn.ndim != 2 or conn.shape[1] != 2:
            raise ValueError(f"truss set {self.name!r}: conn must have shape (n, 2), got {conn.shape}")
        if not np.issubdtype(conn.dtype, np.integer):
            raise ValueError(f"truss set {self.name!r}: conn must hold integer node indices")
        self.conn = conn.astype(np.int64)
        x0 = np.asarray(x0_um, float)
        if x0.ndim != 2 or x0.shape[1] != 3:
            raise ValueError(f"truss set {self.name!r}: x0_um must be the (n_nodes, 3) reference coordinates, got {x0.shape}")
        if self.conn.size and (self.conn.min() < 0 or self.conn.max() >= len(x0)):
            raise ValueError(f"truss set {self.name!r}: conn refers to nodes outside 0..{len(x0) - 1}")
        n = len(self.conn)
        self.dofs = np.asarray(dofs, dtype=np.int64)
        if self.dofs.shape != (n, 6):
            raise ValueError(f"truss set {self.name!r}: dofs must have shape ({n}, 6); use DofMap.solid_element_dofs(conn)")
        self.EA_pN = per_element(EA_pN, n, "EA_pN")
        if np.any(self.EA_pN <= 0.0):
            raise ValueError(f"truss set {self.name!r}: EA_pN must be positive")
        self.prestrain = per_element(prestrain, n, "prestrain")
        self.tension_only = bool(tension_only)
        self.delta = float(slack_smoothing_strain)
        if not np.isfinite(self.delta) or self.delta < 0.0:
            raise ValueError(f"truss set {self.name!r}: slack_smoothing_strain must be >= 0, got {slack_smoothing_strain!r}")
        d = x0[self.conn[:, 1]] - x0[self.conn[:, 0]]
        self.L_um = np.linalg.norm(d, axis=1)
        if np.any(self.L_um <= 0.0):
            bad = np.flatnonzero(self.L_um <= 0.0)[:5]
            raise ValueError(f"truss set {self.name!r}: elements {bad.tolist()} have zero reference length; merge or drop them")

    # kinematics and law -------------------------------------------------------------------
    def _kinematics(self, state):
        # reference chord plus relative displacement: keeps the digits of l - L when the
        # coordinates are large next to the element
        a, b = self.conn[:, 0], self.conn[:, 1]
        d = (state.x0_um[b] - state.x0_um[a]) + (state.u_um[b] - state.u_um[a])
        l = np.linalg.norm(d, axis=1)
        e = d / np.where(l > 0.0, l, 1.0)[:, None]
        return l, e

    def _law(self, l, load):
        """strain, elastic strain x, slack flag, force N (pN) and dN/dx (pN)."""
        s = _prestrain_scale(load)
        strain = (l - self.L_um) / self.L_um
        elastic = strain - s * self.prestrain
        slack = (elastic < 0.0) if self.tension_only else np.zeros(l.shape, bool)
        force = np.where(slack, 0.0, self.EA_pN * elastic)
        dforce = np.where(slack, 0.0, self.EA_pN)
        if self.tension_only and self.delta > 0.0:
            band = (elastic > 0.0) & (elastic < self.delta)
            beyond = elastic >= self.delta
            force = np.where(band, self.EA_pN * elastic**2 / (2.0 * self.delta), force)
            force = np.where(beyond, self.EA_pN * (elastic - 0.5 * self.delta), force)
            dforce = np.where(band, self.EA_pN * elastic / self.delta, dforce)
        return strain, elastic, slack, force, dforce

    def _energy_density(self, elastic, slack):
        """Energy per unit reference length (pN), the integral of N over the elastic strain."""
        if not (self.tension_only and self.delta > 0.0):
            return np.where(slack, 0.0, 0.5 * self.EA_pN * elastic**2)
        d = self.delta
        w_band = self.EA_pN * elastic**3 / (6.0 * d)
        w_beyond = self.EA_pN * (0.5 * (elastic - 0.5 * d) ** 2 + d * d / 24.0)
        return np.where(slack, 0.0, np.where(elastic < d, w_band, w_beyond))

    # protocol -------------------------------------------------------------------------------
    def evaluate(self, state, load=None):
        """(fe (n, 6) pN, ke (n, 6, 6) pN/um) at `state`; see the module docstring."""
        l, e = self._kinematics(state)
        _, _, slack, force, dforce = self._law(l, load)
        f = force[:, None] * e
        fe = np.concatenate([-f, f], axis=1)
        eet = e[:, :, None] * e[:, None, :]
        k_mat = (dforce / self.L_um)[:, None, None] * eet
        k_geo = (force / np.where(l > 0.0, l, 1.0))[:, None, None] * (np.eye(3) - eet)
        k = k_mat + k_geo
        ke = np.empty((len(l), 6, 6))
        ke[:, :3, :3] = k
        ke[:, 3:, 3:] = k
        ke[:, :3, 3:] = -k
        ke[:, 3:, :3] = -k
        return fe, ke

    def energy(self, state, load=None):
        """Stored energy sum EA L / 2 (eps - s eps0)^2 over taut trusses (pN um)."""
        l, _ = self._kinematics(state)
        _, elastic, slack, _, _ = self._law(l, load)
        return float(np.sum(self.L_um * self._energy_density(elastic, slack)))

    def admissible(self, state):
        """False if any truss has collapsed to zero length (its direction is undefined)."""
        l, _ = self._kinematics(state)
        return bool(np.all(l > 0.0))

    def outputs(self, state, load=None):
        """Per-truss axial force (pN), engineering strain, slack flag and current length (um)."""
        l, _ = self._kinematics(state)
        strain, _, slack, force, _ = self._law(l, load)
        return {
            "force_pN": force,
            "strain_eng": strain,
            "slack": slack,
            "length_um": l,
        }


def _prestrain_scale(load):
    if load is None:
        return 1.0
    s = float(load.get("prestrain_scale", 1.0))
    if not np.isfinite(s):
        raise ValueError(f"load['prestrain_scale'] must be finite, got {s!r}")
    return s
