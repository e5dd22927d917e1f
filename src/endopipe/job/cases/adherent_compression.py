"""The adherent (cap) cell compressed by a rigid plate (paper Section 2.3.1).

The base face is fixed to the substrate in all three directions; a frictionless rigid plate
comes down on the top to `compression` of the undeformed height.
"""
from __future__ import annotations

from endopipe.fem.contact import RigidPlane, plane_force
from endopipe.fem.steps import Dirichlet, LoadStep
from endopipe.job.cases.base import CaseOutcome, LoadCase, Recorder, at_rest, case_config, extent_um
from endopipe.job.cases.solving import run_prestress, solve


def run(model, cfg, options, on_increment, inputs):
    """Base fixed to the substrate, a rigid plate pressed on the top (paper 2.3.1)."""
    cc = case_config(cfg, "adherent", "compression")
    height = cfg["geometry"]["adherent"]["height_um"]
    base = model.face_nodes("base")
    supports = [Dirichlet(model.dofmap.translation_dofs(base).ravel())]
    outer = model.outer_nodes()
    rec = Recorder(at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)
    _, zmax = extent_um(pre.state, outer, 2)
    top = RigidPlane("top", outer, 2, -1, zmax, height * (1.0 - cc["compression"]))

    def measure(r, s, res):
        z = top.position(r["load_fraction"])
        return {"deformation": 1.0 - z / height, "plate_height_um": z, "force_pN": -plane_force(res, top)[2]}

    rec.measure = measure
    step = LoadStep("compression", dirichlet=supports, contacts=[top], n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    return CaseOutcome(rec.rows, res, pre, {"deformation_measure": "1 - plate height / undeformed height"})


CASE = LoadCase(
    name="compression",
    models=("adherent",),
    main_step="compression",
    run=run,
    runtime_min_at_paper_density={"adherent": 10.0},  # about 600 s (endopipe.config.job_estimates)
    schema_file="adherent_compression.schema.yaml",
)
