"""The suspended cell stretched between two bonded micropipettes (paper Section 2.2.2).

The bond step presses the cell by `bond_compression` of the diameter between bonded faces, with
the prestress's determinate support set in plane and the pseudo-viscous force on the top pole
(`sphere_supports.with_tilt_stabilization`); bonded pipettes then hold the cell, so pull-back
and stretch have no supports.  L0 is the pipette gap at zero force, interpolated in the
pull-back; the stretch elongates L0 by `elongation`.  The paper's secant modulus is sigma / eps
with sigma = f / (pi R^2) at the last step (SPEC: tension).
"""
from __future__ import annotations

import numpy as np

from endopipe.fem.contact import RigidPlane, plane_force
from endopipe.fem.steps import LoadStep
from endopipe.job import post
from endopipe.job.cases.base import CaseOutcome, LoadCase, Quantity, Recorder, case_config, extent_um
from endopipe.job.cases.solving import run_prestress, solve
from endopipe.job.cases.sphere_supports import sphere_supports, with_tilt_stabilization


def run(model, cfg, options, on_increment, inputs):
    """Pipette protocol (paper 2.2.2): bond by pressing ~20%, pull back to zero force (L0), stretch 50% of L0."""
    cc = case_config(cfg, "suspended", "tension")
    diameter = cfg["geometry"]["suspended"]["cell_diameter_um"]
    supports = sphere_supports(model)
    outer = model.outer_nodes()
    rec = Recorder(lambda r, s, res: {"deformation": np.nan, "force_pN": 0.0, "plate_gap_um": np.nan}, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)
    zmin, zmax = extent_um(pre.state, outer, 2)
    press_half = 0.5 * diameter * (1.0 - cc["bond_compression"])
    planes = {}

    def pipettes(half_from, half_to):
        """The two bonded pipette faces at z = +-half, moving from half_from to half_to."""
        t = RigidPlane("top", outer, 2, -1, half_from, half_to, "bonded")
        b = RigidPlane("bottom", outer, 2, +1, -half_from, -half_to, "bonded")
        planes["top"], planes["bottom"] = t, b
        return [t, b]

    def measure(r, s, res):
        t = planes["top"]
        gap = 2.0 * t.position(r["load_fraction"])
        return {"plate_gap_um": gap, "force_pN": plane_force(res, t)[2], "deformation": np.nan}

    rec.measure = measure
    options = with_tilt_stabilization(model, cfg, options)
    press = LoadStep("bond", dirichlet=sphere_supports(model, with_z=False),
                     contacts=[RigidPlane("top", outer, 2, -1, zmax, press_half, "bonded"),
                               RigidPlane("bottom", outer, 2, +1, zmin, -press_half, "bonded")],
                     n_increments=int(cc["bond_increments"]))
    planes["top"] = press.contacts[0]
    res = solve(model.element_sets, model.dofmap, model.state0, [press], options, rec, resume=pre)
    supports = []  # bonded to both pipettes, the cell needs no support: one would only over-constrain it
    # pull back until the pipette force changes sign (bonded: the force turns tensile)
    half = press_half
    l0 = None
    for _attempt in range(int(cc["max_pullback_steps"])):
        new_half = half + 0.5 * diameter * cc["pullback_step"]
        step = LoadStep("pull_back", dirichlet=supports, contacts=pipettes(half, new_half),
                        n_increments=int(cc["pullback_increments"]))
        res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=res)
        half = new_half
        rows = [r for r in rec.rows if r["step"] in ("bond", "pull_back")]
        forces = np.array([r["force_pN"] for r in rows])
        gaps = np.array([r["plate_gap_um"] for r in rows])
        cross = np.flatnonzero((forces[:-1] < 0) & (forces[1:] >= 0))
        if cross.size:
            i = cross[-1]
            l0 = float(gaps[i] + (gaps[i + 1] - gaps[i]) * (-forces[i]) / (forces[i + 1] - forces[i]))
            break
    if l0 is None:
        raise RuntimeError(f"suspended/tension: the pipette force did not become tensile within "
                           f"{cc['max_pullback_steps']} pull-back steps of {cc['pullback_step']:g} D; "
                           "increase cases.suspended.tension.max_pullback_steps")
    stretch_half = 0.5 * l0 * (1.0 + cc["elongation"])
    step = LoadStep("stretch", dirichlet=supports, contacts=pipettes(half, stretch_half),
                    n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=res)
    for r in rec.rows:
        if np.isfinite(r.get("plate_gap_um", np.nan)):
            r["deformation"] = r["plate_gap_um"] / l0 - 1.0
    return CaseOutcome(rec.rows, res, pre, {"reference_length_L0_um": l0,
                                            "deformation_measure": "pipette gap / L0 - 1 (L0: gap at zero force)"})


def add_quantities(q, model, cfg: dict, outcome, last):
    """The paper's secant modulus sigma / eps, sigma = f / a with a = pi R^2 (SPEC: tension)."""
    l0 = outcome.summary["reference_length_L0_um"]
    radius = 0.5 * cfg["geometry"]["suspended"]["cell_diameter_um"]
    area = np.pi * radius**2
    strain = float(last["deformation"])
    q.put("reference_area_um2", area, "um^2", "largest undeformed cross-section pi R^2")
    q.put("meshed_cross_section_area_um2", post.cross_section_area_um2(model, axis=2), "um^2",
          "the meshed cell's undeformed section normal to the pull axis through the centre (the paper's a)")
    q.put("secant_modulus", last["force_pN"] / area / strain, "Pa", "sigma / eps with sigma = f / a at the last step")
    q.put("reference_length_L0_um", l0, "um")


CASE = LoadCase(
    name="tension",
    models=("suspended",),
    main_step="stretch",
    run=run,
    runtime_min_at_paper_density={"suspended": 19.5},  # no_MT 1164 s (endopipe.config.job_estimates)
    quantities=(
        Quantity("reference_length_L0_um", "um", "pipette gap at zero force after the pull-back"),
        Quantity("reference_area_um2", "um^2", "largest undeformed cross-section pi R^2"),
        Quantity("meshed_cross_section_area_um2", "um^2", "the meshed cell's undeformed section through the centre"),
        Quantity("secant_modulus", "Pa", "sigma / eps with sigma = f / a at the last step"),
    ),
    add_quantities=add_quantities,
    schema_file="suspended_tension.schema.yaml",
)
