"""Bad input is rejected before any work: the catalogue of rejected configs, curve files and arguments.

Every bad configuration below is rejected by `validate_config` (or `load_config` for a YAML
file) with a `ConfigError` whose problem lines each read ``<full.key.path>: <bad value> -- <what
is allowed>``.  A case of the table gives the category, the config, the key path a problem line
must start with, the bad value as the line shows it and a hint of what is allowed.  Then a few
broken experimental-curve files, bad arguments of the `endopipe` command line (exit status 2,
no mesh read, no solve) and the Snakemake workflow stopping on a bad study before any job.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
from collections import Counter
from typing import NamedTuple

import pytest

from endopipe.cli import main
from endopipe.config import ConfigError, load_config, validate_config
from endopipe.results.experimental import ExperimentalCurveError, load_experimental_curve


class Bad(NamedTuple):
    category: str
    id: str
    config: dict | str  # a dict goes to validate_config, a str is YAML text written to a file for load_config
    key: str            # full dotted key path a problem line starts with
    value: str          # the bad value as the line shows it
    hint: str           # part of what is allowed


RUN = "suspended/tension/hybrid"


def at(dotted: str, value) -> dict:
    """{'a': {'b': value}} from 'a.b'."""
    out = value
    for part in reversed(dotted.split(".")):
        out = {part: out}
    return out


def study(**spec) -> dict:
    """A config with one study 'demo' that runs suspended/tension/hybrid, plus `spec`."""
    return {"studies": {"demo": {"runs": [RUN], **spec}}}


def tolerance(**entry) -> dict:
    return {"validation": {"tolerances": {"tens_area": entry}}}


ALLOWED_KEYS = "allowed keys here"
GT0 = "must be > 0"

CATALOGUE = [
    # ---------------------------------------------------------------- unknown keys, at every level
    Bad("unknown_key", "top-level-typo", {"meshh": {"size_factor": 2}}, "meshh", "meshh", "did you mean mesh?"),
    Bad("unknown_key", "section", at("topology.af_count", 36), "topology.af_count", "af_count", ALLOWED_KEYS),
    Bad("unknown_key", "material-subsection", at("materials.cytoplasm.youngs_modulus_Pa", 500),
        "materials.cytoplasm.youngs_modulus_Pa", "youngs_modulus_Pa", "allowed keys here: shear_modulus_Pa, bulk_modulus_Pa"),
    Bad("unknown_key", "mesh-subsection-typo", at("mesh.slab.z_strech", 10), "mesh.slab.z_strech", "z_strech",
        "did you mean z_stretch?"),
    Bad("unknown_key", "case-of-a-model", at("cases.suspended.tension.speed_um_per_s", 1),
        "cases.suspended.tension.speed_um_per_s", "speed_um_per_s", "allowed keys here: enabled, variants"),
    Bad("unknown_key", "study", study(sweeps={"key": "mesh.size_factor", "values": [1.0]}), "studies.demo.sweeps",
        "sweeps", "did you mean sweep?"),
    Bad("unknown_key", "study-sweep", study(sweep={"key": "mesh.size_factor", "values": [1.0], "step": 0.5}),
        "studies.demo.sweep.step", "step", "allowed keys here: key, values"),
    Bad("unknown_key", "validation-section-typo", {"validation": {"tolerance": {}}}, "validation.tolerance",
        "tolerance", "did you mean tolerances?"),
    Bad("unknown_key", "tolerance-entry", tolerance(relativ=0.1, reason="geometry only"),
        "validation.tolerances.tens_area.relativ", "relativ", "allowed keys here: relative, absolute, reason"),

    # ---------------------------------------------------------------- wrong types
    Bad("wrong_type", "runtime-scale-text", at("resources.runtime_scale", "2x"), "resources.runtime_scale", "'2x'",
        "must be a number"),
    Bad("wrong_type", "number-with-unit-text", at("materials.nucleus.bulk_modulus_Pa", "27770 Pa"),
        "materials.nucleus.bulk_modulus_Pa", "'27770 Pa'", "must be a number"),
    Bad("wrong_type", "text-for-integer", at("mesh.seed", "zero"), "mesh.seed", "'zero'", "must be an integer"),
    Bad("wrong_type", "float-for-integer", at("cases.flat.compression.n_increments", 2.5),
        "cases.flat.compression.n_increments", "2.5", "must be an integer"),
    Bad("wrong_type", "list-for-section", {"materials": ["cytoplasm", "nucleus"]}, "materials",
        "[cytoplasm, nucleus]", "must be a mapping of keys to values"),
    Bad("wrong_type", "list-for-subsection", at("geometry.suspended", [7.4, 3.0]), "geometry.suspended",
        "[7.4, 3.0]", "must be a mapping of keys to values"),
    Bad("wrong_type", "number-for-bool", at("materials.membrane.wrinkling", 1), "materials.membrane.wrinkling",
        "1", "must be true or false"),
    Bad("wrong_type", "text-for-bool", at("cases.flat.shear.enabled", "yes please"), "cases.flat.shear.enabled",
        "'yes please'", "must be true or false"),
    Bad("wrong_type", "mapping-for-models-list", {"models": {"suspended": True}}, "models", "{suspended: true}",
        "must be a list"),
    Bad("wrong_type", "mapping-for-variants-list", at("cases.suspended.compression.variants", {"hybrid": True}),
        "cases.suspended.compression.variants", "{hybrid: true}", "must be a list"),
    Bad("wrong_type", "text-for-models-list", {"models": "flat"}, "models", "'flat'", "must be a list"),

    # ---------------------------------------------------------------- out-of-range values
    Bad("out_of_range", "runtime-scale-zero", at("resources.runtime_scale", 0), "resources.runtime_scale", "0", GT0),
    Bad("out_of_range", "runtime-scale-huge", at("resources.runtime_scale", 1000), "resources.runtime_scale", "1000",
        "must be <= 100"),
    Bad("out_of_range", "cytoplasm-G-zero", at("materials.cytoplasm.shear_modulus_Pa", 0),
        "materials.cytoplasm.shear_modulus_Pa", "0", GT0),
    Bad("out_of_range", "cytoplasm-K-negative", at("materials.cytoplasm.bulk_modulus_Pa", -2770),
        "materials.cytoplasm.bulk_modulus_Pa", "-2770", GT0),
    Bad("out_of_range", "nucleus-G-zero", at("materials.nucleus.shear_modulus_Pa", 0),
        "materials.nucleus.shear_modulus_Pa", "0", GT0),
    Bad("out_of_range", "nucleus-K-negative", at("materials.nucleus.bulk_modulus_Pa", -1.5),
        "materials.nucleus.bulk_modulus_Pa", "-1.5", GT0),
    Bad("out_of_range", "membrane-G-negative", at("materials.membrane.shear_modulus_Pa", -330000),
        "materials.membrane.shear_modulus_Pa", "-330000", GT0),
    Bad("out_of_range", "cortex-G-zero", at("materials.cortex.shear_modulus_Pa", 0),
        "materials.cortex.shear_modulus_Pa", "0", GT0),
    Bad("out_of_range", "MT-E-zero", at("materials.microtubule.youngs_modulus_Pa", 0),
        "materials.microtubule.youngs_modulus_Pa", "0", GT0),
    Bad("out_of_range", "AF-prestrain-minus-one", at("materials.actin_filament.prestrain", -1),
        "materials.actin_filament.prestrain", "-1", "must be > -1 (a prestrain of -100% or less is not a strain)"),
    Bad("out_of_range", "AB-prestrain-below-minus-one", at("materials.actin_bundle.prestrain", -1.2),
        "materials.actin_bundle.prestrain", "-1.2", "must be > -1"),
    Bad("out_of_range", "size-factor-negative", at("mesh.size_factor", -0.5), "mesh.size_factor", "-0.5", GT0),
    Bad("out_of_range", "suspended-cell-size-zero", at("mesh.suspended.cell_size_um", 0),
        "mesh.suspended.cell_size_um", "0", GT0),
    Bad("out_of_range", "adherent-nucleus-size-negative", at("mesh.adherent.nucleus_size_um", -0.8),
        "mesh.adherent.nucleus_size_um", "-0.8", GT0),
    Bad("out_of_range", "slab-cell-size-zero", at("mesh.slab.cell_size_um", 0), "mesh.slab.cell_size_um", "0", GT0),
    Bad("out_of_range", "membrane-thickness-zero", at("materials.membrane.thickness_um", 0),
        "materials.membrane.thickness_um", "0", GT0),
    Bad("out_of_range", "cortex-thickness-zero", at("materials.cortex.thickness_um", 0),
        "materials.cortex.thickness_um", "0", GT0),
    Bad("out_of_range", "suspended-compression-100pct", at("cases.suspended.compression.compression", 1.0),
        "cases.suspended.compression.compression", "1.0", "must be < 1"),
    Bad("out_of_range", "adherent-compression-150pct", at("cases.adherent.compression.compression", 1.5),
        "cases.adherent.compression.compression", "1.5", "must be < 1"),
    Bad("out_of_range", "flat-compression-100pct", at("cases.flat.compression.compression", 1),
        "cases.flat.compression.compression", "1", "must be < 1"),
    Bad("out_of_range", "tension-bond-compression-100pct", at("cases.suspended.tension.bond_compression", 1.0),
        "cases.suspended.tension.bond_compression", "1.0", "must be < 1"),
    Bad("out_of_range", "tension-elongation-zero", at("cases.suspended.tension.elongation", 0),
        "cases.suspended.tension.elongation", "0", GT0),
    Bad("out_of_range", "tension-elongation-too-large", at("cases.suspended.tension.elongation", 10),
        "cases.suspended.tension.elongation", "10", "must be < 10"),
    Bad("out_of_range", "MT-poisson-half", at("materials.microtubule.poisson_ratio", 0.5),
        "materials.microtubule.poisson_ratio", "0.5", "must be < 0.5 (an isotropic elastic solid needs -1 < nu < 0.5)"),
    Bad("out_of_range", "MT-poisson-minus-one", at("materials.microtubule.poisson_ratio", -1.0),
        "materials.microtubule.poisson_ratio", "-1.0", "must be > -1"),
    Bad("out_of_range", "compression-n-increments-zero", at("cases.suspended.compression.n_increments", 0),
        "cases.suspended.compression.n_increments", "0", "must be >= 1"),
    Bad("out_of_range", "dome-shear-n-increments-zero", at("cases.dome.shear.n_increments", 0),
        "cases.dome.shear.n_increments", "0", "must be >= 1"),
    Bad("out_of_range", "flat-biaxial-stretch-minus-100pct", at("cases.flat.biaxial.stretch_x", -1),
        "cases.flat.biaxial.stretch_x", "-1", "must be > -1 (a stretch of -100% or less folds the substrate"),
    Bad("out_of_range", "dome-biaxial-stretch-too-large", at("cases.dome.biaxial.stretch_y", 0.8),
        "cases.dome.biaxial.stretch_y", "0.8", "must be <= 0.5"),
    Bad("out_of_range", "hard-iterations-not-above-easy", at("solver.hard_iterations", 3), "solver.hard_iterations",
        "3", "must be 0 (off) or larger than solver.easy_iterations = 4"),
    Bad("out_of_range", "case-hard-iterations-not-above-easy",
        at("cases.suspended.tension.solver.hard_iterations", 3), "cases.suspended.tension.solver.hard_iterations",
        "3", "must be 0 (off) or larger than solver.easy_iterations = 4"),
    Bad("out_of_range", "case-linear-forcing-too-large", at("cases.flat.shear.solver.linear_forcing", 0.9),
        "cases.flat.shear.solver.linear_forcing", "0.9", "must be <= 0.5"),
    Bad("unknown_key", "case-solver-key-misspelt", at("cases.suspended.tension.solver.corection_estimate", True),
        "cases.suspended.tension.solver.corection_estimate", "corection_estimate", "did you mean correction_estimate?"),
    Bad("out_of_range", "increment-growth-below-one", at("solver.increment_growth", 0.5), "solver.increment_growth",
        "0.5", "must be >= 1"),
    Bad("out_of_range", "max-increment-factor-below-one", at("solver.max_increment_factor", 0.5),
        "solver.max_increment_factor", "0.5", "must be >= 1"),

    # ---------------------------------------------------------------- geometric nonsense
    Bad("geometry", "suspended-nucleus-as-large-as-cell", at("geometry.suspended.nucleus_diameter_um", 7.4),
        "geometry.suspended.nucleus_diameter_um", "7.4",
        "must be < geometry.suspended.cell_diameter_um = 7.4 (the nucleus must fit inside the cell)"),
    Bad("geometry", "suspended-cell-smaller-than-nucleus", at("geometry.suspended.cell_diameter_um", 2.5),
        "geometry.suspended.nucleus_diameter_um", "cell_diameter_um = 2.5", "the nucleus must fit inside the cell"),
    Bad("geometry", "adherent-nucleus-through-the-top", at("geometry.adherent.nucleus_center_height_um", 7.0),
        "geometry.adherent.nucleus_horizontal_axis_um", "centre at z = 7", "must fit inside the cap"),
    Bad("geometry", "adherent-cap-beyond-hemisphere", at("geometry.adherent.height_um", 12.0),
        "geometry.adherent.height_um", "12", "must be <= half of base_diameter_um = 10"),
    Bad("geometry", "flat-too-thin-for-nucleus", at("geometry.flat.thickness_um", 0.4),
        "geometry.flat.nucleus_height_um", "thickness_um = 0.4", "must be < thickness_um"),
    Bad("geometry", "flat-gap-pushes-nucleus-out", at("geometry.flat.nucleus_bottom_gap_um", 0.2),
        "geometry.flat.nucleus_height_um", "nucleus_height_um = 0.6", "must be < thickness_um = 0.5"),
    Bad("geometry", "flat-hexagon-narrower-than-nucleus", at("geometry.flat.edge_um", 5.0),
        "geometry.flat.nucleus_horizontal_axis_um", "9", "must be < 2 x the hexagon's inradius"),
    Bad("geometry", "dome-lower-than-flat", at("geometry.dome.height_increase", -0.2), "geometry.dome.height_increase",
        "-0.2", GT0),
    Bad("geometry", "dome-radius-beyond-hexagon", at("geometry.dome.dome_radius_um", 12.0),
        "geometry.dome.dome_radius_um", "12", "< the hexagon's inradius (10.8253"),
    Bad("geometry", "dome-radius-equal-to-nucleus-semi-axis", at("geometry.dome.dome_radius_um", 4.5),
        "geometry.dome.dome_radius_um", "4.5", "must be > the nucleus horizontal semi-axis (4.5"),
    Bad("geometry", "dome-radius-zero", at("geometry.dome.dome_radius_um", 0), "geometry.dome.dome_radius_um", "0", GT0),

    # ---------------------------------------------------------------- unknown model, case or variant names
    Bad("unknown_name", "model-in-models-list", {"models": ["suspended", "flat", "sphere"]}, "models[2]", "'sphere'",
        "must be one of 'suspended', 'adherent', 'flat', 'dome'"),
    Bad("unknown_name", "model-under-cases", at("cases.cube", {}), "cases.cube", "cube",
        "allowed keys here: suspended, adherent, flat, dome"),
    Bad("unknown_name", "adherent-has-no-tension", at("cases.adherent.tension", {"enabled": True}),
        "cases.adherent.tension", "tension", "allowed keys here: compression"),
    Bad("unknown_name", "suspended-has-no-biaxial", at("cases.suspended.biaxial", {"stretch_x": 0.05}),
        "cases.suspended.biaxial", "biaxial", "allowed keys here: compression, tension"),
    Bad("unknown_name", "dome-has-no-compression", at("cases.dome.compression", {}), "cases.dome.compression",
        "compression", "allowed keys here: shear"),
    Bad("unknown_name", "variant-entry", at("cases.suspended.compression.variants", ["hybrid", "no_XX"]),
        "cases.suspended.compression.variants[1]", "'no_XX'", "must be one of 'hybrid', 'no_AF', 'no_MT'"),
    Bad("unknown_name", "variant-misspelt", at("cases.flat.shear.variants", ["noAF"]), "cases.flat.shear.variants[0]",
        "'noAF'", "must be one of"),
    Bad("unknown_name", "study-run-unknown-model", study(runs=["cube/tension/hybrid"]), "studies.demo.runs[0]",
        "'cube/tension/hybrid'", "must be model/case/variant with model in suspended, adherent, flat, dome"),
    Bad("unknown_name", "study-run-unknown-variant", study(runs=[RUN, "suspended/tension/no_actin"]),
        "studies.demo.runs[1]", "'suspended/tension/no_actin'", "variant in hybrid, no_AF"),
    Bad("unknown_name", "study-run-adherent-tension", study(runs=["adherent/tension/hybrid"]), "studies.demo.runs[0]",
        "'adherent/tension/hybrid'", "model adherent has no case tension; its cases: compression"),
    Bad("unknown_name", "study-run-dome-compression", study(runs=["dome/compression/hybrid"]), "studies.demo.runs[0]",
        "'dome/compression/hybrid'", "its cases: shear"),
    Bad("unknown_name", "af-pairs-choice", at("topology.af_pairs", "some_pairs"), "topology.af_pairs",
        "'some_pairs'", "must be one of 'all_pairs', 'layers_and_verticals'"),
    Bad("unknown_name", "linear-solver-choice", at("solver.linear_solver", "mumps"), "solver.linear_solver",
        "'mumps'", "must be one of 'pardiso'"),
    Bad("unknown_name", "contact-update-choice", at("solver.contact_update", "semi_smooth"), "solver.contact_update",
        "'semi_smooth'", "must be one of 'passes', 'in_newton'"),
    Bad("unknown_name", "flat-compression-plates-choice", at("cases.flat.compression.plates", "glued"),
        "cases.flat.compression.plates", "'glued'", "must be one of 'bonded_bottom', 'sliding', 'contact'"),

    # ---------------------------------------------------------------- studies
    Bad("studies", "override-key-does-not-exist", study(overrides={"materials.nope": 1}),
        "studies.demo.overrides.materials.nope", "'materials.nope'", "not a config setting"),
    Bad("studies", "override-key-without-section", study(overrides={"shear_modulus_Pa": 100.0}),
        "studies.demo.overrides.shear_modulus_Pa", "'shear_modulus_Pa'",
        "did you mean materials.cortex.shear_modulus_Pa, materials.cytoplasm.shear_modulus_Pa"),
    Bad("studies", "override-a-section-not-a-setting", study(overrides={"materials.cytoplasm": {"shear_modulus_Pa": 1.0}}),
        "studies.demo.overrides.materials.cytoplasm", "'materials.cytoplasm'", "not a config setting"),
    Bad("studies", "sweep-key-does-not-exist", study(sweep={"key": "materials.nope", "values": [1]}),
        "studies.demo.sweep.key", "'materials.nope'", "not a config setting"),
    Bad("studies", "sweep-key-missing", study(sweep={"values": [1.0]}), "studies.demo.sweep.key", "missing",
        "this key is required here"),
    Bad("studies", "sweep-over-empty-list", study(sweep={"key": "mesh.size_factor", "values": []}),
        "studies.demo.sweep.values", "[]", "must list at least 1 entry"),
    Bad("studies", "sweep-repeated-value", study(sweep={"key": "mesh.size_factor", "values": [2.0, 2.0]}),
        "studies.demo.sweep.values", "[2.0, 2.0]", "must list each entry at most once"),
    Bad("studies", "sweep-value-out-of-range", study(sweep={"key": "mesh.size_factor", "values": [2.0, -1.0]}),
        "studies.demo.sweep.values", "-1.0", "gives an invalid config: mesh.size_factor: -1.0 -- must be > 0"),
    Bad("studies", "sweep-value-prestrain-out-of-range",
        study(sweep={"key": "materials.actin_filament.prestrain", "values": [0.0, -1.5]}),
        "studies.demo.sweep.values", "-1.5", "materials.actin_filament.prestrain: -1.5 -- must be > -1"),
    Bad("studies", "sweep-value-wrong-type", study(sweep={"key": "materials.cytoplasm.shear_modulus_Pa", "values": ["soft"]}),
        "studies.demo.sweep.values", "'soft'", "must be a number"),
    Bad("studies", "sweep-value-geometric-nonsense",
        study(sweep={"key": "geometry.suspended.cell_diameter_um", "values": [7.4, 2.0]}),
        "studies.demo.sweep.values", "2.0", "the nucleus must fit inside the cell"),
    Bad("studies", "override-value-out-of-range", study(overrides={"mesh.size_factor": 0}),
        "studies.demo.overrides.mesh.size_factor", "0", "gives an invalid config: mesh.size_factor: 0 -- must be > 0"),
    Bad("studies", "sweep-key-also-in-overrides",
        study(overrides={"mesh.size_factor": 2.0}, sweep={"key": "mesh.size_factor", "values": [1.0]}),
        "studies.demo.sweep.key", "'mesh.size_factor'", "is also in studies.demo.overrides; give it in one place"),
    Bad("studies", "invalid-study-name", {"studies": {"Mesh-Study": {"runs": [RUN]}}}, "studies.Mesh-Study",
        "'Mesh-Study'", "must be lowercase letters, digits and _, starting with a letter"),
    Bad("studies", "study-name-starting-with-digit", {"studies": {"2x_mesh": {"runs": [RUN]}}}, "studies.2x_mesh",
        "'2x_mesh'", "not a valid name here"),
    Bad("studies", "enabled-study-without-runs", {"studies": {"demo": {"sweep": {"key": "mesh.size_factor", "values": [2.0]}}}},
        "studies.demo.runs", "[]", "an enabled study needs at least one model/case/variant"),
    Bad("studies", "study-overrides-studies", study(overrides={"studies.other.enabled": False}),
        "studies.demo.overrides.studies.other.enabled", "'studies.other.enabled'", "a study cannot change studies"),
    Bad("studies", "study-overrides-validation", study(overrides={"validation.default_relative_tolerance": 0.2}),
        "studies.demo.overrides.validation.default_relative_tolerance", "'validation.default_relative_tolerance'",
        "a study cannot change validation; give a setting of models, geometry, materials"),
    Bad("studies", "study-sweeps-validation", study(sweep={"key": "validation.several_times_factor", "values": [2.0, 3.0]}),
        "studies.demo.sweep.key", "'validation.several_times_factor'", "a study cannot change validation"),
    Bad("studies", "mesh-convergence-study-must-sweep-size-factor",
        {"studies": {"mesh_convergence": {"runs": [RUN], "sweep": {"key": "materials.cytoplasm.shear_modulus_Pa",
                                                                     "values": [85.0, 170.0]}}}},
        "studies.mesh_convergence.sweep.key", "'materials.cytoplasm.shear_modulus_Pa'", "must sweep mesh.size_factor"),

    # ---------------------------------------------------------------- validation
    Bad("validation", "tolerance-id-typo", {"validation": {"tolerances": {"tens_aera": {"relative": 0.1, "reason": "r"}}}},
        "validation.tolerances.tens_aera", "tens_aera", "did you mean tens_area?"),
    Bad("validation", "tolerance-id-unknown", {"validation": {"tolerances": {"cell_volume": {"relative": 0.1, "reason": "r"}}}},
        "validation.tolerances.cell_volume", "cell_volume", "ids of the paper targets: nuc_eps1_susp_comp"),
    Bad("validation", "tolerance-id-bad-name", {"validation": {"tolerances": {"Tens-Area": {"relative": 0.1, "reason": "r"}}}},
        "validation.tolerances.Tens-Area", "'Tens-Area'", "must be a target id"),
    Bad("validation", "required-id-unknown", {"validation": {"required": ["consistency_all_runs_converged", "nope"]}},
        "validation.required[1]", "'nope'", "not a validation row id: give a paper target id"),
    Bad("validation", "required-stiffening-bad-variant", {"validation": {"required": ["stiffening_suspended_tension_noAF"]}},
        "validation.required[0]", "'stiffening_suspended_tension_noAF'", "stiffening_{model}_{case}_{variant}"),
    Bad("validation", "tolerance-relative-zero", tolerance(relative=0, reason="r"),
        "validation.tolerances.tens_area.relative", "0", GT0),
    Bad("validation", "tolerance-absolute-negative", tolerance(absolute=-1.0, reason="r"),
        "validation.tolerances.tens_area.absolute", "-1.0", GT0),
    Bad("validation", "tolerance-relative-too-large", tolerance(relative=20, reason="r"),
        "validation.tolerances.tens_area.relative", "20", "must be <= 10"),
    Bad("validation", "tolerance-without-reason", tolerance(relative=0.1), "validation.tolerances.tens_area.reason",
        "missing", "this key is required here"),
    Bad("validation", "default-tolerance-zero", at("validation.default_relative_tolerance", 0),
        "validation.default_relative_tolerance", "0", GT0),
    Bad("validation", "several-times-below-one", at("validation.several_times_factor", 0.5),
        "validation.several_times_factor", "0.5", "must be >= 1"),

    # ---------------------------------------------------------------- YAML files through load_config
    Bad("yaml_file", "negative-modulus", "materials:\n  cytoplasm:\n    shear_modulus_Pa: -170\n",
        "materials.cytoplasm.shear_modulus_Pa", "-170", GT0),
    Bad("yaml_file", "exponent-number-out-of-range", "materials:\n  microtubule:\n    youngs_modulus_Pa: -1.2e9\n",
        "materials.microtubule.youngs_modulus_Pa", "-1200000000.0", GT0),
    Bad("yaml_file", "length-with-unit-text", "geometry:\n  suspended:\n    cell_diameter_um: 7.4 um\n",
        "geometry.suspended.cell_diameter_um", "'7.4 um'", "must be a number"),
    Bad("yaml_file", "models-as-text-not-list", "models: suspended, flat\n", "models", "'suspended, flat'",
        "must be a list"),
    Bad("yaml_file", "top-level-list", "- models\n- mesh\n", "<top level>", "[models, mesh]",
        "must be a mapping of keys to values"),
    Bad("yaml_file", "bad-study-sweep-key",
        "studies:\n  bad:\n    runs: [suspended/tension/hybrid]\n    sweep: {key: materials.nope, values: [1]}\n",
        "studies.bad.sweep.key", "'materials.nope'", "not a config setting"),
]


def _problems(case: Bad, tmp_path) -> tuple[list[str], str]:
    if isinstance(case.config, str):
        path = tmp_path / "bad.yaml"
        path.write_text(case.config, encoding="utf-8")
        with pytest.raises(ConfigError) as info:
            load_config(path)
        assert str(path) in str(info.value), "the message must name the file"
    else:
        with pytest.raises(ConfigError) as info:
            validate_config(case.config)
    return info.value.problems, str(info.value)


@pytest.mark.parametrize("case", [pytest.param(c, id=f"{c.category}-{c.id}") for c in CATALOGUE])
def test_bad_config_is_rejected_naming_key_value_and_what_is_allowed(case, tmp_path):
    problems, text = _problems(case, tmp_path)
    lines = [p for p in problems if p.startswith(case.key + ":") or p.startswith(case.key + " --")]
    assert lines, f"no problem line starts with {case.key!r}: {problems}"
    line = next((p for p in lines if case.value in p and case.hint in p), None)
    assert line is not None, f"no line for {case.key} shows {case.value!r} and {case.hint!r}: {lines}"
    assert line in text  # the user sees it in the exception's message


def test_catalogue_is_complete():
    ids = [f"{c.category}-{c.id}" for c in CATALOGUE]
    assert len(ids) == len(set(ids)), "duplicate case ids"
    counts = Counter(c.category for c in CATALOGUE)
    minimum = {"unknown_key": 7, "wrong_type": 4, "out_of_range": 15, "geometry": 6, "unknown_name": 5,
               "studies": 7, "validation": 3, "yaml_file": 3}
    assert all(counts[k] >= n for k, n in minimum.items()), counts
    assert sum(counts.values()) >= 30


def test_every_problem_of_one_config_is_listed_at_once():
    """Problems of different categories are reported together, not one per attempt."""
    bad = {"meshh": 1, "materials": {"cortex": {"thickness_um": 0}}, "geometry": {"dome": {"dome_radius_um": 12.0}},
           "studies": {"demo": {"runs": ["adherent/tension/hybrid"]}}, "validation": {"required": ["nope"]}}
    with pytest.raises(ConfigError) as info:
        validate_config(bad)
    heads = sorted(p.split(":")[0] for p in info.value.problems)
    assert heads == ["geometry.dome.dome_radius_um", "materials.cortex.thickness_um", "meshh",
                     "studies.demo.runs[0]", "validation.required[0]"], info.value.problems


def test_a_main_config_problem_is_not_repeated_for_every_study_point():
    bad = {"mesh": {"nope": 1},
           "studies": {"demo": {"runs": [RUN], "sweep": {"key": "mesh.size_factor", "values": [1.0, 2.0]}}}}
    with pytest.raises(ConfigError) as info:
        validate_config(bad)
    assert info.value.problems == [
        "mesh.nope: unknown key -- allowed keys here: order, seed, size_factor, monolayer_size_factor, curvature_elements, "
            "suspended, "
        "adherent, slab"]


# -------------------------------------------------------------------- experimental-curve files
HEADER = {"source": "Example et al. 2000", "figure": "Fig. 1a", "digitised_by": "test", "model": "suspended",
          "case": "compression", "D_exp_um": "15.5", "deformation_definition": "plate travel / diameter"}
GOOD_TABLE = "deformation_1,force_pN\n0.0,0\n0.1,50\n0.2,120\n"

CSV_CASES = [
    pytest.param({}, "deformation_1\n0.0\n0.1\n", ["missing force column", "force_pN, force_nN, force_uN"],
                 id="missing-force-column"),
    pytest.param({}, "force_pN\n0\n50\n", ["missing column 'deformation_1'", "dimensionless deformation"],
                 id="missing-deformation-column"),
    pytest.param({}, "deformation_1,force_N\n0.0,0\n0.1,5e-11\n",
                 ["column 'force_N' has no recognised force unit", "pN, nN, uN"], id="force-in-newton"),
    pytest.param({}, "deformation_percent,force_pN\n0,0\n10,50\n",
                 ["column 'deformation_percent' is not allowed", "dimensionless fraction", "deformation_1"],
                 id="deformation-in-percent"),
    pytest.param({}, "deformation_1,force_pN\n0.0,0\n0.2,50\n0.1,120\n",
                 ["deformation decreases to '0.1' after '0.2'", "strictly increasing"], id="non-monotonic-deformation"),
    pytest.param({"D_exp_um": None}, GOOD_TABLE, ["missing header key(s) D_exp_um", "# D_exp_um: ..."],
                 id="missing-D_exp_um"),
    pytest.param({"D_exp_um": "15.5 um"}, GOOD_TABLE, ["'D_exp_um' is '15.5 um'", "must be a positive number"],
                 id="D_exp_um-with-unit-text"),
    pytest.param({}, "deformation_1,force_pN\n0.0,0\n0.5,50\n1.2,120\n", ["reaches 1.2", "must be < 1"],
                 id="compression-beyond-100pct"),
]


@pytest.mark.parametrize("header, table, expected", CSV_CASES)
def test_bad_experimental_curve_is_rejected(header, table, expected, tmp_path):
    fields = {**HEADER, **header}
    path = tmp_path / "curve.csv"
    path.write_text("".join(f"# {k}: {v}\n" for k, v in fields.items() if v is not None) + table, encoding="utf-8")
    with pytest.raises(ExperimentalCurveError) as info:
        load_experimental_curve(path)
    text = str(info.value)
    assert text.startswith(str(path)), text
    for part in expected:
        assert part in text, text


def test_good_experimental_curve_loads(tmp_path):
    """The cases above differ from a valid file only in the broken part."""
    path = tmp_path / "curve.csv"
    path.write_text("".join(f"# {k}: {v}\n" for k, v in HEADER.items()) + GOOD_TABLE, encoding="utf-8")
    assert list(load_experimental_curve(path).force_pN) == [0.0, 50.0, 120.0]


# -------------------------------------------------------------------- command-line arguments
def _cli(argv, capsys) -> tuple[int, str, str]:
    try:
        status = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse rejects the argument
        status = exc.code
    out = capsys.readouterr()
    return status, out.out, out.err


@pytest.fixture
def cfg_file(repo):
    return repo / "config" / "config.yaml"


@pytest.fixture
def dummy(tmp_path):
    """Paths of a mesh, topology and run folder that do not exist (nothing may read or write them)."""
    return {"mesh": tmp_path / "none.npz", "topology": tmp_path / "none.json", "out": tmp_path / "run"}


CLI_CASES = [
    pytest.param(lambda c, d: ["frobnicate"], ["invalid choice: 'frobnicate'", "check-config", "solve"],
                 id="unknown-command"),
    pytest.param(lambda c, d: ["topology", "--config", c, "--model", "cube", "--out-json", d["topology"],
                               "--out-png", d["out"]], ["argument --model", "'cube'", "suspended", "dome"],
                 id="model-cube"),
    pytest.param(lambda c, d: ["solve", "--config", c, "--model", "flat", "--case", "bend", "--variant", "hybrid",
                               "--mesh", d["mesh"], "--topology", d["topology"], "--out-dir", d["out"]],
                 ["argument --case", "'bend'", "compression", "tension", "shear"], id="case-bend"),
    pytest.param(lambda c, d: ["solve", "--config", c, "--model", "flat", "--case", "shear", "--variant", "no_XX",
                               "--mesh", d["mesh"], "--topology", d["topology"], "--out-dir", d["out"]],
                 ["argument --variant", "'no_XX'", "no_CSK"], id="variant-unknown"),
    pytest.param(lambda c, d: ["check-config"], ["the following arguments are required: --config"],
                 id="config-option-missing"),
    pytest.param(lambda c, d: ["check-config", "--config", d["out"] / "nope.yaml"],
                 ["config file", "nope.yaml", "cannot be read", "give an existing YAML file"], id="config-file-missing"),
    pytest.param(lambda c, d: ["check-config", "--config", c, "--set", "mesh.size_factor"],
                 ["--set 'mesh.size_factor'", "not of the form key.path=value"], id="set-without-equals"),
    pytest.param(lambda c, d: ["check-config", "--config", c, "--set", "mesh.nope=1"],
                 ["mesh.nope: unknown key -- allowed keys here: order, seed, size_factor, monolayer_size_factor"], id="set-unknown-key"),
    pytest.param(lambda c, d: ["check-config", "--config", c, "--set", "mesh.size_factor=[2"],
                 ["mesh.size_factor: '[2' -- not a valid YAML value"], id="set-broken-yaml-value"),
    pytest.param(lambda c, d: ["check-config", "--config", c, "--set", "mesh.size_factor.fine=1"],
                 ["mesh.size_factor: 1.0 -- is a value, not a section; cannot set mesh.size_factor.fine"],
                 id="set-below-a-value"),
    pytest.param(lambda c, d: ["check-config", "--config", c, "--set", "materials.microtubule.poisson_ratio=0.5"],
                 ["materials.microtubule.poisson_ratio: 0.5 -- must be < 0.5"], id="set-out-of-range"),
    pytest.param(lambda c, d: ["solve", "--config", c, "--model", "adherent", "--case", "tension", "--variant",
                               "hybrid", "--mesh", d["mesh"], "--topology", d["topology"], "--out-dir", d["out"]],
                 ["model 'adherent' has no case 'tension'", "its cases: compression"], id="solve-case-model-lacks"),
    pytest.param(lambda c, d: ["solve", "--config", c, "--model", "dome", "--case", "shear", "--variant", "hybrid",
                               "--mesh", d["mesh"], "--topology", d["topology"], "--out-dir", d["out"]],
                 ["dome/shear reads other runs: give --input-run shear_reference=<flat/shear/hybrid status.json>"],
                 id="solve-dome-without-its-input-run"),
    pytest.param(lambda c, d: ["solve", "--config", c, "--model", "dome", "--case", "biaxial", "--variant", "hybrid",
                               "--mesh", d["mesh"], "--topology", d["topology"], "--out-dir", d["out"],
                               "--input-run", f"shear_reference={d['mesh']}"],
                 ["--input-run shear_reference: dome/biaxial reads no other run"],
                 id="solve-dome-biaxial-with-an-input-run"),
    pytest.param(lambda c, d: ["solve", "--config", c, "--model", "dome", "--case", "shear", "--variant", "hybrid",
                               "--mesh", d["mesh"], "--topology", d["topology"], "--out-dir", d["out"],
                               "--input-run", str(d["mesh"])],
                 ["give NAME=RUN_JSON"], id="solve-input-run-without-name"),
    pytest.param(lambda c, d: ["collect-runs", "--runs", d["out"] / "status.json", "--out-csv", d["out"] / "s.csv"],
                 ["--runs: 1 file(s) do not exist", "status.json"], id="collect-runs-missing-status"),
    pytest.param(lambda c, d: ["collect-study", "--config", c, "--study", "nope", "--point-summaries", d["mesh"],
                               "--out-csv", d["out"] / "a.csv", "--out-changes-csv", d["out"] / "b.csv",
                               "--out-png", d["out"] / "c.png"],
                 ["--study 'nope': not a study of the config", "mesh_convergence"], id="collect-study-unknown-study"),
]


@pytest.mark.parametrize("make_argv, expected", CLI_CASES)
def test_bad_argument_exits_2_naming_it(make_argv, expected, cfg_file, dummy, capsys):
    status, out, err = _cli(make_argv(cfg_file, dummy), capsys)
    assert status == 2, (status, err)
    assert out == "" and "Traceback" not in err
    for part in expected:
        assert part in err, err
    assert err.count("unknown key") <= 1, "one problem is reported once, not per study point"
    assert not dummy["out"].exists(), "nothing is written for a rejected command"


@pytest.mark.parametrize("text, expected", [
    pytest.param("mesh: [unclosed\n", ["not valid YAML", "line 1"], id="broken-yaml"),
    pytest.param("- models\n", ["<top level>: [models] -- must be a mapping of keys to values"], id="top-level-list"),
    pytest.param("mesh:\n  order: 3\n", ["mesh.order: 3 -- must be one of 1, 2"], id="bad-value"),
])
def test_check_config_of_an_invalid_file_exits_2(text, expected, tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    status, out, err = _cli(["check-config", "--config", path], capsys)
    assert status == 2 and out == ""
    assert str(path) in err
    for part in expected:
        assert part in err, err


def test_solve_rejects_the_case_before_reading_the_mesh(cfg_file, tmp_path, capsys):
    """The mesh and topology given exist but are garbage: a case check after reading them would fail differently."""
    mesh, topo = tmp_path / "mesh.npz", tmp_path / "topo.json"
    mesh.write_bytes(b"not a mesh")
    topo.write_text("not json")
    status, out, err = _cli(["solve", "--config", cfg_file, "--model", "adherent", "--case", "tension", "--variant",
                             "no_MT", "--mesh", mesh, "--topology", topo, "--out-dir", tmp_path / "run"], capsys)
    assert status == 2
    assert "model 'adherent' has no case 'tension'; its cases: compression" in err
    assert "Traceback" not in err and not (tmp_path / "run").exists()


def test_cli_as_a_module_exits_2():
    res = subprocess.run([sys.executable, "-m", "endopipe.cli", "topology", "--model", "cube"],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "argument --model" in res.stderr


# -------------------------------------------------------------------- the Snakemake workflow
@pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed")
def test_workflow_rejects_a_bad_study_before_any_job(repo):
    res = subprocess.run(
        [sys.executable, "-m", "snakemake", "--dry-run", "--cores", "1", "--config",
         "studies={bad: {runs: [suspended/tension/hybrid], sweep: {key: materials.nope, values: [1]}}}"],
        cwd=repo, capture_output=True, text=True, timeout=300)
    text = res.stdout + res.stderr
    assert res.returncode != 0, text
    assert "studies.bad.sweep.key: 'materials.nope'" in text and "not a config setting" in text
    assert "Job stats" not in text
