"""The summary quantities of one finished run: what `summary.json` lists under "quantities".

Each quantity is {"value", "unit"[, "note"]}; units are "pN", "um", "um^2", "Pa", "1".  The
groups, in the order they are written: the load curve's last main-step point, the nucleus
strains, the case's own measures (shear strain and stress, the tension's secant modulus
sigma / eps with sigma = f / (pi R^2); for biaxial the shear strains in x-z and y-z and the
substrate tractions), the cell's volume change from the prestressed state, the case summary of
`endopipe.job.loadcases`, the prestressed state (the cytoskeleton readings of the suspended
cell), the filament forces and the solver's figures.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from endopipe.job import post
from endopipe.job.loadcases import top_face_area_um2
from endopipe.names import MAIN_LOAD_STEPS


class Quantities(dict):
    """name -> {"value", "unit"[, "note"]}, filled with `put`."""

    def put(self, name: str, value, unit: str, note: str = ""):
        self[name] = {"value": (float(value) if value is not None and np.isscalar(value) else value),
                      "unit": unit, **({"note": note} if note else {})}


def _unit_of(key: str) -> str:
    for suffix, unit in (("_pN_per_um", "pN/um"), ("_pN", "pN"), ("_um", "um")):
        if key.endswith(suffix):
            return unit
    return "1"


def run_quantities(model, case: str, cfg: dict, outcome, filaments: pd.DataFrame) -> Quantities:
    """Every quantity of a converged run (`outcome`: the `loadcases.CaseOutcome`; `filaments`:
    `post.filament_table` of its final state)."""
    q = Quantities()
    last = _last_main_point(outcome.curve)
    q.put("max_deformation", last["deformation"], "1", outcome.summary.get("deformation_measure", ""))
    q.put("reaction_force_at_max", last["force_pN"], "pN")
    _nucleus_strains(q, model, outcome.result.state)
    if case in ("shear", "biaxial"):
        _cytoplasm_shear(q, model, outcome.result.state)
    if case == "biaxial":
        _cytoplasm_shear(q, model, outcome.result.state, plane=(1, 2), suffix="_yz")
    q.put("cell_volume_change", post.cell_volume_um3(model, outcome.result.state)
          / post.cell_volume_um3(model, outcome.prestressed.state) - 1.0, "1",
          "final volume of cytoplasm and nucleus over the prestressed one, minus 1")
    for key, value in outcome.summary.items():
        if isinstance(value, (int, float)):
            q.put(key, value, _unit_of(key))
    if case == "tension":
        _tension_measures(q, model, cfg, outcome, last)
    if case == "shear":
        area = top_face_area_um2(model)
        q.put("top_area_um2", area, "um^2")
        q.put("shear_stress", q["shear_force_pN"]["value"] / area if "shear_force_pN" in q else np.nan, "Pa")
    _prestressed_state(q, model, outcome.prestressed)
    if model.topology is not None:
        q.put("fa_bonded_count", post.fa_bonded_count(model, outcome.result), "1",
              "focal adhesions tied to a pipette, plate or face at the end")
    _filament_forces(q, filaments)
    q.put("stabilization_force_max_pN", max(r["stabilization_force_max_pN"] for r in outcome.curve), "pN",
          "largest pseudo-viscous force on the MT network nodes and the sphere's top pole over all increments "
          "(solver.mt_stabilization_pN_per_um, solver.sphere_tilt_stabilization_pN_per_um)")
    q.put("newton_iterations", sum(int(r["iterations"]) for r in outcome.curve), "1")
    q.put("increments", len(outcome.curve), "1")
    return q


def _last_main_point(curve: list) -> pd.Series:
    """The last curve point of the main load steps (`MAIN_LOAD_STEPS`), else the last point."""
    raw = pd.DataFrame(curve)
    main_rows = raw[raw["step"].isin(MAIN_LOAD_STEPS)]
    return main_rows.iloc[-1] if len(main_rows) else raw.iloc[-1]


def _nucleus_strains(q: Quantities, model, state):
    ns = post.nucleus_strains(model, state)
    for key in ("nucleus_max_eps1", "nucleus_min_eps3", "nucleus_eps1_p99", "nucleus_eps3_p01"):
        if key in ns:
            q.put(key, ns[key], "1", "principal logarithmic strain")


def _cytoplasm_shear(q: Quantities, model, state, plane=(0, 2), suffix: str = ""):
    """The cytoplasm's engineering shear strain in `plane` (x-z: the shear's load plane; the
    biaxial case also y-z, its keys ending in `suffix`)."""
    name = "x-z plane of the load" if tuple(plane) == (0, 2) else "xy"[plane[0]] + "-z plane"
    for key, value in post.cytoplasm_shear_strain(model, state, plane=plane).items():
        if np.isscalar(value):
            q.put(key + suffix, value, "1", f"engineering shear strain (angle change) in the {name}")


def _tension_measures(q: Quantities, model, cfg: dict, outcome, last):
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


def _prestressed_state(q: Quantities, model, pre):
    """How much the prestrain alone moves the cell and what the network keeps of it."""
    q.put("prestress_cell_volume_change",
          post.cell_volume_um3(model, pre.state) / post.cell_volume_um3(model, model.state0) - 1.0, "1")
    q.put("prestress_cell_height_change_um",
          post.cell_height_um(model, pre.state) - post.cell_height_um(model, model.state0), "um")
    fa_u = post.fa_displacements_um(model, pre.state)
    if fa_u.size:
        q.put("prestress_fa_displacement_max_um", fa_u.max(), "um")
        q.put("prestress_fa_displacement_mean_um", fa_u.mean(), "um")
    pre_fil = post.filament_table(model, pre.state, pre.load)
    for fam in ("AF", "AB"):
        sub = pre_fil[pre_fil["family"] == fam]
        if len(sub):
            q.put(f"prestress_{fam}_strain_mean", sub["strain"].mean(), "1",
                  "engineering strain against the meshed length")
            q.put(f"prestress_{fam}_force_mean_pN", sub["force_pN"].mean(), "pN")
    for key, value in post.prestress_network_summary(model, pre_fil).items():
        q.put(key, value, _unit_of(key))


def _filament_forces(q: Quantities, filaments: pd.DataFrame):
    for fam, sub in filaments.groupby("family"):
        if fam != "MT":
            q.put(f"{fam}_slack_count", int(sub["slack"].sum()), "1")
            q.put(f"{fam}_max_force_pN", sub["force_pN"].max(), "pN")
        else:
            q.put("MT_max_axial_force_pN", sub["axial_force_pN"].abs().max(), "pN")
            q.put("MT_max_bending_moment_pN_um",
                  np.nanmax(sub[["bending_moment_a_pN_um", "bending_moment_b_pN_um"]].to_numpy()), "pN um")
