"""The flat and dome cells sheared (paper Sections 2.4.1, 3.5).

Bottom face fixed.  Flat: the top face displaced in x by `top_displacement_fraction` of the
thickness (`cases.flat.shear.top_face` says from which state), then the reactions of exactly the
prescribed DOFs applied as forces and the two states compared.  Dome: the flat model's hybrid
shear force (the run input `shear_reference`) as a uniform traction on the top face.
"""
from __future__ import annotations

import numpy as np

from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce
from endopipe.job.cases.base import CaseOutcome, LoadCase, Quantity, Recorder, RunInput, at_rest, case_config
from endopipe.job.cases.faces import top_face_area_um2, top_face_traction_forces
from endopipe.job.cases.measures import cytoplasm_shear_declared, cytoplasm_shear_quantities
from endopipe.job.cases.solving import run_prestress, solve


def _top_face_shear_displacement(top, reading: str, shear_um: float) -> tuple[Dirichlet, np.ndarray]:
    """The flat shear's prescribed top-face displacements and their DOFs (paper 2.4.1), for a
    step that starts from the prestressed state.

    x_increment: u_x moves by the shear from there, y and z free.  rigid_increment: u moves by
    (shear, 0, 0) from there, all three prescribed.  x_total: u_x = shear from the undeformed
    mesh, y and z free (this also undoes the prestress's contraction of the face in x).
    """
    if reading == "x_increment":
        return Dirichlet(3 * top, shear_um, from_step_start=True), 3 * top
    if reading == "rigid_increment":
        dofs = (3 * top[:, None] + np.arange(3)).ravel()
        return Dirichlet(dofs, np.tile([shear_um, 0.0, 0.0], top.size), from_step_start=True), dofs
    if reading == "x_total":
        return Dirichlet(3 * top, np.full(top.size, shear_um)), 3 * top
    raise ValueError(f"cases.flat.shear.top_face: unknown reading {reading!r}; "
                     "choose x_increment, rigid_increment or x_total")


def run(model, cfg, options, on_increment, inputs):
    """Flat: top face displaced in x by a fraction of the height, then the reactions as forces.
    Dome: the flat model's shear force as a uniform traction on the top face (paper 2.4.1, 3.5).

    Flat: the top face moved as `cases.flat.shear.top_face` says (`_top_face_shear_displacement`);
    the force-controlled rerun applies the reactions of exactly the prescribed DOFs."""
    cc = case_config(cfg, model.name, "shear")
    t = cfg["geometry"]["flat"]["thickness_um"]
    bottom = model.face_nodes("bottom")
    top = model.face_nodes("top")
    supports = [Dirichlet(model.dofmap.translation_dofs(bottom).ravel())]
    rec = Recorder(at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)

    def shear_measure(r, s, res):
        # x force carried through the top face: f_int = reaction + applied force there
        ux = s.u_um[top, 0] - pre.state.u_um[top, 0]
        return {"deformation": float(ux.mean() / t), "top_ux_mean_um": float(ux.mean()),
                "force_pN": float((res.residual[3 * top] + res.f_ext[3 * top]).sum())}

    summary = {"deformation_measure": "mean x displacement of the top face from the prestressed state / undeformed thickness"}
    if model.name == "flat":
        rec.measure = shear_measure
        disp, top_dofs = _top_face_shear_displacement(top, cc["top_face"], cc["top_displacement_fraction"] * t)
        step = LoadStep("shear", dirichlet=supports + [disp], n_increments=int(cc["n_increments"]))
        res_d = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
        f_total = float(res_d.residual[3 * top].sum())
        summary.update(shear_force_pN=f_total)
        # the same load as forces: the prescribed DOFs' reactions applied as nodal forces
        rec_f = Recorder(shear_measure, None)
        step_f = LoadStep("shear_force", dirichlet=supports, forces=[NodalForce(top_dofs, res_d.residual[top_dofs])],
                          n_increments=int(cc["n_increments"]))
        res_f = solve(model.element_sets, model.dofmap, model.state0, [step_f], options, rec_f, resume=pre)
        # compared on the cell (mesh nodes); the MT network nodes lag by the stabilisation
        mesh = slice(0, model.n_mesh_nodes)
        du = res_f.state.u_um[mesh] - res_d.state.u_um[mesh]
        summary["force_control_max_displacement_difference_um"] = float(np.abs(du).max())
        summary["force_control_relative_difference"] = float(np.abs(du).max() / np.abs(res_d.state.u_um[mesh]).max())
        return CaseOutcome(rec.rows, res_d, pre, summary)
    shear_total_force_pN = inputs["shear_reference"]  # the flat model's force (run_inputs)
    dofs, forces = top_face_traction_forces(model, shear_total_force_pN, axis=0)
    rec.measure = shear_measure
    step = LoadStep("shear", dirichlet=supports, forces=[NodalForce(dofs, forces)], n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    summary.update(shear_force_pN=float(shear_total_force_pN))
    return CaseOutcome(rec.rows, res, pre, summary)


def add_quantities(q, model, cfg: dict, outcome, last):
    """The cytoplasm's shear strain in the load plane x-z, and the shear stress over the top face."""
    cytoplasm_shear_quantities(q, model, outcome.result.state)
    area = top_face_area_um2(model)
    q.put("top_area_um2", area, "um^2")
    q.put("shear_stress", q["shear_force_pN"]["value"] / area if "shear_force_pN" in q else np.nan, "Pa")


CASE = LoadCase(
    name="shear",
    models=("flat", "dome"),
    main_step="shear",
    run=run,
    # flat 311 s, dome 270 s (endopipe.config.job_estimates)
    runtime_min_at_paper_density={"flat": 5.5, "dome": 4.5},
    # the dome takes the flat model's hybrid shear force as a uniform traction on its top face (2.4.1)
    inputs={"dome": (RunInput("shear_reference", ("flat", "shear", "hybrid"), "shear_force_pN",
                              "the flat model's shear force to apply"),)},
    quantities=(
        Quantity("shear_force_pN", "pN", "x force through the top face at the end of the shear"),
        Quantity("force_control_max_displacement_difference_um", "um",
                 "largest difference of the force-controlled rerun's mesh displacements from the prescribed ones"),
        Quantity("force_control_relative_difference", "1", "that difference over the largest displacement"),
        Quantity("top_area_um2", "um^2", "area of the undeformed top face"),
        Quantity("shear_stress", "Pa", "shear force over the top face's area"),
        *cytoplasm_shear_declared(),
    ),
    add_quantities=add_quantities,
    schema_file="slab_shear.schema.yaml",
)
