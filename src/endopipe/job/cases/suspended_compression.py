"""The suspended cell compressed between two rigid microplates (paper Section 2.2.1).

The plates move in symmetrically to `compression` of the diameter.  By default the cell adheres
to them (`cases.suspended.compression.plate_contact: bonded`, as to the pipettes in tension):
each plate ties the pole it touches in all three directions, so the centre node needs no support
and only the spin about the load axis is held, by the (R, 0, 0) node's y until the plates tie a
third node (`sphere_supports.bonded_plate_supports`).  The readings between frictionless plates:
only the in-plane modes need supports (centre (x, y), (R, 0, 0) (y): a determinate set, whose
reactions vanish at equilibrium); the tilts, free while the plates touch the poles only, are held
by a pin of the top pole in x and y (`pole_support: pinned`: its reaction is a couple that holds
the prestressed cell, taller along z than across, upright, and the nucleus's peak strain sits at
the centre node) or, with `free` (the paper's "fixed in its central node"), by a pseudo-viscous
force at the pole only, so that the cell may reorient: between frictionless plates it falls over
and rolls about 90 deg.  `plate_contact: held` keeps every node a plate has reached on it (the
paper's "vertical displacements were prescribed on both top and bottom sides to flatten the area
being in contact", Section 2.2.1); with a free pole the cell then still rolls about 55 deg, and
which nodes are held depends on the increments.
"""
from __future__ import annotations

from endopipe.fem.contact import RigidPlane, plane_force, plane_pulling_force_pN
from endopipe.fem.steps import LoadStep
from endopipe.job.cases.base import CaseOutcome, LoadCase, Quantity, Recorder, at_rest, case_config, extent_um
from endopipe.job.cases.solving import run_prestress, solve
from endopipe.job.cases.sphere_supports import bonded_plate_supports, sphere_supports, with_tilt_stabilization


def run(model, cfg, options, on_increment, inputs):
    """Compression between two rigid plates moving in symmetrically (paper 2.2.1); see the module docstring."""
    cc = case_config(cfg, "suspended", "compression")
    diameter = cfg["geometry"]["suspended"]["cell_diameter_um"]
    supports = sphere_supports(model)
    outer = model.outer_nodes()
    rec = Recorder(at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)
    zmin, zmax = extent_um(pre.state, outer, 2)
    half_gap_end = 0.5 * diameter * (1.0 - cc["compression"])
    mode = cc["plate_contact"]  # bonded (adhesive microplates), frictionless or held
    top = RigidPlane("top", outer, 2, -1, zmax, half_gap_end, mode)
    bottom = RigidPlane("bottom", outer, 2, +1, zmin, -half_gap_end, mode)

    def measure(r, s, res):
        gap = top.position(r["load_fraction"]) - bottom.position(r["load_fraction"])
        return {"deformation": 1.0 - gap / diameter, "plate_gap_um": gap,
                "force_pN": -plane_force(res, top)[2], "force_bottom_pN": plane_force(res, bottom)[2]}

    rec.measure = measure
    pinned = cc["pole_support"] == "pinned"
    if mode == "bonded":
        # each plate ties the pole it touches where the step starts: translations and tilts are
        # held; the spin about the load axis is held by a provisional support until the plates
        # tie a third node (`sphere_supports.bonded_plate_supports`)
        dirichlet, provisional = bonded_plate_supports(model, pin_pole=pinned)
        step_options = options
    else:
        dirichlet, provisional = sphere_supports(model, with_z=False, pin_pole=pinned), []
        step_options = options if pinned else with_tilt_stabilization(model, cfg, options)
    step = LoadStep("compression", dirichlet=dirichlet, contacts=[top, bottom], provisional_supports=provisional,
                    n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], step_options, rec, resume=pre)
    summary = {"deformation_measure": "1 - plate gap / undeformed diameter",
               "plate_pulling_force_pN": plane_pulling_force_pN(res, top)}
    if provisional:
        summary["spin_support_reaction_max_pN"] = max(p["reaction_max_pN"] for p in res.provisional_supports)
        summary["spin_support_held_passes"] = sum(p["held_passes"] for p in res.provisional_supports)
    return CaseOutcome(rec.rows, res, pre, summary)


CASE = LoadCase(
    name="compression",
    models=("suspended",),
    main_step="compression",
    run=run,
    # the slowest knockout at the paper's density, 2 cores one job each (no_MT: 3595 s, before
    # the bonded plates; endopipe.config.job_estimates)
    runtime_min_at_paper_density={"suspended": 60.0},
    quantities=(
        Quantity("plate_pulling_force_pN", "pN", "sum of the top plate's contact forces that pull the cell up"),
        Quantity("spin_support_reaction_max_pN", "pN",
                 "largest reaction of the provisional spin support (bonded plates) at a converged state"),
        Quantity("spin_support_held_passes", "1", "converged passes with the provisional spin support held"),
    ),
    schema_file="suspended_compression.schema.yaml",
)
