"""What the monolayer's load cases share: the substrate, the wall shear traction, the substrate
stretch, one solve of both, and the measures per cell and per junction.

Not a case module (it defines no CASE): `monolayer_shear`, `monolayer_biaxial`,
`monolayer_shear_stretch` and the single cell's `slab_wall_shear` are, each a `run` of
`run_shear_and_stretch` with its own loads.

Forces in pN, lengths in um, tractions in Pa (1 pN/um^2 = 1 Pa).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce
from endopipe.job.cases.base import CaseOutcome, LoadCase, Quantity, Recorder, at_rest, case_config
from endopipe.job.cases.biaxial import biaxial_substrate_displacements, substrate_force_pN
from endopipe.job.cases.faces import face_node_weights_um2
from endopipe.job.cases.measures import cytoplasm_shear_declared, cytoplasm_shear_quantities
from endopipe.job.cases.solving import run_prestress, solve

SUBSTRATE_READINGS = ("bonded", "fa_only")
#: A junction node counts as at a vertex (three-cell corner) or at the mid-edge when its position
#: along the edge (0 and 1 at the vertices) is within this distance of 0 or 1, or of 1/2.
VERTEX_BAND = 0.15


def substrate_supports(model, reading: str) -> tuple[list, np.ndarray, np.ndarray]:
    """(Dirichlet supports, the bottom nodes held in plane, every bottom node).

    bonded: every bottom node fixed (the flat cell's support, paper Section 2.4).  fa_only: the
    focal adhesions on the bottom fixed (their nodes, kept in every variant: no_CSK too); the
    rest of the bottom slides on the substrate without friction, held in z only (bilateral).
    The constraints' slave nodes are left to their masters (`CellModel.without_constraint_slaves`)."""
    bottom = model.face_nodes("bottom")
    if reading == "bonded":
        held = model.without_constraint_slaves(bottom)
        return [Dirichlet(model.dofmap.translation_dofs(held).ravel())], held, bottom
    if reading != "fa_only":
        raise ValueError(f"substrate: unknown reading {reading!r}; choose one of {', '.join(SUBSTRATE_READINGS)}")
    from endopipe.job import post

    fa = post.fa_nodes(model)
    fa_bottom = model.without_constraint_slaves(np.intersect1d(fa, bottom))
    if fa_bottom.size == 0:
        raise ValueError("substrate fa_only: no focal adhesion lies on the bottom face; choose substrate: bonded")
    sliding = model.without_constraint_slaves(np.setdiff1d(bottom, np.intersect1d(fa, bottom)))
    return ([Dirichlet(model.dofmap.translation_dofs(fa_bottom).ravel()), Dirichlet(3 * sliding + 2)],
            fa_bottom, bottom)


def apical_traction_forces(model, wall_shear_stress_Pa: float, axis: int = 0) -> tuple[np.ndarray, np.ndarray, float]:
    """(DOFs, nodal forces pN, apical area um^2) of a uniform wall shear stress along `axis` on
    the top face, over its actual (reference) area, the dome's curved top included: f_i =
    tau int N_i dA, so the forces add up to tau x area."""
    w = face_node_weights_um2(model, "top")
    nodes = np.unique(model.face_tris("top"))
    return 3 * nodes + axis, wall_shear_stress_Pa * w[nodes], float(w.sum())


def run_shear_and_stretch(model, cfg, options, on_increment, case: str, wall_shear_stress_Pa: float,
                          stretch_x: float, stretch_y: float) -> CaseOutcome:
    """Prestress with the substrate holding the bottoms, then one load step: the wall shear
    stress on every cell's apical face and the substrate stretched about the monolayer's centre
    (u = (stretch_x X, stretch_y Y, 0) at the bonded bottom nodes), ramped together.  The
    periodic cell's images follow the substrate, F = diag(1 + stretch_x, 1 + stretch_y, 1): the
    constraints' deformation gradient (tied) or the springs' seam offset (springs).  A single
    flat or dome cell (the case wall_shear) runs the same way, without the cell and junction
    tables."""
    cc = case_config(cfg, model.name, case)
    supports, held, bottom = substrate_supports(model, cc["substrate"])
    rec = Recorder(at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)
    x0_held = model.state0.x0_um[held]
    centre = np.zeros(2)  # the centre cell's centre
    dofs_t, forces_t, area = apical_traction_forces(model, wall_shear_stress_Pa)
    top = np.unique(model.face_tris("top"))
    thickness = float(cfg["geometry"]["flat"]["thickness_um"])
    stretch_only = wall_shear_stress_Pa == 0.0

    def measure(r, s, res):
        """Stretch alone: the substrate strain and the x force across x = 0 (as the flat biaxial);
        else the apical faces' mean x displacement over the thickness and the x force the
        substrate takes (the applied shear force at equilibrium)."""
        across = substrate_force_pN(res, held, x0_held, centre, 0)
        ux = s.u_um[top, 0] - pre.state.u_um[top, 0]
        if stretch_only:
            deformation, force = stretch_x * r["load_fraction"], across
        else:
            deformation, force = float(ux.mean() / thickness), -float(res.residual[3 * bottom].sum())
        return {"deformation": deformation, "force_pN": force, "substrate_force_x_pN": across,
                "wall_shear_stress_Pa": wall_shear_stress_Pa * r["load_fraction"]}

    rec.measure = measure
    u_end = biaxial_substrate_displacements(x0_held, centre, stretch_x, stretch_y)
    dirichlet = [Dirichlet(model.dofmap.translation_dofs(held).ravel(), u_end.ravel())] + supports[1:]
    forces = [NodalForce(dofs_t, forces_t)] if wall_shear_stress_Pa else []
    step = LoadStep(case, dirichlet=dirichlet, forces=forces, n_increments=int(cc["n_increments"]))
    if model.is_periodic and model.constraints is not None:
        step.deformation_gradient = np.diag([1.0 + stretch_x, 1.0 + stretch_y, 1.0])
    elif model.is_periodic:
        step.parameters = {"periodic_stretch_x": float(stretch_x), "periodic_stretch_y": float(stretch_y)}
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre,
                periodic=model.constraints)
    summary = {
        "deformation_measure": ("substrate strain stretch_x" if stretch_only else
                                "mean x displacement of the apical faces from the prestressed state / thickness"),
        "wall_shear_stress_Pa": float(wall_shear_stress_Pa), "stretch_x": float(stretch_x),
        "stretch_y": float(stretch_y), "apical_area_um2": area,
        "applied_shear_force_pN": float(forces_t.sum()),
        "substrate_shear_force_pN": float(res.residual[3 * bottom].sum()),
        "substrate_force_x_pN": substrate_force_pN(res, held, x0_held, centre, 0),
        "cells": model.n_cells,
    }
    outcome = CaseOutcome(rec.rows, res, pre, summary)
    if "cell_centres_um" in model.mesh:  # a monolayer
        outcome.tables["cells"] = cell_table(model, res)
        outcome.tables["junctions"] = junction_table(model, res)
    return outcome


# ---------------------------------------------------------------------------- per cell
def cell_table(model, result) -> pd.DataFrame:
    """One row per cell: centre, ring, nucleus eps1 / eps3 (peak and the volume-weighted 99th /
    1st percentiles), the cytoplasm's largest |gamma_xz|, the x force its bottom nodes carry (a
    node the cell shares with n - 1 neighbours, tied, counts 1/n) and the AF forces (mean and
    largest) at the end."""
    from endopipe.fem.strain import engineering_shear_strain, principal_log_strains
    from endopipe.job import post

    state = result.state
    from endopipe.frame.monolayer import ring_of

    centres = np.asarray(model.mesh["cell_centres_um"], float)
    ring = ring_of(model.mesh["lattice_axial"])
    nuc = post.element_set(model, "nucleus")
    eps = principal_log_strains(post.quadrature_F(nuc, state))
    cyto = post.element_set(model, "cytoplasm")
    gamma = np.abs(engineering_shear_strain(post.quadrature_F(cyto, state), 0, 2))
    bottom = model.face_nodes("bottom")
    share = _cell_node_shares(model)  # (n_cells, n_mesh_nodes): a shared node split between its cells
    r = np.asarray(result.residual, float)
    af = model.families.get("AF")
    af_force = af.outputs(state, result.load)["force_pN"] if af is not None else None
    rows = []
    for c in range(model.n_cells):
        en = model.element_cell["nucleus"] == c
        ec = model.element_cell["cytoplasm"] == c
        row = {"cell": c, "ring": int(ring[c]), "centre_x_um": centres[c, 0], "centre_y_um": centres[c, 1],
               "nucleus_max_eps1": float(eps[en][..., 2].max()), "nucleus_min_eps3": float(eps[en][..., 0].min()),
               "nucleus_eps1_p99": post.weighted_percentile(eps[en][..., 2], nuc.dV_um3[en], 99.0),
               "nucleus_eps3_p01": post.weighted_percentile(eps[en][..., 0], nuc.dV_um3[en], 1.0),
               "cytoplasm_max_shear_strain": float(gamma[ec].max()),
               "substrate_force_x_pN": float((share[c, bottom] * r[3 * bottom]).sum())}
        if af_force is not None:
            mine = af_force[model.element_cell["AF"] == c]
            row.update(AF_force_mean_pN=float(mine.mean()), AF_max_force_pN=float(mine.max()))
        rows.append(row)
    return pd.DataFrame(rows)


def _cell_node_shares(model) -> np.ndarray:
    """(n_cells, n_mesh_nodes): 1 / (the cells that have the node) for each cell that has it, so
    that a tied junction node's reaction is split equally between the cells sharing it."""
    tets = np.asarray(model.mesh["tets"], np.int64)
    pairs = np.unique(np.column_stack([np.repeat(np.asarray(model.mesh["tet_cell"], np.int64), tets.shape[1]),
                                       tets.ravel()]), axis=0)
    count = np.bincount(pairs[:, 1], minlength=model.n_mesh_nodes)
    share = np.zeros((model.n_cells, model.n_mesh_nodes))
    share[pairs[:, 0], pairs[:, 1]] = 1.0 / count[pairs[:, 1]]
    return share


# ---------------------------------------------------------------------------- junctions
def junction_forces_pN(model, result) -> np.ndarray:
    """(n_pairs, 3) force on cell a from cell b at each junction node pair.

    springs: the spring's force on a's node, K (u_b - u_a).  tied: at a node shared by a and b
    the force on a is a's internal nodal force there (what the node, i.e. b, must exert on a),
    and equally minus b's; their mean is taken, which also leaves out half of any external load
    on the node from each side.  The periodic cell is its own neighbour: b's force is the cell's
    at the image node (`junction_node_b`), which the constraints tie to node a.  A node on a
    vertex line belongs to two junctions of each of its cells: each gets the cell's force in
    proportion to its area share there."""
    spring = next((es for es in model.element_sets if es.name == "junction"), None)
    if spring is not None:
        return spring.forces_pN(result.state, result.load)
    node = np.asarray(model.mesh["junction_node_a"], np.int64)
    cells = np.asarray(model.mesh["junction_cells"], np.int64)[np.asarray(model.mesh["junction_edge"], np.int64)]
    w = np.asarray(model.mesh["junction_weight_um2"], float)
    node_b = np.asarray(model.mesh["junction_node_b"], np.int64)  # tied: node a, or (periodic) its image
    n = model.n_mesh_nodes
    key_a, key_b = cells[:, 0] * n + node, cells[:, 1] * n + node_b
    total_w = np.bincount(np.concatenate([key_a, key_b]), weights=np.concatenate([w, w]),
                          minlength=(model.n_cells + 1) * n)
    f = _cell_internal_forces(model, result)  # (n_cells, n, 3)
    f_a = f[cells[:, 0], node] * (w / total_w[key_a])[:, None]
    f_b = f[cells[:, 1], node_b] * (w / total_w[key_b])[:, None]
    return 0.5 * (f_a - f_b)


def _cell_internal_forces(model, result) -> np.ndarray:
    """(n_cells, n_mesh_nodes, 3) internal nodal forces of each cell's elements at `result`."""
    n = model.n_mesh_nodes
    out = np.zeros((model.n_cells, 3 * n))
    for es in model.element_sets:
        which = model.element_cell.get(es.name)
        if which is None:
            continue
        fe, _ = es.evaluate(result.state, result.load)
        which = np.asarray(which, np.int64)
        dofs = es.dofs
        keep = dofs < 3 * n  # translations of mesh nodes (MT rotations and inner nodes left out)
        rows = np.broadcast_to(which[:, None], dofs.shape)
        np.add.at(out, (rows[keep], dofs[keep]), fe[keep])
    return out.reshape(model.n_cells, n, 3)


def junction_table(model, result) -> pd.DataFrame:
    """One row per junction (shared edge): cells a and b, the normal traction (positive: the
    cells pull on each other) and the shear traction, mean (force over area) and peak (over the
    nodes; traction = nodal force / the node's area share), the total force across the edge, and
    the mean |traction| at the vertices (positions within VERTEX_BAND of the ends) and at the
    mid-edge (within VERTEX_BAND of 1/2).  Nodes on the substrate are left out of a tied
    junction's tractions: the substrate's reaction there cannot be told from the neighbour's."""
    edge = np.asarray(model.mesh["junction_edge"], np.int64)
    w = np.asarray(model.mesh["junction_weight_um2"], float)
    nrm = np.asarray(model.mesh["junction_normal"], float)
    pos = np.asarray(model.mesh["junction_position"], float)
    a = np.asarray(model.mesh["junction_node_a"], np.int64)
    f = junction_forces_pN(model, result)
    on_substrate = np.isin(a, model.face_nodes("bottom"))
    use = ~on_substrate if str(model.mesh.get("junction_reading", "")) == "tied" else np.ones(len(a), bool)
    # the force b exerts on a, along the normal from a to b: positive = b pulls a (tension)
    fn = np.einsum("ni,ni->n", f, nrm)
    ft = f - fn[:, None] * nrm
    t_n, t_t = fn / w, np.linalg.norm(ft, axis=1) / w
    t_abs = np.linalg.norm(f, axis=1) / w
    rows = []
    cells = np.asarray(model.mesh["junction_cells"], np.int64)
    for e, (ca, cb) in enumerate(cells):
        m = (edge == e) & use
        vertex = m & ((pos <= VERTEX_BAND) | (pos >= 1.0 - VERTEX_BAND))
        mid = m & (np.abs(pos - 0.5) <= VERTEX_BAND)
        area = float(w[m].sum())
        total = f[m].sum(axis=0)
        rows.append({
            "edge": e, "cell_a": int(ca), "cell_b": int(cb), "side_a": int(model.mesh["junction_side"][e]),
            "centre_cell_edge": bool(ca == 0 or cb == 0), "area_um2": area,
            "normal_traction_mean_Pa": float(fn[m].sum() / area), "normal_traction_peak_Pa": float(np.abs(t_n[m]).max()),
            "shear_traction_mean_Pa": float(np.linalg.norm(ft[m].sum(axis=0)) / area),
            "shear_traction_peak_Pa": float(t_t[m].max()),
            "normal_force_pN": float(total @ nrm[m][0]), "force_magnitude_pN": float(np.linalg.norm(total)),
            "vertex_traction_mean_Pa": float(np.average(t_abs[vertex], weights=w[vertex])),
            "midedge_traction_mean_Pa": float(np.average(t_abs[mid], weights=w[mid])),
        })
    return pd.DataFrame(rows)


def junction_quantities(q, model, cfg, outcome, last):
    """The junction table's extremes and the vertex / mid-edge ratio into the quantities."""
    table = outcome.tables["junctions"]
    if len(table):
        q.put("junction_normal_traction_peak_Pa", table["normal_traction_peak_Pa"].max(), "Pa")
        q.put("junction_shear_traction_peak_Pa", table["shear_traction_peak_Pa"].max(), "Pa")
        q.put("junction_force_max_pN", table["force_magnitude_pN"].max(), "pN")
        ratio = table["vertex_traction_mean_Pa"] / table["midedge_traction_mean_Pa"]
        q.put("junction_vertex_to_midedge_traction_ratio", float(np.median(ratio)), "1")
        centre = table[table["centre_cell_edge"]]  # the periodic cell's three: all of them
        q.put("centre_cell_junction_normal_traction_peak_Pa", centre["normal_traction_peak_Pa"].max(), "Pa")
        q.put("centre_cell_junction_shear_traction_peak_Pa", centre["shear_traction_peak_Pa"].max(), "Pa")
    cells = outcome.tables["cells"]
    centre = cells[cells["cell"] == 0].iloc[0]
    for key in ("nucleus_max_eps1", "nucleus_min_eps3", "nucleus_eps1_p99", "nucleus_eps3_p01",
                "cytoplasm_max_shear_strain", "substrate_force_x_pN"):
        q.put(f"centre_cell_{key}", centre[key], "pN" if key.endswith("_pN") else "1")


SINGLE_CELL_QUANTITIES = (
    Quantity("wall_shear_stress_Pa", "Pa", "wall shear stress on the apical faces"),
    Quantity("stretch_x", "1", "engineering strain of the substrate in x"),
    Quantity("stretch_y", "1", "engineering strain of the substrate in y"),
    Quantity("apical_area_um2", "um^2", "area of every cell's undeformed apical (top) face"),
    Quantity("applied_shear_force_pN", "pN", "the wall shear stress times the apical area"),
    Quantity("substrate_shear_force_pN", "pN", "x force of the substrate on every bottom node"),
    Quantity("substrate_force_x_pN", "pN", "x force the substrate transmits across x = 0"),
    Quantity("cells", "1", "cells of the model"),
)
MONOLAYER_QUANTITIES = (
    *SINGLE_CELL_QUANTITIES,
    Quantity("junction_normal_traction_peak_Pa", "Pa", "largest |normal traction| at a junction node"),
    Quantity("junction_shear_traction_peak_Pa", "Pa", "largest shear traction at a junction node"),
    Quantity("junction_force_max_pN", "pN", "largest force across one junction (edge)"),
    Quantity("junction_vertex_to_midedge_traction_ratio", "1",
             "median over the junctions of the mean |traction| at the vertices over that at the mid-edge"),
    *(Quantity(f"centre_cell_{k}", "1", f"the centre cell's {k}") for k in
      ("nucleus_max_eps1", "nucleus_min_eps3", "nucleus_eps1_p99", "nucleus_eps3_p01", "cytoplasm_max_shear_strain")),
    Quantity("centre_cell_substrate_force_x_pN", "pN", "x force the centre cell's bottom nodes carry"),
    Quantity("centre_cell_junction_normal_traction_peak_Pa", "Pa",
             "largest |normal traction| at a node of the centre cell's junctions"),
    Quantity("centre_cell_junction_shear_traction_peak_Pa", "Pa",
             "largest shear traction at a node of the centre cell's junctions"),
)


def monolayer_case(name: str, loads) -> LoadCase:
    """The `LoadCase` of the monolayer's case `name`: `loads(case config)` gives its (wall shear
    stress Pa, stretch_x, stretch_y); its quantities are the cytoplasm's shear strain and the
    monolayer's (`MONOLAYER_QUANTITIES`); its fragment is monolayer_<name>.schema.yaml."""

    def run(model, cfg, options, on_increment, inputs):
        tau, sx, sy = loads(case_config(cfg, model.name, name))
        return run_shear_and_stretch(model, cfg, options, on_increment, name, float(tau), float(sx), float(sy))

    def add_quantities(q, model, cfg: dict, outcome, last):
        cytoplasm_shear_quantities(q, model, outcome.result.state)
        junction_quantities(q, model, cfg, outcome, last)

    # the 7-cell hybrid shear on one core: 22.5 min at the paper's density, 5.4 min at size factor
    # 1.5, 107 s at 2 (benchmarks/RESULTS.md, section 17); 60 min, scaled by size_factor^-3.5 and
    # doubled, stays above each
    return LoadCase(name=name, models=("monolayer",), main_step=name, run=run,
                    runtime_min_at_paper_density={"monolayer": 60.0},
                    quantities=(*MONOLAYER_QUANTITIES, *cytoplasm_shear_declared()), add_quantities=add_quantities,
                    schema_file=f"monolayer_{name}.schema.yaml")
