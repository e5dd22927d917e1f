"""Config schema, defaults and error messages (endopipe.config)."""
import copy
import os

import jsonschema
import pytest
import yaml

from endopipe.frame import geometry
from endopipe.config import (ConfigError, apply_overrides, load_config, load_schema, parse_override,
                             validate_config)


def _walk(schema, path="", overrides=None):
    """Yield (path, subschema, the section it overrides or None) for every object and leaf of the
    schema; below an object marked x-overrides (a case's own solver settings) its leaves take
    their defaults from that section."""
    yield path, schema, overrides
    overrides = schema.get("x-overrides", overrides)
    for key, sub in schema.get("properties", {}).items():
        yield from _walk(sub, f"{path}.{key}" if path else key, overrides)


def test_schema_is_valid_draft_2020_12():
    schema = load_schema()
    assert schema["$schema"].endswith("2020-12/schema")
    jsonschema.Draft202012Validator.check_schema(schema)


def test_every_object_closed_every_leaf_documented_with_default_and_bounds():
    schema = load_schema()
    for path, sub, overrides in _walk(schema):
        if sub.get("type") == "object":
            if "x-free-mapping" in sub:  # study overrides: dotted keys, checked against the schema's leaves
                continue
            assert sub.get("additionalProperties") is False, f"{path or 'top'} must forbid unknown keys"
            continue
        assert sub.get("description"), f"{path}: no description"
        if overrides:  # a key left out is the section's: no default of its own, the section's leaf has one
            assert "default" not in sub, f"{path}: a default would override {overrides} in every case"
            assert "default" in schema["properties"][overrides]["properties"][path.rsplit(".", 1)[1]], path
        else:
            assert "default" in sub, f"{path}: no default"
        if sub.get("type") in ("number", "integer"):
            assert "enum" in sub or ({"minimum", "exclusiveMinimum"} & set(sub)), f"{path}: no lower bound"


def test_workflow_schema_is_a_relative_link_to_the_package_schema(repo):
    link = repo / "workflow" / "schemas" / "config.schema.yaml"
    assert link.is_symlink() and not os.path.isabs(os.readlink(link))
    assert link.resolve() == (repo / "src" / "endopipe" / "schemas" / "config.schema.yaml").resolve()


def test_model_names_agree_with_geometry():
    from endopipe.cli import MODELS

    enum = load_schema()["properties"]["models"]["items"]["enum"]
    assert tuple(enum) == MODELS and MODELS[:4] == geometry.CELL_MODELS


def test_empty_config_gets_every_default():
    cfg = validate_config({})
    assert cfg["models"] == ["suspended", "adherent", "flat", "dome"]
    assert cfg["geometry"]["suspended"] == {"cell_diameter_um": 7.4, "nucleus_diameter_um": 3.0}
    assert cfg["geometry"]["dome"]["profile"] == "cosine_squared"
    assert cfg["materials"]["actin_filament"]["prestrain"] == -0.24
    assert cfg["materials"]["membrane"]["shear_modulus_Pa"] == 0.33e6
    assert cfg["mesh"] == {**cfg["mesh"], "order": 2, "seed": 0, "size_factor": 1.0}
    assert cfg["topology"]["af_nucleus_clearance_um"] == 0.0


def test_partial_section_is_completed_and_input_not_modified():
    raw = {"geometry": {"suspended": {"cell_diameter_um": 8.0}}}
    before = copy.deepcopy(raw)
    cfg = validate_config(raw)
    assert raw == before
    assert cfg["geometry"]["suspended"] == {"cell_diameter_um": 8.0, "nucleus_diameter_um": 3.0}
    assert cfg["geometry"]["flat"]["edge_um"] == 12.5


def test_shipped_configs_validate(repo, raw_default_config):
    default = load_config(repo / "config" / "config.yaml")
    bare = validate_config({})
    # config/config.yaml holds the schema defaults, plus the paper's studies and tolerances
    assert {k: v for k, v in default.items() if k not in ("studies", "validation")} == \
        {k: v for k, v in bare.items() if k not in ("studies", "validation")}, "config/config.yaml must hold the schema defaults"
    assert bare["studies"] == {} and set(default["studies"]) >= {"mesh_convergence"}
    assert default["validation"]["tolerances"] and bare["validation"]["tolerances"] == {}
    ci = load_config(repo / "config" / "ci.yaml")
    assert ci["models"] == [*default["models"], "monolayer"]  # the CI also runs the 7-cell monolayer
    assert 2.0 <= ci["mesh"]["size_factor"] <= 2.5


def test_default_config_is_explicit(raw_default_config):
    """Every key of the schema is written out in config/config.yaml."""
    def keys(d, p=""):
        return {f"{p}{k}" for k, v in d.items()} | {x for k, v in d.items() if isinstance(v, dict)
                                                    for x in keys(v, f"{p}{k}.")}

    def settings(d):  # user-named maps (studies, tolerances, expected failures) are content, not settings
        return {k for k in keys(d) if not k.startswith(("studies.", "validation.tolerances.",
                                                         "validation.expected_failures."))}
    assert settings(raw_default_config) == settings(validate_config({}))


def test_paper_derived_geometry_builds(default_config):
    for model in default_config["models"]:
        g = geometry.build_geometry(model, default_config["geometry"])
        assert g.cytoplasm_volume_um3 > 0


BAD = [
    ({"materials": {"cytoplasm": {"shear_modulus_Pa": -170}}}, "materials.cytoplasm.shear_modulus_Pa: -170 -- must be > 0"),
    ({"materials": {"actin_filament": {"prestrain": -1.5}}},
     "materials.actin_filament.prestrain: -1.5 -- must be > -1 (a prestrain of -100% or less is not a strain)"),
    ({"mesh": {"size_factor": 0}}, "mesh.size_factor: 0 -- must be > 0"),
    ({"mesh": {"order": 3}}, "mesh.order: 3 -- must be one of 1, 2"),
    ({"models": ["suspended", "cube"]}, "models[1]: 'cube' -- must be one of 'suspended', 'adherent', 'flat', 'dome'"),
    ({"models": []}, "models: [] -- must list at least 1 entry"),
    ({"models": ["flat", "flat"]}, "models: [flat, flat] -- must list each entry at most once"),
    ({"solver": {"tol": 1}}, "solver.tol: unknown key -- allowed keys here: linear_solver, linear_forcing, correction_estimate, residual_rtol, increment_rtol, mt_stabilization_pN_per_um, sphere_tilt_stabilization_pN_per_um, truss_slack_smoothing_strain, max_iterations, easy_iterations, hard_iterations, increment_growth, grow_after_bonding, max_increment_factor, contact_releases_per_increment, contact_pass_rtol, contact, contact_penalty_factor, contact_penalty_smoothing_um, contact_penetration_tol_um, contact_update, contact_update_on_cycle, contact_update_rtol, contact_update_max_in_newton, contact_status_rounds, predictor"),
    ({"load": {}}, "load: unknown key -- allowed keys here: results_root, models, geometry, materials, mesh, topology, cases, solver, output, resources, studies, validation"),
    ({"geometry": {"suspended": {"cell_diamter_um": 7.4}}},
     "geometry.suspended.cell_diamter_um: unknown key -- allowed keys here: cell_diameter_um, nucleus_diameter_um"),
    ({"geometry": {"flat": {"edge_um": "long"}}}, "geometry.flat.edge_um: 'long' -- must be a number"),
    ({"geometry": "sphere"}, "geometry: 'sphere' -- must be a mapping of keys to values"),
    ({"mesh": {"seed": 1.5}}, "mesh.seed: 1.5 -- must be an integer"),
    ({"geometry": {"suspended": {"nucleus_diameter_um": 8.0}}}, "geometry.suspended.nucleus_diameter_um: 8"),
    ({"geometry": {"adherent": {"nucleus_center_height_um": 1.5}}}, "geometry.adherent.nucleus_center_height_um: 1.5"),
    ({"geometry": {"adherent": {"nucleus_horizontal_axis_um": 19.0}}}, "geometry.adherent.nucleus_horizontal_axis_um: 19"),
    ({"geometry": {"flat": {"nucleus_height_um": 0.5}}}, "geometry.flat.nucleus_height_um: 0.5"),
    ({"geometry": {"flat": {"nucleus_horizontal_axis_um": 22.0}}}, "geometry.flat.nucleus_horizontal_axis_um: 22"),
    ({"geometry": {"dome": {"dome_radius_um": 11.0}}}, "geometry.dome.dome_radius_um: 11"),
    ({"geometry": {"dome": {"dome_radius_um": 4.0}}}, "geometry.dome.dome_radius_um: 4"),
    ({"geometry": {"dome": {"height_increase": 0}}}, "geometry.dome.height_increase: 0 -- must be > 0"),
    ({"materials": {"microtubule": {"inner_diameter_um": 0.03}}}, "materials.microtubule.inner_diameter_um: 0.03 -- must be <"),
]


@pytest.mark.parametrize("bad, expected", BAD, ids=[b[1].split(":")[0] for b in BAD])
def test_bad_config_names_the_full_key(bad, expected):
    with pytest.raises(ConfigError) as info:
        validate_config(bad)
    problems = info.value.problems
    assert any(p.startswith(expected) for p in problems), problems
    # one problem each, except that a nucleus too wide for the flat cell is too wide for the dome too
    assert len(problems) == 1 or all(p.startswith(("geometry.flat", "geometry.dome")) for p in problems), problems


def test_every_problem_is_listed_at_once():
    bad = {"mesh": {"size_factor": -1, "order": 5}, "materials": {"nucleus": {"bulk_modulus_Pa": 0}}, "extra": 1}
    with pytest.raises(ConfigError) as info:
        validate_config(bad)
    assert len(info.value.problems) == 4
    text = str(info.value)
    for key in ("mesh.size_factor", "mesh.order", "materials.nucleus.bulk_modulus_Pa", "extra: unknown key"):
        assert key in text


def test_numbers_written_as_text_are_read_as_numbers():
    """YAML 1.1 reads 1e9 as text, and snakemake --config passes strings: both are numbers here."""
    cfg = validate_config({"materials": {"microtubule": {"youngs_modulus_Pa": "1e9"}}, "mesh": {"order": "1"}})
    assert cfg["materials"]["microtubule"]["youngs_modulus_Pa"] == 1e9
    assert cfg["mesh"]["order"] == 1 and isinstance(cfg["mesh"]["order"], int)


def test_overrides_and_load_config(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump({"mesh": {"size_factor": 2.0}}))
    key, value = parse_override("geometry.flat.thickness_um=0.6")
    assert (key, value) == ("geometry.flat.thickness_um", 0.6)
    cfg = load_config(path, {key: value, "models": ["flat"]})
    assert cfg["mesh"]["size_factor"] == 2.0 and cfg["geometry"]["flat"]["thickness_um"] == 0.6
    assert cfg["models"] == ["flat"]
    with pytest.raises(ConfigError, match="mesh.size_factor: 1 -- is a value"):
        apply_overrides({"mesh": {"size_factor": 1}}, {"mesh.size_factor.x": 1})
    with pytest.raises(ConfigError, match="key.path=value"):
        parse_override("mesh.size_factor")


def test_missing_or_broken_file(tmp_path):
    with pytest.raises(ConfigError, match="cannot be read"):
        load_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("mesh: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(bad)


@pytest.mark.parametrize("root", ["../elsewhere", "/abs/path", "results/", ""])
def test_results_root_must_be_a_relative_folder(root):
    """results_root stays inside the workflow folder, so a config cannot write outside it."""
    with pytest.raises(ConfigError) as info:
        validate_config({"results_root": root})
    assert any(p.startswith("results_root:") for p in info.value.problems)


def test_study_trees_live_under_the_results_root():
    from endopipe.config.studies import expand_studies

    cfg = validate_config({"results_root": "results/mine", "studies": {
        "g": {"runs": ["flat/shear/hybrid"], "sweep": {"key": "materials.cytoplasm.shear_modulus_Pa", "values": [85.0, 170.0]}}}})
    points = expand_studies(cfg)
    assert [p.root for p in points] == ["results/mine/studies/g/shear_modulus_Pa_85.0", "results/mine"]
