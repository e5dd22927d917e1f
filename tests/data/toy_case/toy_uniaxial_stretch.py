"""A toy load case, registered only by tests/test_case_modules.py (through the environment
variable ENDOPIPE_CASE_MODULES): the flat slab stretched through its thickness, its bottom face
bonded and its top face lifted in z by `stretch` of the thickness (x and y free).

It proves that a case needs nothing outside its own module, its schema fragment beside it, and
its registration.
"""
from __future__ import annotations


from endopipe.fem.steps import Dirichlet, LoadStep
from endopipe.job.cases import CaseOutcome, LoadCase, Quantity
from endopipe.job.cases.base import Recorder, at_rest, case_config
from endopipe.job.cases.solving import run_prestress, solve


def run(model, cfg, options, on_increment, inputs):
    cc = case_config(cfg, model.name, "uniaxial_stretch")
    thickness_um = cfg["geometry"]["flat"]["thickness_um"]
    bottom, top = model.face_nodes("bottom"), model.face_nodes("top")
    bonded = Dirichlet(model.dofmap.translation_dofs(bottom).ravel())
    top_z, bottom_z = 3 * top + 2, 3 * bottom + 2
    rec = Recorder(at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, [bonded], options, rec)

    def measure(r, s, res):
        return {"deformation": cc["stretch"] * r["load_fraction"], "force_pN": float(res.residual[top_z].sum())}

    rec.measure = measure
    lift = Dirichlet(top_z, cc["stretch"] * thickness_um, from_step_start=True)
    step = LoadStep("uniaxial_stretch", dirichlet=[bonded, lift], n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    summary = {"deformation_measure": "top-face lift / undeformed thickness",
               "top_force_z_pN": float(res.residual[top_z].sum()),
               "bottom_force_z_pN": float(res.residual[bottom_z].sum())}
    return CaseOutcome(rec.rows, res, pre, summary)


CASE = LoadCase(
    name="uniaxial_stretch",
    models=("flat",),
    main_step="uniaxial_stretch",
    run=run,
    runtime_min_at_paper_density={"flat": 2.0},
    quantities=(Quantity("top_force_z_pN", "pN", "z force that lifts the top face"),
                Quantity("bottom_force_z_pN", "pN", "z force on the bonded bottom face")),
    schema_file="toy_uniaxial_stretch.schema.yaml",
)
