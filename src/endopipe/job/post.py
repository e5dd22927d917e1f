"""Post-processing of a converged state: the quantities every run writes (SPEC, "Quantities
each run must write"; paper Sections 3.1-3.6).

- Nucleus: principal logarithmic strains eps = eig((1/2) ln(F F^T)) at every quadrature point
  of the "nucleus" set (eps1 the largest, eps3 the smallest), their extremes, and robust
  statistics beside them: volume-weighted percentiles over the quadrature points, weights
  det(J0) w_q (the reference volume each point stands for).
- Solids: Cauchy stress sigma = P F^T / J and von Mises stress (for the VTU files).
- Cytoplasm: engineering shear strain gamma_ij (angle change between the reference directions
  e_i, e_j, `endopipe.fem.strain.engineering_shear_strain`) in the plane of a shear load.
- Filaments: one row per truss (AF, AB, IF) and per beam element (MT): lengths (um), strain,
  force (pN), slack flags, MT axial force (pN) and end bending moments (pN um).
- Reactions (pN) summed from the solver's residual f_int - f_ext on constrained DOFs.
- Cell volume (um^3), height (um) and focal-adhesion displacements (um).

Everything is evaluated from the State with the element sets' own reference data (shape
function gradients dN/dX and det(J0) w_q of the solid sets), so it is consistent with what the
solver integrated.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from endopipe.fem.strain import axis_index, engineering_shear_strain, principal_log_strains
from endopipe.names import FAMILIES

MT_ROUND_OFF_PN = 1e-6  # axial force below which an MT counts as stress-free (round-off ~1e-9 pN)

TRUSS_FAMILIES = ("AF", "AB", "IF")
BEAM_FAMILIES = ("MT",)
FAMILY_ORDER = FAMILIES  # the order of the filament table and the VTU blocks
SOLID_SETS = ("cytoplasm", "nucleus")

FILAMENT_COLUMNS = [
    "family", "element", "node_a", "node_b", "length0_um", "length_um", "strain", "force_pN", "slack",
    "axial_force_pN", "bending_moment_a_pN_um", "bending_moment_b_pN_um",
]


# ---------------------------------------------------------------------------- helpers
def element_set(model, name: str):
    """The element set called `name` of `model`, or None if the model has none."""
    for es in model.element_sets:
        if getattr(es, "name", None) == name:
            return es
    return None


def solid_sets(model) -> list:
    """The continuum (tetrahedron) sets of `model`: cytoplasm and nucleus."""
    from endopipe.fem.elements.solid import SolidElementSet

    return [es for es in model.element_sets if isinstance(es, SolidElementSet)]


def quadrature_F(es, state) -> np.ndarray:
    """Deformation gradients F (n_elem, n_qp, 3, 3) of a solid set, F_iJ = sum_a x_ai dN_a/dX_J."""
    x = np.asarray(state.x_um)[es.conn]  # (e, a, i)
    return np.einsum("eai,eqaJ->eqiJ", x, es.dN_dX)


def weighted_percentile(values, weights, q: float) -> float:
    """Weighted q-th percentile (0 <= q <= 100), the inverted weighted CDF.

    The smallest value v_k of the sorted values such that the weight of all values <= v_k is
    at least q/100 of the total weight; with equal weights this is numpy's
    ``method="inverted_cdf"``.  The result is always an attained value.  NaN if empty.
    """
    v = np.asarray(values, float).reshape(-1)
    w = np.asarray(weights, float).reshape(-1)
    if v.shape != w.shape:
        raise ValueError(f"weighted_percentile: {v.size} values but {w.size} weights")
    if not 0.0 <= q <= 100.0:
        raise ValueError(f"weighted_percentile: q must lie in [0, 100], got {q!r}")
    ok = np.isfinite(v) & np.isfinite(w)
    v, w = v[ok], w[ok]
    if v.size == 0:
        return float("nan")
    if np.any(w < 0.0) or w.sum() <= 0.0:
        raise ValueError("weighted_percentile: weights must be non-negative with a positive sum")
    order = np.argsort(v, kind="stable")
    v, cw = v[order], np.cumsum(w[order])
    target = q / 100.0 * cw[-1]
    # relative tolerance so that e.g. equal weights summing to exactly q/100 hit their value
    k = int(np.searchsorted(cw, target * (1.0 - 1e-12), side="left"))
    return float(v[min(k, v.size - 1)])


def _plane(plane) -> tuple[int, int]:
    if isinstance(plane, str):
        if len(plane) != 2:
            raise ValueError(f"plane must be two axes such as 'xz' or (0, 2), got {plane!r}")
        plane = tuple(plane)
    i, j = (axis_index(a) for a in plane)
    if i == j:
        raise ValueError(f"plane needs two different axes, got {plane!r}")
    return i, j


def _qp_positions_um(es, coords_um) -> np.ndarray:
    """Positions (n_elem, n_qp, 3) of the quadrature points in the configuration `coords_um`."""
    from endopipe.fem.elements.quadrature import shape_functions

    N, _ = shape_functions(es.kind, es.qp_ref)  # (q, a)
    return np.einsum("qa,eai->eqi", N, np.asarray(coords_um)[es.conn])


# ---------------------------------------------------------------------------- continuum
def nucleus_strains(model, state, set_name: str = "nucleus") -> dict:
    """Principal logarithmic strains of the nucleus (SPEC; paper Section 3, Figs. 9-14).

    Scalars: ``nucleus_max_eps1`` / ``nucleus_min_eps3`` (extremes over all quadrature points),
    ``nucleus_eps1_p99`` / ``nucleus_eps3_p01`` (volume-weighted 99th / 1st percentiles, see
    `weighted_percentile`), ``nucleus_max_eps1_at_um`` / ``nucleus_min_eps3_at_um`` (reference
    position of the extreme point, um), ``nucleus_volume0_um3`` / ``nucleus_volume_um3``.
    Fields (n_elem,): ``eps1_log_max`` / ``eps3_log_min`` (extremes over each element's points),
    ``J`` (current / reference element volume).  NaN (and empty fields) without a nucleus.
    """
    es = element_set(model, set_name)
    nan3 = np.full(3, np.nan)
    if es is None or len(es.conn) == 0:
        empty = np.zeros(0)
        return {"nucleus_max_eps1": np.nan, "nucleus_min_eps3": np.nan, "nucleus_eps1_p99": np.nan,
                "nucleus_eps3_p01": np.nan, "nucleus_max_eps1_at_um": nan3, "nucleus_min_eps3_at_um": nan3,
                "nucleus_volume0_um3": 0.0, "nucleus_volume_um3": 0.0,
                "eps1_log_max": empty, "eps3_log_min": empty, "J": empty}
    F = quadrature_F(es, state)
    eps = principal_log_strains(F)  # ascending: eps3, eps2, eps1
    eps1, eps3 = eps[..., 2], eps[..., 0]
    dV = es.dV_um3
    detF = np.linalg.det(F)
    X_q = _qp_positions_um(es, state.x0_um)
    i1 = np.unravel_index(np.nanargmax(eps1), eps1.shape)
    i3 = np.unravel_index(np.nanargmin(eps3), eps3.shape)
    V0 = dV.sum(axis=1)
    return {
        "nucleus_max_eps1": float(eps1[i1]),
        "nucleus_min_eps3": float(eps3[i3]),
        "nucleus_eps1_p99": weighted_percentile(eps1, dV, 99.0),
        "nucleus_eps3_p01": weighted_percentile(eps3, dV, 1.0),
        "nucleus_max_eps1_at_um": X_q[i1],
        "nucleus_min_eps3_at_um": X_q[i3],
        "nucleus_volume0_um3": float(V0.sum()),
        "nucleus_volume_um3": float((detF * dV).sum()),
        "eps1_log_max": eps1.max(axis=1),
        "eps3_log_min": eps3.min(axis=1),
        "J": (detF * dV).sum(axis=1) / V0,
    }


def cytoplasm_shear_strain(model, state, plane=(0, 2), set_name: str = "cytoplasm") -> dict:
    """Engineering shear strain |gamma_ij| of the cytoplasm in `plane` (paper Section 3.5, Fig. 14).

    `plane` = (i, j) or e.g. "xz": gamma is the change of the right angle between fibres along
    e_i and e_j (atan(g) for simple shear x += g z with plane (0, 2)).  Returns
    ``cytoplasm_max_shear_strain`` (max |gamma| over the quadrature points, rad),
    ``cytoplasm_shear_strain_p99`` (volume-weighted 99th percentile of |gamma|),
    ``cytoplasm_max_shear_strain_signed`` (gamma at that point), and the field
    ``shear_strain_abs_max`` (n_elem,): max |gamma| over each element's points.  All values
    are numbers or arrays (callers store every scalar as a float).
    """
    i, j = _plane(plane)
    es = element_set(model, set_name)
    if es is None or len(es.conn) == 0:
        return {"cytoplasm_max_shear_strain": np.nan, "cytoplasm_shear_strain_p99": np.nan,
                "cytoplasm_max_shear_strain_signed": np.nan, "shear_strain_abs_max": np.zeros(0)}
    gamma = engineering_shear_strain(quadrature_F(es, state), i, j)  # (e, q)
    g_abs = np.abs(gamma)
    k = np.unravel_index(np.nanargmax(g_abs), g_abs.shape)
    return {
        "cytoplasm_max_shear_strain": float(g_abs[k]),
        "cytoplasm_shear_strain_p99": weighted_percentile(g_abs, es.dV_um3, 99.0),
        "cytoplasm_max_shear_strain_signed": float(gamma[k]),
        "shear_strain_abs_max": g_abs.max(axis=1),
    }


def cauchy_stress_Pa(es, state, F=None) -> np.ndarray:
    """True (Cauchy) stress sigma = P F^T / J (Pa), (n_elem, n_qp, 3, 3), at every quadrature
    point of a solid set, from its neo-Hookean law (`endopipe.fem.materials.NeoHookean`)."""
    F = quadrature_F(es, state) if F is None else F
    P = es.material.first_piola(F)
    return np.matmul(P, F.swapaxes(-1, -2)) / np.linalg.det(F)[..., None, None]


def element_cauchy_stress_Pa(es, state, F=None) -> np.ndarray:
    """Cauchy stress (n_elem, 3, 3) of each element: the mean over its reference volume,
    sum_q sigma_q det(J0) w_q / sum_q det(J0) w_q."""
    sigma = cauchy_stress_Pa(es, state, F)
    w = es.dV_um3 / es.dV_um3.sum(axis=1, keepdims=True)
    return np.einsum("eq,eqij->eij", w, sigma)


def von_mises_Pa(sigma) -> np.ndarray:
    """Von Mises stress sqrt(3/2 s:s), s = sigma - tr(sigma)/3 I, of stresses (..., 3, 3)."""
    sigma = np.asarray(sigma, float)
    s = sigma - np.trace(sigma, axis1=-2, axis2=-1)[..., None, None] / 3.0 * np.eye(3)
    return np.sqrt(1.5 * np.einsum("...ij,...ij->...", s, s))


def cell_volume_um3(model, state) -> float:
    """Deformed volume of cytoplasm + nucleus (um^3): sum over tets and points of det F det(J0) w_q."""
    total = 0.0
    for es in solid_sets(model):
        if len(es.conn):
            total += float(np.sum(np.linalg.det(quadrature_F(es, state)) * es.dV_um3))
    return total


def cross_section_area_um2(model, axis=2, level_um: float = 0.0) -> float:
    """Area (um^2) of the undeformed meshed cell's section by the plane x[axis] = level_um.

    The outer surface's facets (tri3, or each tri6 split into its four corner/mid-edge triangles)
    are cut by the plane; each cut gives a chord (p, q) of the section's boundary, and the
    section, star-shaped about the chords' centroid c (the sphere's is), has area
    sum |(p - c) x (q - c)| / 2.  The paper's a = 42.9866 um^2 (Section 3.2) is this area of its
    meshed 7.4 um sphere: pi R^2 is 43.0084 um^2.
    """
    a = axis_index(axis)
    x = np.asarray(model.state0.x0_um)
    tris = np.asarray(model.mesh["surface_tris"])
    if tris.shape[1] == 6:  # vertices 0-2, mid-edge nodes 3:(0,1) 4:(1,2) 5:(2,0)
        tris = tris[:, [0, 3, 5, 3, 1, 4, 5, 4, 2, 3, 4, 5]].reshape(-1, 3)
    d = x[tris, a] - level_um  # (t, 3) signed distances of the corners
    below = d < 0.0  # a corner on the plane counts as above: a facet edge in the plane is cut once
    chords = []
    for tri, dist, low in zip(tris, d, below):
        if low.all() or not low.any():
            continue
        cuts = []
        for i, j in ((0, 1), (1, 2), (2, 0)):
            if low[i] != low[j]:
                s = dist[i] / (dist[i] - dist[j])
                cuts.append(x[tri[i]] + s * (x[tri[j]] - x[tri[i]]))
        chords.append(cuts[:2])
    if not chords:
        return 0.0
    pq = np.delete(np.asarray(chords), a, axis=2)  # (n, 2 points, 2 in-plane coordinates)
    rel = pq - pq.reshape(-1, 2).mean(axis=0)
    return float(0.5 * np.abs(rel[:, 0, 0] * rel[:, 1, 1] - rel[:, 0, 1] * rel[:, 1, 0]).sum())


def cell_height_um(model, state, axis=2) -> float:
    """Extent of the deformed mesh along `axis` (um): max - min of the mesh nodes' coordinate."""
    a = axis_index(axis)
    x = np.asarray(state.x_um)[: model.n_mesh_nodes, a]
    return float(x.max() - x.min())


def fa_nodes(model) -> np.ndarray:
    """Global node of every focal adhesion (topology order); empty without a topology.

    Reads ``topology["focal_adhesions"]`` (topology node indices, or a dict with "nodes"), or,
    if absent, the topology nodes of kind "fa"; maps them through `model.topology_node`.
    """
    topo = model.topology
    if not topo:
        return np.zeros(0, dtype=np.int64)
    fa = topo.get("focal_adhesions")
    if isinstance(fa, dict):
        fa = fa.get("nodes", fa.get("node_indices"))
    if fa is None:
        kinds = np.asarray(topo.get("nodes", {}).get("kind", []), dtype=object)
        fa = np.flatnonzero(kinds == "fa")
    idx = np.asarray(fa, dtype=np.int64).reshape(-1)
    nodes = np.asarray(model.topology_node, dtype=np.int64)[idx]
    if np.any(nodes < 0):
        raise ValueError(f"model {model.name!r}: focal adhesions {idx[nodes < 0][:5].tolist()} have no mesh node; "
                         "rebuild the mesh from this topology")
    return nodes


def fa_displacements_um(model, state) -> np.ndarray:
    """Displacement magnitude |u| (um) of each focal-adhesion node, in topology order."""
    return np.linalg.norm(np.asarray(state.u_um)[fa_nodes(model)], axis=1)


# ---------------------------------------------------------------------------- reactions
def reaction_sum(result, nodes, axis) -> float:
    """Sum (pN) of the reactions f_int - f_ext on the translational DOFs 3 node + axis.

    `result` is a `SolveResult` (its .residual) or the residual vector itself.
    """
    residual = np.asarray(getattr(result, "residual", result), float).reshape(-1)
    a = axis_index(axis)
    nodes = np.unique(np.asarray(nodes, dtype=np.int64).reshape(-1))
    dofs = 3 * nodes + a
    if nodes.size and (nodes.min() < 0 or dofs.max() >= residual.size):
        raise ValueError(f"reaction_sum: nodes outside 0..{residual.size // 3 - 1} of the residual")
    return float(residual[dofs].sum())


# ---------------------------------------------------------------------------- filaments
def _first(out: dict, *keys):
    for k in keys:
        if k in out:
            return np.asarray(out[k])
    return None


def prestress_network_summary(model, prestressed_table: pd.DataFrame) -> dict:
    """How much of the cytoskeleton's prestress the prestressed state keeps (issue "the
    cytoskeleton that carries load"), from `filament_table` of the prestressed state:

    - `prestress_{AF,AB}_force_fraction`: the mean truss force over EA |eps0|, the force each
      filament's prestrain asks for on a rigid cell (1 = nothing relaxed; absent without prestrain);
    - `prestress_MT_max_compression_pN`: the largest compressive axial force of any MT element
      (0 if none is compressed by more than MT_ROUND_OFF_PN);
    - `prestress_MT_compressed_count`: MTs whose mean axial force over their elements is compressive
      (below -MT_ROUND_OFF_PN: a stress-free MT, `topology.prestress_order: actin_first`, carries
      round-off of ~1e-9 pN).
    """
    out = {}
    for fam in ("AF", "AB"):
        es = model.families.get(fam)
        sub = prestressed_table[prestressed_table["family"] == fam]
        if es is None or not len(sub):
            continue
        asked = np.asarray(es.EA_pN, float) * np.abs(np.asarray(es.prestrain, float))
        if np.all(asked > 0.0):
            out[f"prestress_{fam}_force_fraction"] = float(np.mean(sub["force_pN"].to_numpy(float) / asked))
    mt = prestressed_table[prestressed_table["family"] == "MT"]
    if len(mt) and model.topology is not None:
        axial = mt["axial_force_pN"].to_numpy(float)
        compression = float(max(0.0, -axial.min()))
        out["prestress_MT_max_compression_pN"] = compression if compression > MT_ROUND_OFF_PN else 0.0
        filament = np.asarray(model.topology["families"]["MT"]["filament"], dtype=np.int64)
        mean_axial = np.bincount(filament, weights=axial) / np.bincount(filament)
        out["prestress_MT_compressed_count"] = int(np.sum(mean_axial < -MT_ROUND_OFF_PN))
    return out


def fa_bonded_count(model, result) -> int:
    """Focal adhesions tied at the end of `result`: any translational DOF of the FA node prescribed
    (a bonded pipette or plate, a face held or moved, a contact plate)."""
    fa = fa_nodes(model)
    constrained = getattr(result, "constrained_dofs", None)
    if not fa.size or constrained is None:
        return 0
    tied = np.zeros(model.dofmap.n_dofs, dtype=bool)
    tied[np.asarray(constrained, dtype=np.int64)] = True
    return int(np.sum(tied[3 * fa] | tied[3 * fa + 1] | tied[3 * fa + 2]))


def filament_table(model, state, load=None) -> pd.DataFrame:
    """One row per AF/AB/IF truss and per MT beam element (SPEC "forces in every AF/AB/IF and
    axial force plus bending moment in every MT").

    Columns: family, element (index in the family), node_a, node_b (global nodes),
    length0_um, length_um, strain (engineering, (l - L)/L), force_pN (truss force; for MT the
    axial force, so one column holds every filament force), slack (trusses; <NA> for MT),
    axial_force_pN, bending_moment_a_pN_um, bending_moment_b_pN_um (MT; NaN for trusses).
    """
    load = {} if load is None else load
    x0, x = np.asarray(state.x0_um), np.asarray(state.x_um)
    frames = []
    fams = sorted(model.families, key=lambda f: (FAMILY_ORDER.index(f) if f in FAMILY_ORDER else 99, f))
    for fam in fams:
        es = model.families[fam]
        conn = np.asarray(es.conn, dtype=np.int64)
        n = len(conn)
        if n == 0:
            continue
        L = np.linalg.norm(x0[conn[:, 1]] - x0[conn[:, 0]], axis=1)
        ell = np.linalg.norm(x[conn[:, 1]] - x[conn[:, 0]], axis=1)
        out = es.outputs(state, load)
        nan = np.full(n, np.nan)
        is_beam = fam in BEAM_FAMILIES or "axial_force_pN" in out
        if is_beam:
            N = _first(out, "axial_force_pN")
            ma = _first(out, "bending_moment_a_pN_um")
            mb = _first(out, "bending_moment_b_pN_um")
            cols = dict(force_pN=N, slack=pd.array([pd.NA] * n, dtype="boolean"), axial_force_pN=N,
                        bending_moment_a_pN_um=nan if ma is None else ma,
                        bending_moment_b_pN_um=nan if mb is None else mb)
        else:
            N = _first(out, "force_pN")
            slack = _first(out, "slack")
            if slack is None:
                slack = N <= 0.0
            cols = dict(force_pN=N, slack=pd.array(slack.astype(bool), dtype="boolean"), axial_force_pN=nan,
                        bending_moment_a_pN_um=nan, bending_moment_b_pN_um=nan)
        frames.append(pd.DataFrame({
            "family": fam, "element": np.arange(n), "node_a": conn[:, 0], "node_b": conn[:, 1],
            "length0_um": L, "length_um": ell, "strain": (ell - L) / L, **cols,
        }, columns=FILAMENT_COLUMNS))
    if not frames:
        empty = {c: pd.Series(dtype=float) for c in FILAMENT_COLUMNS}
        empty.update(family=pd.Series(dtype=object), element=pd.Series(dtype=np.int64),
                     node_a=pd.Series(dtype=np.int64), node_b=pd.Series(dtype=np.int64),
                     slack=pd.Series(dtype="boolean"))
        return pd.DataFrame(empty, columns=FILAMENT_COLUMNS)
    return pd.concat(frames, ignore_index=True)


def filament_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per family (index): n_elements, n_slack (trusses; 0 for MT), n_taut, max_force_pN,
    min_force_pN, mean_force_pN, total_force_pN, max_abs_bending_moment_pN_um (MT; NaN else)."""
    rows = {}
    for fam, g in table.groupby("family", sort=False):
        f = g["force_pN"].to_numpy(float)
        slack = g["slack"].fillna(False).to_numpy(bool)
        m = np.abs(g[["bending_moment_a_pN_um", "bending_moment_b_pN_um"]].to_numpy(float))
        rows[fam] = {
            "n_elements": int(len(g)),
            "n_slack": int(slack.sum()),
            "n_taut": int(len(g) - slack.sum()) if fam not in BEAM_FAMILIES else int(len(g)),
            "max_force_pN": float(f.max()),
            "min_force_pN": float(f.min()),
            "mean_force_pN": float(f.mean()),
            "total_force_pN": float(f.sum()),
            "max_abs_bending_moment_pN_um": float(np.nanmax(m)) if np.isfinite(m).any() else float("nan"),
        }
    out = pd.DataFrame.from_dict(rows, orient="index")
    out.index.name = "family"
    return out


# ---------------------------------------------------------------------------- one record
def state_summary(model, state, load=None, shear_plane=None) -> dict:
    """Flat dict of the scalar results of one state (for a run's summary JSON/CSV row):
    nucleus strains, cell volume and height, max FA displacement, slack counts and force
    extremes per family, and the cytoplasm shear strain if `shear_plane` is given."""
    out = {k: v for k, v in nucleus_strains(model, state).items() if np.ndim(v) == 0}
    if shear_plane is not None:
        sh = cytoplasm_shear_strain(model, state, shear_plane)
        out.update({k: v for k, v in sh.items() if np.ndim(v) == 0})
    out["cell_volume_um3"] = cell_volume_um3(model, state)
    out["cell_height_um"] = cell_height_um(model, state)
    fa = fa_displacements_um(model, state)
    out["fa_max_displacement_um"] = float(fa.max()) if fa.size else float("nan")
    summ = filament_summary(filament_table(model, state, load))
    for fam, row in summ.iterrows():
        if fam not in BEAM_FAMILIES:
            out[f"{fam}_n_slack"] = int(row["n_slack"])
        out[f"{fam}_max_force_pN"] = float(row["max_force_pN"])
        out[f"{fam}_min_force_pN"] = float(row["min_force_pN"])
    return out
