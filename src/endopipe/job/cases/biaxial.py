"""The flat and dome cells on a substrate stretched in plane (the paper's discussion: "biaxial
tension (in circumferential and axial directions) should be preferred in the future").

The bottom face is bonded (fixed) through the prestress, as in shear; then it follows a
substrate that stretches about the bottom face's centre.  The force is the x force the substrate
transmits across its mid-line (`substrate_force_pN`).
"""
from __future__ import annotations

import numpy as np

from endopipe.fem.steps import Dirichlet, LoadStep
from endopipe.job.cases.base import CaseOutcome, LoadCase, Quantity, Recorder, at_rest, case_config
from endopipe.job.cases.faces import face_node_weights_um2
from endopipe.job.cases.measures import cytoplasm_shear_declared, cytoplasm_shear_quantities
from endopipe.job.cases.solving import run_prestress, solve


def bottom_face_centre_um(model) -> np.ndarray:
    """(Xc, Yc) of the reference bottom face: its area centroid (int x dA / A)."""
    w = face_node_weights_um2(model, "bottom")
    x0 = model.state0.x0_um
    return (w[:, None] * x0[:, :2]).sum(axis=0) / w.sum()


def face_cut_length_um(model, face: str, axis: int, level_um: float) -> float:
    """Length (um) of the cut of the reference face `face` by the plane x[axis] = level_um.

    Each facet (tri3, or each tri6 split into its four corner/mid-edge triangles) that the plane
    crosses gives one chord; a corner on the plane counts as above it, so a facet edge lying in
    the plane is counted once (by the facet below it).  The chords of a planar face add up to the
    length of its cut (for the flat hexagon of edge L: L sqrt(3) across x = 0, 2 L across y = 0).
    """
    x = np.asarray(model.state0.x0_um)
    tris = np.asarray(model.face_tris(face))
    if tris.shape[1] == 6:  # vertices 0-2, mid-edge nodes 3:(0,1) 4:(1,2) 5:(2,0)
        tris = tris[:, [0, 3, 5, 3, 1, 4, 5, 4, 2, 3, 4, 5]].reshape(-1, 3)
    d = x[tris, axis] - level_um
    low = d < 0.0
    cut = low.any(axis=1) & ~low.all(axis=1)
    total = 0.0
    for tri, dist, below in zip(tris[cut], d[cut], low[cut]):
        points = []
        for i, j in ((0, 1), (1, 2), (2, 0)):
            if below[i] != below[j]:
                s = dist[i] / (dist[i] - dist[j])
                points.append(x[tri[i]] + s * (x[tri[j]] - x[tri[i]]))
        total += float(np.linalg.norm(points[0] - points[1]))
    return total


def _side_weights(coord: np.ndarray, centre: float) -> np.ndarray:
    """1 for nodes on the side coord > centre, 1/2 on the cut line itself, 0 on the other side."""
    scale = max(float(np.abs(coord - centre).max()), 1.0)
    on_line = np.abs(coord - centre) <= 1e-9 * scale
    return np.where(on_line, 0.5, (coord > centre).astype(float))


def substrate_force_pN(res, bottom: np.ndarray, x0_bottom: np.ndarray, centre: np.ndarray, axis: int) -> float:
    """The in-plane force the substrate transmits across its mid-line x[axis] = centre[axis]
    (pN): the sum of the bottom nodes' reactions along `axis` on the side x[axis] > centre
    (nodes on the line count half; positive = the cell pulls the substrate together, tension)."""
    w = _side_weights(x0_bottom[:, axis], centre[axis])
    return float((w * res.residual[3 * bottom + axis]).sum())


def biaxial_substrate_displacements(x0_bottom: np.ndarray, centre: np.ndarray, stretch_x: float,
                                    stretch_y: float) -> np.ndarray:
    """(n, 3) displacement of the bottom nodes on a substrate stretched in plane about `centre`:
    u_x = stretch_x (X - Xc), u_y = stretch_y (Y - Yc), u_z = 0."""
    u = np.zeros((len(x0_bottom), 3))
    u[:, 0] = stretch_x * (x0_bottom[:, 0] - centre[0])
    u[:, 1] = stretch_y * (x0_bottom[:, 1] - centre[1])
    return u


def run(model, cfg, options, on_increment, inputs):
    """Flat/dome on a substrate stretched in plane (the paper's discussion: "biaxial tension (in
    circumferential and axial directions) should be preferred in the future, corresponding to the
    real load of the endothelial cells in the arterial wall").

    The bottom face is bonded (fixed) through the prestress, as in shear; then it stays bonded to
    a substrate that stretches about the bottom face's centre (Xc, Yc): every bottom node goes to
    u = (stretch_x (X - Xc), stretch_y (Y - Yc), 0) (X, Y undeformed), ramped over
    `n_increments`; the top face is free.  Force: the x force the substrate transmits across
    x = Xc (`substrate_force_pN`); deformation: stretch_x times the load fraction.
    """
    cc = case_config(cfg, model.name, "biaxial")
    sx, sy = float(cc["stretch_x"]), float(cc["stretch_y"])
    bottom = model.face_nodes("bottom")
    x0_bottom = model.state0.x0_um[bottom]
    centre = bottom_face_centre_um(model)
    dofs = model.dofmap.translation_dofs(bottom).ravel()
    supports = [Dirichlet(dofs)]
    rec = Recorder(at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)
    width_x = face_cut_length_um(model, "bottom", 0, centre[0])  # the cut x = Xc, along y
    width_y = face_cut_length_um(model, "bottom", 1, centre[1])  # the cut y = Yc, along x

    def measure(r, s, res):
        fx = substrate_force_pN(res, bottom, x0_bottom, centre, 0)
        fy = substrate_force_pN(res, bottom, x0_bottom, centre, 1)
        return {"deformation": sx * r["load_fraction"], "stretch_y": sy * r["load_fraction"],
                "force_pN": fx, "force_y_pN": fy}

    rec.measure = measure
    u_end = biaxial_substrate_displacements(x0_bottom, centre, sx, sy)
    step = LoadStep("biaxial", dirichlet=[Dirichlet(dofs, u_end.ravel())], n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    fx = substrate_force_pN(res, bottom, x0_bottom, centre, 0)
    fy = substrate_force_pN(res, bottom, x0_bottom, centre, 1)
    summary = {"deformation_measure": "substrate strain stretch_x (u_x = stretch_x (X - Xc) at the bottom face)",
               "substrate_force_x_pN": fx, "substrate_force_y_pN": fy,
               "substrate_cut_length_x_um": width_x, "substrate_cut_length_y_um": width_y,
               "substrate_traction_x_pN_per_um": fx / width_x, "substrate_traction_y_pN_per_um": fy / width_y,
               "stretch_x": sx, "stretch_y": sy,
               # what the bonded substrate already carries of the AF/AB prestress before the stretch
               "prestress_substrate_force_x_pN": substrate_force_pN(pre, bottom, x0_bottom, centre, 0),
               "prestress_substrate_force_y_pN": substrate_force_pN(pre, bottom, x0_bottom, centre, 1)}
    return CaseOutcome(rec.rows, res, pre, summary)


def add_quantities(q, model, cfg: dict, outcome, last):
    """The cytoplasm's shear strains in x-z and y-z."""
    cytoplasm_shear_quantities(q, model, outcome.result.state)
    cytoplasm_shear_quantities(q, model, outcome.result.state, plane=(1, 2), suffix="_yz")


CASE = LoadCase(
    name="biaxial",
    models=("flat", "dome"),
    main_step="biaxial",
    run=run,
    # measured at the paper's density (7%, shared cores): flat hybrid 148 s and no_IF 150 s, dome
    # hybrid 293 s and no_IF 289 s
    runtime_min_at_paper_density={"flat": 2.5, "dome": 5.0},
    quantities=(
        Quantity("substrate_force_x_pN", "pN", "x force the substrate transmits across x = Xc"),
        Quantity("substrate_force_y_pN", "pN", "y force the substrate transmits across y = Yc"),
        Quantity("substrate_cut_length_x_um", "um", "length of the bottom face's cut x = Xc"),
        Quantity("substrate_cut_length_y_um", "um", "length of the bottom face's cut y = Yc"),
        Quantity("substrate_traction_x_pN_per_um", "pN/um", "substrate_force_x_pN over its cut length"),
        Quantity("substrate_traction_y_pN_per_um", "pN/um", "substrate_force_y_pN over its cut length"),
        Quantity("stretch_x", "1", "engineering strain of the substrate in x"),
        Quantity("stretch_y", "1", "engineering strain of the substrate in y"),
        Quantity("prestress_substrate_force_x_pN", "pN", "what the bonded substrate carries in x after the prestress"),
        Quantity("prestress_substrate_force_y_pN", "pN", "what the bonded substrate carries in y after the prestress"),
        *cytoplasm_shear_declared(),
        *cytoplasm_shear_declared("_yz", "y-z"),
    ),
    add_quantities=add_quantities,
    schema_file="biaxial.schema.yaml",
)
