"""The paper's load cases as load histories (paper Sections 2.2-2.4; SPEC "Load cases").

Every case starts with the prestress step: the AF/AB prestrain is ramped in while only the
supports act.  Supports remove the rigid-body modes and nothing else (statically determinate
sets that the symmetric solution does not load) unless the paper fixes a face:

- suspended: the node nearest the centre (x, y, z), the node nearest (R, 0, 0) (y, z) and the
  node nearest (0, R, 0) (z) -- consistent with the cell's symmetry about z = 0, x = 0, y = 0
  (the paper fixes the centre node only, which leaves the rotation about z free).  In
  compression the cell adheres to the microplates by default
  (`cases.suspended.compression.plate_contact: bonded`, as the pipettes in tension): each plate
  ties the pole it touches in all three directions, so the centre node needs no support and
  only the spin about the load axis is held, by the (R, 0, 0) node's y until the plates tie a
  third node (`_bonded_plate_supports`).  The readings between frictionless plates: only the
  in-plane modes need supports (centre (x, y), (R, 0, 0) (y): a determinate set, whose
  reactions vanish at equilibrium); the tilts, free while the plates touch the poles only, are
  held by a pin of the top pole in x and y (`pole_support: pinned`: its reaction is a couple
  that holds the prestressed cell, taller along z than across, upright, and the nucleus's peak
  strain sits at the centre node) or, with `free` (the paper's "fixed in its central node"), by
  a pseudo-viscous force at the pole only, so that the cell may reorient: between frictionless
  plates it falls over and rolls about 90 deg.  `plate_contact: held` keeps every node a plate
  has reached on it (the paper's "vertical displacements were prescribed on both top and
  bottom sides to flatten the area being in contact", Section 2.2.1); with a free pole the
  cell then still rolls about 55 deg, and which nodes are held depends on the increments.
  In tension the bond step has the determinate set and the pole force; bonded pipettes then
  hold the cell, so pull-back and stretch have no supports;
- adherent: the base face fixed to the substrate (all three directions);
- flat/dome: bottom face fixed (shear, biaxial, and compression with `cases.flat.compression.plates:
  bonded_bottom`, where the top plate holds the top face in z from the start); with `sliding`
  both faces are held in z only and the in-plane modes by a determinate set; with `contact` a
  determinate set on the bottom (prestress of the free slab), then contact plates take over z
  and only the in-plane modes stay supported.

Each case returns increments with a deformation measure and a force, so the runner can write
the load-deformation curve at every converged step.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from endopipe.fem.contact import RigidPlane, plane_force, plane_pulling_force_pN
from endopipe.fem.newton import solve
from endopipe.fem.steps import Dirichlet, LoadStep, NodalForce, SolveResult, SolverOptions
from endopipe.job.prestress import run_prestress
from endopipe.names import CASES  # the cases of each model


@dataclass
class CaseOutcome:
    curve: list  # dicts: step, time, deformation, force_pN, ...
    result: SolveResult
    prestressed: SolveResult
    summary: dict = field(default_factory=dict)


def _nearest(x0, point):
    return int(np.argmin(np.linalg.norm(x0 - np.asarray(point, float), axis=1)))


def _dofs(node, axes):
    return [3 * int(node) + a for a in axes]


def _mesh_nodes(model):
    return np.arange(model.n_mesh_nodes)


def run_case(model, case: str, cfg: dict, options: SolverOptions, on_increment=None,
             shear_total_force_pN: float | None = None) -> CaseOutcome:
    """Run `case` on the assembled `model` (endopipe.job.model.CellModel)."""
    if case not in CASES.get(model.name, ()):
        raise ValueError(f"model {model.name!r} has no case {case!r}; its cases: {', '.join(CASES[model.name])}")
    runner = {
        ("suspended", "compression"): _suspended_compression,
        ("suspended", "tension"): _suspended_tension,
        ("adherent", "compression"): _adherent_compression,
        ("flat", "compression"): _slab_compression,
        ("flat", "shear"): _slab_shear,
        ("dome", "shear"): _slab_shear,
        ("flat", "biaxial"): _slab_biaxial,
        ("dome", "biaxial"): _slab_biaxial,
    }[(model.name, case)]
    return runner(model, cfg, options, on_increment, shear_total_force_pN)


def _at_rest(rec, state, result):
    """Curve entries of the prestress step: no load applied yet."""
    return {"deformation": 0.0, "force_pN": 0.0}


class _Recorder:
    """Collects one curve row per converged increment through `measure(rec, state, result)`."""

    def __init__(self, measure, on_increment):
        self.rows = []
        self.measure = measure
        self.on_increment = on_increment

    def __call__(self, rec, state, result):
        row = {"step": rec["step"], "time": rec["time"], "load_fraction": rec["load_fraction"],
               "iterations": rec["iterations"], "stabilization_force_max_pN": rec["stabilization_force_max_pN"]}
        row.update(self.measure(rec, state, result))
        self.rows.append(row)
        if self.on_increment is not None:
            self.on_increment(row, rec, state, result)


def _case_cfg(cfg, model_name, case):
    return cfg["cases"][model_name][case]


# --------------------------------------------------------------------------------------------
def _sphere_supports(model, with_z: bool = True, pin_pole: bool = False):
    """Supports of the sphere.

    with_z (prestress): a determinate set, the centre node (x, y, z), the node nearest
    (R, 0, 0) (y, z) and the node nearest (0, R, 0) (z).  Between plates (with_z False) the
    plates hold z and no support may carry z (top and bottom forces then balance): the centre
    node (x, y) and the (R, 0, 0) node (y), the three in-plane rigid modes (determinate: no
    reaction at equilibrium); `pin_pole` adds the top pole node (x, y), which holds the tilts
    (the pins then carry the couple that keeps the prestressed cell from rolling over).  The pole is
    free through the prestress, so it is pinned where the step finds it (not pulled back to its
    undeformed x, y).  Without it the tilts are left to the plates and to
    `_with_tilt_stabilization`.
    """
    x0 = model.state0.x0_um[: model.n_mesh_nodes]
    radius = np.abs(x0).max()
    c, a, b = _nearest(x0, [0, 0, 0]), _nearest(x0, [radius, 0, 0]), _nearest(x0, [0, radius, 0])
    if not with_z:
        pins = [Dirichlet(_dofs(_top_pole_node(model), (0, 1)), 0.0, from_step_start=True)] if pin_pole else []
        return [Dirichlet(_dofs(c, (0, 1))), Dirichlet(_dofs(a, (1,))), *pins]
    return [Dirichlet(_dofs(c, (0, 1, 2))), Dirichlet(_dofs(a, (1, 2))), Dirichlet(_dofs(b, (2,)))]


def _bonded_plate_supports(model, pin_pole: bool = False):
    """(Dirichlet supports, provisional supports) of the sphere between bonded plates.

    Each plate ties the node it touches where the step starts in all three directions, so the
    translations and the tilts are held by the plates and the centre node needs no support.
    The one rigid mode left, the spin about the line through the two tied poles, is held by
    the (R, 0, 0) node's y until the plates have tied a third node off that line; the support
    is then released (`endopipe.fem.contact.ProvisionalSupport`): a determinate set whose
    reaction is the moment of the pseudo-viscous forces about the axis, at equilibrium zero
    without them.  `pin_pole` (the reading `pole_support: pinned`) adds the top pole pin in x and
    y, which falls on the top plate's bonded pole node and so coincides with the bond."""
    x0 = model.state0.x0_um[: model.n_mesh_nodes]
    a = _nearest(x0, [np.abs(x0).max(), 0, 0])
    pins = [Dirichlet(_dofs(_top_pole_node(model), (0, 1)), 0.0, from_step_start=True)] if pin_pole else []
    return pins, [(_dofs(a, (1,)), ("top", "bottom"))]


def _top_pole_node(model) -> int:
    """The sphere's mesh node nearest (0, 0, R)."""
    x0 = model.state0.x0_um[: model.n_mesh_nodes]
    return _nearest(x0, [0, 0, np.abs(x0).max()])


def _with_tilt_stabilization(model, cfg, options: SolverOptions) -> SolverOptions:
    """Options whose pseudo-viscous stabilisation also acts on the top pole node (x, y).

    Between frictionless plates that touch only the poles the sphere's tilts about x and y
    have no stiffness; a force c (u - u_increment_start) at the pole (c =
    solver.sphere_tilt_stabilization_pN_per_um) removes them from the tangent without holding
    the cell: it vanishes as increments shrink and is summarised with the MT network's.
    """
    c = float(cfg["solver"]["sphere_tilt_stabilization_pN_per_um"])
    if c <= 0.0:
        return options
    pole_dofs = np.array(_dofs(_top_pole_node(model), (0, 1)), dtype=np.int64)
    if options.stabilization is None:
        return replace(options, stabilization=(pole_dofs, c))
    dofs = np.asarray(options.stabilization[0], dtype=np.int64).reshape(-1)
    c_dofs = np.broadcast_to(np.asarray(options.stabilization[1], dtype=float), dofs.shape)
    return replace(options, stabilization=(np.concatenate([dofs, pole_dofs]), np.concatenate([c_dofs, [c, c]])))


def _extent(state, nodes, axis):
    z = state.x_um[nodes, axis]
    return float(z.min()), float(z.max())


def _suspended_compression(model, cfg, options, on_increment, _):
    cc = _case_cfg(cfg, "suspended", "compression")
    diameter = cfg["geometry"]["suspended"]["cell_diameter_um"]
    supports = _sphere_supports(model)
    outer = model.outer_nodes()
    rec = _Recorder(_at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)
    zmin, zmax = _extent(pre.state, outer, 2)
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
        # tie a third node (_bonded_plate_supports)
        dirichlet, provisional = _bonded_plate_supports(model, pin_pole=pinned)
        step_options = options
    else:
        dirichlet, provisional = _sphere_supports(model, with_z=False, pin_pole=pinned), []
        step_options = options if pinned else _with_tilt_stabilization(model, cfg, options)
    step = LoadStep("compression", dirichlet=dirichlet, contacts=[top, bottom], provisional_supports=provisional,
                    n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], step_options, rec, resume=pre)
    summary = {"deformation_measure": "1 - plate gap / undeformed diameter",
               "plate_pulling_force_pN": plane_pulling_force_pN(res, top)}
    if provisional:
        summary["spin_support_reaction_max_pN"] = max(p["reaction_max_pN"] for p in res.provisional_supports)
        summary["spin_support_held_passes"] = sum(p["held_passes"] for p in res.provisional_supports)
    return CaseOutcome(rec.rows, res, pre, summary)


def _suspended_tension(model, cfg, options, on_increment, _):
    """Pipette protocol (paper 2.2.2): bond by pressing ~20%, pull back to zero force (L0), stretch 50% of L0."""
    cc = _case_cfg(cfg, "suspended", "tension")
    diameter = cfg["geometry"]["suspended"]["cell_diameter_um"]
    supports = _sphere_supports(model)
    outer = model.outer_nodes()
    rec = _Recorder(lambda r, s, res: {"deformation": np.nan, "force_pN": 0.0, "plate_gap_um": np.nan}, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)
    zmin, zmax = _extent(pre.state, outer, 2)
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
    options = _with_tilt_stabilization(model, cfg, options)
    press = LoadStep("bond", dirichlet=_sphere_supports(model, with_z=False),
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


def _adherent_compression(model, cfg, options, on_increment, _):
    cc = _case_cfg(cfg, "adherent", "compression")
    height = cfg["geometry"]["adherent"]["height_um"]
    base = model.face_nodes("base")
    supports = [Dirichlet(model.dofmap.translation_dofs(base).ravel())]
    outer = model.outer_nodes()
    rec = _Recorder(_at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, supports, options, rec)
    _, zmax = _extent(pre.state, outer, 2)
    top = RigidPlane("top", outer, 2, -1, zmax, height * (1.0 - cc["compression"]))

    def measure(r, s, res):
        z = top.position(r["load_fraction"])
        return {"deformation": 1.0 - z / height, "plate_height_um": z, "force_pN": -plane_force(res, top)[2]}

    rec.measure = measure
    step = LoadStep("compression", dirichlet=supports, contacts=[top], n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    return CaseOutcome(rec.rows, res, pre, {"deformation_measure": "1 - plate height / undeformed height"})


def _slab_in_plane_supports(model, with_z: bool):
    x0 = model.state0.x0_um[: model.n_mesh_nodes]
    edge = np.linalg.norm(x0[:, :2], axis=1).max()
    a = _nearest(x0, [0, 0, 0])
    b = _nearest(x0, [edge, 0, 0])
    c = _nearest(x0, [edge * np.cos(2 * np.pi / 3), edge * np.sin(2 * np.pi / 3), 0])
    if with_z:
        return [Dirichlet(_dofs(a, (0, 1, 2))), Dirichlet(_dofs(b, (1, 2))), Dirichlet(_dofs(c, (2,)))]
    return [Dirichlet(_dofs(a, (0, 1))), Dirichlet(_dofs(b, (1,)))]


def incompressible_thickness_strain(stretch_x: float, stretch_y: float) -> float:
    """The compression 1 - lambda_z of an incompressible solid stretched in plane by stretch_x and
    stretch_y: lambda_z = 1 / (lambda_x lambda_y), lambda = 1 + stretch (7% equibiaxial -> 12.66%)."""
    return 1.0 - 1.0 / ((1.0 + stretch_x) * (1.0 + stretch_y))


def _slab_compression(model, cfg, options, on_increment, _):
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
    cc = _case_cfg(cfg, model.name, "compression")
    if cc.get("compression_from_biaxial"):
        biaxial = _case_cfg(cfg, model.name, "biaxial")
        cc = {**cc, "compression": incompressible_thickness_strain(biaxial["stretch_x"], biaxial["stretch_y"])}
    t = cfg["geometry"]["flat"]["thickness_um"]
    if cc["plates"] != "contact":
        return _slab_compression_prescribed(model, cfg, cc, t, options, on_increment)
    outer = model.outer_nodes()
    rec = _Recorder(_at_rest, on_increment)
    pre = run_prestress(model, cfg, cc, _slab_in_plane_supports(model, True), options, rec)
    zmin, zmax = _extent(pre.state, outer, 2)
    mid, half_end = 0.5 * t, 0.5 * t * (1.0 - cc["compression"])
    top = RigidPlane("top", outer, 2, -1, zmax, mid + half_end)
    bottom = RigidPlane("bottom", outer, 2, +1, zmin, mid - half_end)

    def measure(r, s, res):
        gap = top.position(r["load_fraction"]) - bottom.position(r["load_fraction"])
        return {"deformation": 1.0 - gap / t, "plate_gap_um": gap,
                "force_pN": -plane_force(res, top)[2], "force_bottom_pN": plane_force(res, bottom)[2]}

    rec.measure = measure
    step = LoadStep("compression", dirichlet=_slab_in_plane_supports(model, False), contacts=[top, bottom],
                    n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    return CaseOutcome(rec.rows, res, pre, {"deformation_measure": "1 - plate gap / undeformed thickness"})


def _slab_compression_prescribed(model, cfg, cc, thickness_um, options, on_increment):
    """Flat compression by prescribed face displacements (`plates: bonded_bottom | sliding`).

    Through the prestress every face node is held at its z (z = t on top, 0 at the bottom) and
    the top face slides freely in x and y; the bottom is bonded (`bonded_bottom`) or slides too,
    the in-plane rigid modes then held by the determinate set of `_slab_in_plane_supports`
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
        in_plane = _slab_in_plane_supports(model, with_z=False)
    travel_um = 0.5 * thickness_um * cc["compression"]
    rec = _Recorder(_at_rest, on_increment)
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


def _face_node_weights_um2(model, face: str = "top") -> np.ndarray:
    """Integral of every node's surface shape function over the reference face `face` (um^2)."""
    from endopipe.fem.elements.quadrature import shape_functions, tri_rule

    tris = model.face_tris(face)
    x0 = model.state0.x0_um
    kind = "tri6" if tris.shape[1] == 6 else "tri3"
    pts, wts = tri_rule(2)
    n_q, dn_q = shape_functions(kind, pts)  # (q, nen), (q, nen, 2)
    xe = x0[tris]  # (e, nen, 3)
    g = np.einsum("qal,eai->eqil", dn_q, xe)
    da = np.linalg.norm(np.cross(g[..., 0], g[..., 1]), axis=-1) * wts  # (e, q)
    weights = np.einsum("qa,eq->ea", n_q, da)
    return np.bincount(tris.ravel(), weights=weights.ravel(), minlength=x0.shape[0])


def top_face_area_um2(model) -> float:
    return float(_face_node_weights_um2(model).sum())


def top_face_traction_forces(model, total_force_pN: float, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Nodal forces of a uniform traction on the top face adding up to `total_force_pN` along `axis`.

    Consistent lumping: node weights are the integrals of the surface shape functions over the
    reference top face (for 6-node triangles the corners get 0 and the mid-edge nodes 1/3).
    """
    w = _face_node_weights_um2(model)
    nodes = np.unique(model.face_tris("top"))
    return 3 * nodes + axis, total_force_pN * w[nodes] / w.sum()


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


def _slab_shear(model, cfg, options, on_increment, shear_total_force_pN):
    """Flat: top face displaced in x by a fraction of the height, then the reactions as forces.
    Dome: the flat model's shear force as a uniform traction on the top face (paper 2.4.1, 3.5).

    Flat: the top face moved as `cases.flat.shear.top_face` says (`_top_face_shear_displacement`);
    the force-controlled rerun applies the reactions of exactly the prescribed DOFs."""
    cc = _case_cfg(cfg, model.name, "shear")
    t = cfg["geometry"]["flat"]["thickness_um"]
    bottom = model.face_nodes("bottom")
    top = model.face_nodes("top")
    supports = [Dirichlet(model.dofmap.translation_dofs(bottom).ravel())]
    rec = _Recorder(_at_rest, on_increment)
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
        rec_f = _Recorder(shear_measure, None)
        step_f = LoadStep("shear_force", dirichlet=supports, forces=[NodalForce(top_dofs, res_d.residual[top_dofs])],
                          n_increments=int(cc["n_increments"]))
        res_f = solve(model.element_sets, model.dofmap, model.state0, [step_f], options, rec_f, resume=pre)
        # compared on the cell (mesh nodes); the MT network nodes lag by the stabilisation
        mesh = slice(0, model.n_mesh_nodes)
        du = res_f.state.u_um[mesh] - res_d.state.u_um[mesh]
        summary["force_control_max_displacement_difference_um"] = float(np.abs(du).max())
        summary["force_control_relative_difference"] = float(np.abs(du).max() / np.abs(res_d.state.u_um[mesh]).max())
        return CaseOutcome(rec.rows, res_d, pre, summary)
    if shear_total_force_pN is None:
        raise ValueError("dome/shear needs the flat model's shear force (flat/shear summary shear_force_pN)")
    dofs, forces = top_face_traction_forces(model, shear_total_force_pN, axis=0)
    rec.measure = shear_measure
    step = LoadStep("shear", dirichlet=supports, forces=[NodalForce(dofs, forces)], n_increments=int(cc["n_increments"]))
    res = solve(model.element_sets, model.dofmap, model.state0, [step], options, rec, resume=pre)
    summary.update(shear_force_pN=float(shear_total_force_pN))
    return CaseOutcome(rec.rows, res, pre, summary)


# --------------------------------------------------------------------------------------------
def bottom_face_centre_um(model) -> np.ndarray:
    """(Xc, Yc) of the reference bottom face: its area centroid (int x dA / A)."""
    w = _face_node_weights_um2(model, "bottom")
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


def _slab_biaxial(model, cfg, options, on_increment, _):
    """Flat/dome on a substrate stretched in plane (the paper's discussion: "biaxial tension (in
    circumferential and axial directions) should be preferred in the future, corresponding to the
    real load of the endothelial cells in the arterial wall").

    The bottom face is bonded (fixed) through the prestress, as in shear; then it stays bonded to
    a substrate that stretches about the bottom face's centre (Xc, Yc): every bottom node goes to
    u = (stretch_x (X - Xc), stretch_y (Y - Yc), 0) (X, Y undeformed), ramped over
    `n_increments`; the top face is free.  Force: the x force the substrate transmits across
    x = Xc (`substrate_force_pN`); deformation: stretch_x times the load fraction.
    """
    cc = _case_cfg(cfg, model.name, "biaxial")
    sx, sy = float(cc["stretch_x"]), float(cc["stretch_y"])
    bottom = model.face_nodes("bottom")
    x0_bottom = model.state0.x0_um[bottom]
    centre = bottom_face_centre_um(model)
    dofs = model.dofmap.translation_dofs(bottom).ravel()
    supports = [Dirichlet(dofs)]
    rec = _Recorder(_at_rest, on_increment)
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
