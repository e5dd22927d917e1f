"""The flat cell compressed in its thickness (paper Section 2.4.1; SPEC load case 4).

`cases.flat.compression.plates`: with `bonded_bottom` (default) the bottom face is fixed (as in
shear) and the top plate holds the top face in z from the start; with `sliding` both faces are
held in z only and the in-plane rigid modes by a determinate set; with `contact` a determinate
set on the bottom (prestress of the free slab), then contact plates take over z and only the
in-plane modes stay supported.  `compression_from_biaxial` reads the biaxial case's stretch of
the same model (`incompressible_thickness_strain`).
"""
from __future__ import annotations

import numpy as np

from endopipe.fem.contact import RigidPlane, plane_force
from endopipe.fem.steps import Dirichlet, LoadStep
from endopipe.job.cases.base import (CaseOutcome, LoadCase, Quantity, Recorder, at_rest, case_config, extent_um,
                                     nearest_node, node_dofs)
from endopipe.job.cases.solving import run_prestress, solve


def slab_in_plane_supports(model, with_z: bool):
    x0 = model.state0.x0_um[: model.n_mesh_nodes]
    edge = np.linalg.norm(x0[:, :2], axis=1).max()
    a = nearest_node(x0, [0, 0, 0])
    b = nearest_node(x0, [edge, 0, 0])
    c = nearest_node(x0, [edge * np.cos(2 * np.pi / 3), edge * np.sin(2 * np.pi / 3), 0])
    if with_z:
        return [Dirichlet(node_dofs(a, (0, 1, 2))), Dirichlet(node_dofs(b, (1, 2))), Dirichlet(node_dofs(c, (2,)))]
    return [Dirichlet(node_dofs(a, (0, 1))), Dirichlet(node_dofs(b, (1,)))]


def incompressible_thickness_strain(stretch_x: float, stretch_y: float) -> float:
    """The compression 1 - lambda_z of an incompressible solid stretched in plane by stretch_x and
    stretch_y: lambda_z = 1 / (lambda_x lambda_y), lambda = 1 + stretch (7% equibiaxial -> 12.66%)."""
    return 1.0 - 1.0 / ((1.0 + stretch_x) * (1.0 + stretch_y))


def run(model, cfg, options, on_increment, inputs):
    """Flat: top and bottom compressed symmetrically (paper 2.4.1; SPEC load case 4).

    `cases.flat.compression.plates` -- prescribed face displacements, the paper's method, in
    two readings: `bonded_bottom` (default), the bottom bonded to the substrate as in shear;
    `sliding`, both faces free in x and y.  In both the plates rest on the faces from the start
    (prestress included) and may pull on them (the pulling force is reported).  `contact`: the
    free slab is prestressed alone (it wrinkles under the AF prestrain), then two plates come
    in by unilateral frictionless contact.

    `compression_from_biaxial: true` compresses to the thickness strain the biaxial case's
    in-plane stretch gives an incompressible solid (`incompressible_thickness_strain`), the
    paper's "compression (in radial direction) represents an approximate equivalent of biaxial
    tension", instead of `compression`.
    """
    cc = case_config(cfg, model.name, "compression")
    if cc.get("compression_from_biaxial"):
        biaxial = case_config(cfg, model.name, "biaxial")
        cc = {**cc, "compression": incompressible_thickness_strain(biaxial["stretch_x"], biaxial["stretch_y"])}
    t = cfg["geometry"]["flat"]["thickness_um"]
    if cc["plates"] != "contact":
        return _slab_compression_prescribed(model, cfg, cc, t, options, on_increment)
    outer = model.outer_nodes()
    rec = Recorder(at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, slab_in_plane_supports(model, True), options, rec)
    zmin, zmax = extent_um(pre.state, outer, 2)
    mid, half_end = 0.5 * t, 0.5 * t * (1.0 - cc["compression"])
    top = RigidPlane("top", outer, 2, -1, zmax, mid + half_end)
    bottom = RigidPlane("bottom", outer, 2, +1, zmin, mid - half_end)

    def measure(r, s, res):
        gap = top.position(r["load_fraction"]) - bottom.position(r["load_fraction"])
        return {"deformation": 1.0 - gap / t, "plate_gap_um": gap,
                "force_pN": -plane_force(res, top)[2], "force_bottom_pN": plane_force(res, bottom)[2]}

    rec.measure = measure
    step = LoadStep("compression", dirichlet=slab_in_plane_supports(model, False), contacts=[top, bottom],
                    n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    return CaseOutcome(rec.rows, res, pre, {"deformation_measure": "1 - plate gap / undeformed thickness"})


def _slab_compression_prescribed(model, cfg, cc, thickness_um, options, on_increment):
    """Flat compression by prescribed face displacements (`plates: bonded_bottom | sliding`).

    Through the prestress every face node is held at its z (z = t on top, 0 at the bottom) and
    the top face slides freely in x and y; the bottom is bonded (`bonded_bottom`) or slides too,
    the in-plane rigid modes then held by the determinate set of `slab_in_plane_supports`
    (`sliding`).  Compression: the faces' z displacements ramp symmetrically to
    -/+ compression t / 2.  Force = -sum of the top face's z reactions;
    `plate_pulling_force_pN` sums the top reactions that pull the face up.
    """
    bottom = model.face_nodes("bottom")
    top_z = 3 * model.face_nodes("top") + 2
    bottom_z = 3 * bottom + 2
    if cc["plates"] == "bonded_bottom":
        in_plane = [Dirichlet((3 * bottom[:, None] + np.arange(2)).ravel(), 0.0)]
    else:
        in_plane = slab_in_plane_supports(model, with_z=False)
    travel_um = 0.5 * thickness_um * cc["compression"]
    rec = Recorder(at_rest, on_increment)
    held = in_plane + [Dirichlet(bottom_z, 0.0), Dirichlet(top_z, 0.0)]
    pre = run_prestress(model, cfg, cc, held, options, rec)

    def pulling_pN(res):
        return float(np.clip(res.residual[top_z], 0.0, None).sum())

    def measure(r, s, res):
        gap = thickness_um - 2.0 * travel_um * r["load_fraction"]
        return {"deformation": 1.0 - gap / thickness_um, "plate_gap_um": gap,
                "force_pN": -float(res.residual[top_z].sum()), "force_bottom_pN": float(res.residual[bottom_z].sum()),
                "plate_pulling_force_pN": pulling_pN(res)}

    rec.measure = measure
    squeeze = in_plane + [Dirichlet(bottom_z, travel_um), Dirichlet(top_z, -travel_um)]
    step = LoadStep("compression", dirichlet=squeeze, n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    summary = {"deformation_measure": "1 - plate gap / undeformed thickness",
               "plate_pulling_force_pN": pulling_pN(res), "prestress_plate_force_pN": -float(pre.residual[top_z].sum())}
    return CaseOutcome(rec.rows, res, pre, summary)


CASE = LoadCase(
    name="compression",
    models=("flat",),
    main_step="compression",
    run=run,
    runtime_min_at_paper_density={"flat": 2.0},  # 104 s (endopipe.config.job_estimates)
    quantities=(
        Quantity("plate_pulling_force_pN", "pN", "sum of the top plate's forces that pull the face up"),
        Quantity("prestress_plate_force_pN", "pN", "the top plate's force after the prestress (prescribed faces)"),
    ),
    schema_file="slab_compression.schema.yaml",
)
