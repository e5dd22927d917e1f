"""The summary quantities of one finished run: what `summary.json` lists under "quantities".

Each quantity is {"value", "unit"[, "note"]}; units are "pN", "um", "um^2", "Pa", "1".  The
groups, in the order they are written: the load curve's last point of the case's main load step,
the nucleus strains, the cell's volume change from the prestressed state, the case's own numbers
(its run's summary and its `add_quantities`, each declared in its module, `endopipe.job.cases`),
the prestressed state (the cytoskeleton readings of the suspended cell), the filament forces and
the solver's figures.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from endopipe.job import post
from endopipe.job.cases import load_case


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
    """Every quantity of a converged run (`outcome`: the case's `CaseOutcome`; `filaments`:
    `post.filament_table` of its final state)."""
    spec = load_case(model.name, case)
    q = Quantities()
    last = _last_main_point(outcome.curve, spec.main_step)
    q.put("max_deformation", last["deformation"], "1", outcome.summary.get("deformation_measure", ""))
    q.put("reaction_force_at_max", last["force_pN"], "pN")
    _nucleus_strains(q, model, outcome.result.state)
    q.put("cell_volume_change", post.cell_volume_um3(model, outcome.result.state)
          / post.cell_volume_um3(model, outcome.prestressed.state) - 1.0, "1",
          "final volume of cytoplasm and nucleus over the prestressed one, minus 1")
    _case_quantities(q, spec, model, cfg, outcome, last)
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


def _case_quantities(q: Quantities, spec, model, cfg: dict, outcome, last):
    """The case's numbers: the numbers of its run's summary, then its `add_quantities`; each is
    one of its declared `quantities` (name, unit), so a case cannot add an undocumented one."""
    declared = {d.name: d for d in spec.quantities}
    added = Quantities()
    for key, value in outcome.summary.items():
        if isinstance(value, (int, float)):
            spec_of = declared.get(key)
            added.put(key, value, spec_of.unit if spec_of else "?", spec_of.description if spec_of else "")
    if spec.add_quantities is not None:
        spec.add_quantities(added, model, cfg, outcome, last)
    undeclared = sorted(k for k in added if k not in declared)
    wrong_unit = sorted(k for k, v in added.items() if k in declared and v["unit"] != declared[k].unit)
    if undeclared or wrong_unit:
        raise ValueError(f"{model.name}/{spec.name}: quantities not declared in the case's `quantities` "
                         f"({', '.join(undeclared) or 'none'}) or with another unit ({', '.join(wrong_unit) or 'none'})")
    q.update(added)


def _last_main_point(curve: list, main_step: str) -> pd.Series:
    """The last curve point of the case's main load step, else the last point."""
    raw = pd.DataFrame(curve)
    main_rows = raw[raw["step"] == main_step]
    return main_rows.iloc[-1] if len(main_rows) else raw.iloc[-1]


def _nucleus_strains(q: Quantities, model, state):
    ns = post.nucleus_strains(model, state)
    for key in ("nucleus_max_eps1", "nucleus_min_eps3", "nucleus_eps1_p99", "nucleus_eps3_p01"):
        if key in ns:
            q.put(key, ns[key], "1", "principal logarithmic strain")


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
