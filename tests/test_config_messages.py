"""What a user is told about a config, and where study points and reruns come from.

Study points are compared by value (an int and the equal float are one point, with one folder
name); a typo in a study's keys gets a "did you mean"; an invalid Snakemake config names the
file (or --config) each bad key is set in; `endopipe check-config` resolves a file as Snakemake
does (over config/config.yaml); the rules' rerun triggers are short digests, and a changed mesh
key reruns the mesh rule but not the topology rule.
"""
from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys

import pytest
import yaml

from endopipe.cli import main
from endopipe.config import (ConfigError, canonical_json, config_digest, merge_configs, origin_hint,
                             validate_config)
from endopipe.config.studies import expand_studies, point_name

needs_snakemake = pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed")

G = "materials.cytoplasm.shear_modulus_Pa"


def _snakemake(cwd, *args, timeout=300):
    return subprocess.run([sys.executable, "-m", "snakemake", "--cores", "1", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


# -------------------------------------------------------------------- 1. points compared by value
def test_an_int_sweep_value_is_the_same_point_as_the_equal_float():
    points = {}
    for values in ([170, 340], [170.0, 340.0]):
        cfg = validate_config({"studies": {"g": {"runs": ["flat/shear/hybrid"], "sweep": {"key": G, "values": values}}}})
        points[type(values[0])] = [(p.name, p.root) for p in expand_studies(cfg)]
    # 170 is the main config's value: that point reads results/, whichever way it is written
    assert points[int] == points[float] == [("shear_modulus_Pa_170.0", "results"),
                                            ("shear_modulus_Pa_340.0", "results/studies/g/shear_modulus_Pa_340.0")]


def test_points_with_equal_values_of_different_types_share_one_tree():
    cfg = validate_config({"studies": {
        "a": {"runs": ["flat/shear/hybrid"], "overrides": {"mesh.size_factor": 2.0, G: 85.0}},
        "b": {"runs": ["flat/shear/no_CSK"], "overrides": {"mesh.size_factor": 2, G: 85}}}})
    a, b = expand_studies(cfg)
    assert a.root == b.root == "results/studies/a/base"
    assert canonical_json({"x": [2, True]}) == canonical_json({"x": [2.0, True]}) != canonical_json({"x": [2.0, 1]})


READINGS = ["default", "mt_single_beam", "mt_shortest_route", "fa_prism_proportions", "axis_along_diameter", "af_36",
            "actin_first", "diameter_and_prism"]


def test_point_folder_names_by_value_and_the_default_studies_keep_theirs(default_config):
    assert point_name(G, 170) == point_name(G, 170.0) == "shear_modulus_Pa_170.0"
    n = "cases.suspended.compression.n_increments"  # an integer setting keeps integer names
    assert point_name(n, 10) == point_name(n, 10.0) == "n_increments_10"
    assert point_name("topology.af_pairs", "all_pairs") == "af_pairs_all_pairs"
    names = {p.study: [] for p in expand_studies(default_config)}
    for p in expand_studies(default_config):
        names[p.study].append(p.name)
    assert names == {
        "mesh_convergence": ["size_factor_2.0", "size_factor_1.0"],
        "flat_shear_cytoplasm_modulus": ["shear_modulus_Pa_12.5", "shear_modulus_Pa_42.5", "shear_modulus_Pa_85.0",
                                         "shear_modulus_Pa_170.0"],
        "af_prestrain": ["prestrain_0.0", "prestrain_-0.08", "prestrain_-0.16", "prestrain_-0.24"],
        "load_steps": ["n_increments_10", "n_increments_20", "n_increments_40"],
        "flat_compression_faces": ["plates_bonded_bottom", "plates_sliding"],
        "flat_shear_top_face": ["top_face_x_increment", "top_face_rigid_increment", "top_face_x_total"],
        "readings_tension": READINGS,
        "readings_compression": READINGS + ["frictionless_pole_pinned", "frictionless_pole_free", "held_plates_pole_free"],
        "flat_compression_membrane": ["shear_modulus_Pa_33.0", "shear_modulus_Pa_3300.0", "shear_modulus_Pa_330000.0"],
        "biaxial_strain": ["strain_3pct", "strain_5pct", "strain_7pct", "strain_10pct"],
        "biaxial_ratio": ["equibiaxial", "half", "uniaxial"],
        "compression_as_stretch": ["bonded_bottom", "sliding", "sliding_soft_membrane"],
        "biaxial_moduli": ["default", "moduli_x0.5", "moduli_x2", "nucleus_ratio_x0.5", "nucleus_ratio_x2"],
    }


def test_int_and_float_of_one_value_in_one_sweep_are_rejected():
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"g": {"runs": ["flat/shear/hybrid"], "sweep": {"key": G, "values": [85, 85.0]}}}})
    assert any(p.startswith("studies.g.sweep.values") for p in info.value.problems), info.value.problems


# -------------------------------------------------------------------- 2. typos in a study's keys
@pytest.mark.parametrize("where, typo, meant", [
    ("overrides", "materials.cytoplasm.shear_modulus_Pas", G),
    ("overrides", "materials.cytoplsm.shear_modulus_Pa", G),
    ("overrides", "cases.suspended.compresion.n_increments", "cases.suspended.compression.n_increments"),
    ("sweep", "mesh.size_factr", "mesh.size_factor"),
])
def test_a_typo_in_a_study_key_gets_did_you_mean_naming_the_study(where, typo, meant):
    spec = {"runs": ["suspended/tension/hybrid"]}
    spec.update({"overrides": {typo: 1.0}} if where == "overrides" else {"sweep": {"key": typo, "values": [1.0]}})
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"soft_cell": spec}})
    (line,) = info.value.problems
    key = f"studies.soft_cell.overrides.{typo}" if where == "overrides" else "studies.soft_cell.sweep.key"
    assert line.startswith(f"{key}: {typo!r} -- not a config setting of study soft_cell"), line
    assert line.endswith(f"; did you mean {meant}?"), line


def test_a_section_given_as_a_study_key_names_a_setting_of_it():
    with pytest.raises(ConfigError) as info:
        validate_config({"studies": {"s": {"runs": ["suspended/tension/hybrid"],
                                           "overrides": {"materials.cytoplasm": 1.0}}}})
    assert "it is a section: give one of its settings, e.g. materials.cytoplasm." in info.value.problems[0]


# -------------------------------------------------------------------- 3. the file a bad key comes from
def _error(cfg_layers):
    merged = merge_configs(*(layer for _, layer in cfg_layers))
    with pytest.raises(ConfigError) as info:
        validate_config(merged, layers=cfg_layers)
    return info.value


def test_origin_of_each_bad_key():
    layers = [("config/config.yaml", {"mesh": {"size_factor": 1.0}, "geometry": {"suspended": {"nucleus_diameter_um": 3.0}}}),
              ("my.yaml", {"mesh": {"size_factr": 2}, "geometry": {"suspended": {"cell_diameter_um": 2.5}},
                           "studies": {"s": {"runs": ["adherent/tension/hybrid"]}}}),
              ("--config", {"models": ["suspended", "cube"], "mesh": {"order": 3}})]
    exc = _error(layers)
    text = str(exc)
    assert "invalid configuration" in text and exc.hint in text
    where = dict(line.strip().split(": ", 1) for line in exc.hint.splitlines()[1:])
    assert where["mesh.size_factr"] == "in my.yaml"
    assert where["mesh.order"] == where["models[1]"] == "in --config"
    assert where["studies.s.runs[0]"] == "in my.yaml"
    # a check across keys set in two files: both are named
    assert where["geometry.suspended.nucleus_diameter_um"].startswith("in config/config.yaml or my.yaml")
    # a value set in two files comes from the later one
    exc = _error([("a.yaml", {"mesh": {"size_factor": -1}}), ("b.yaml", {"mesh": {"size_factor": -2}})])
    assert "  mesh.size_factor: in b.yaml" in exc.hint.splitlines()
    # one file only
    assert origin_hint(exc, [("config/config.yaml", {})]) == "Fix the key(s) above in config/config.yaml."


@needs_snakemake
def test_snakemake_names_the_configfile_a_bad_key_is_in(repo, tmp_path):
    mine = tmp_path / "my_study.yaml"
    mine.write_text("mesh: {size_factr: 2}\nstudies:\n  soft:\n    runs: [suspended/tension/hybrid]\n"
                    "    overrides: {materials.cytoplasm.shear_modulus_Pas: 85.0}\n")
    res = _snakemake(repo, "--dry-run", "--configfile", str(mine), "--config", "models=[suspended, cube]")
    text = res.stdout + res.stderr
    assert res.returncode != 0 and "Job stats" not in text
    assert "Fix the key(s) above in config/config.yaml or in --config" not in text
    assert f"invalid configuration in config/config.yaml, then {mine}, then --config" in text
    assert f"  mesh.size_factr: in {mine}\n" in text
    assert f"  studies.soft.overrides.materials.cytoplasm.shear_modulus_Pas: in {mine}\n" in text
    assert "  models[1]: in --config\n" in text
    assert f"did you mean {G}?" in text


# -------------------------------------------------------------------- 4. check-config resolves as Snakemake
@needs_snakemake
@pytest.mark.parametrize("configfile", ["config/ci.yaml", "config/hybrid_only.yaml", "config/config.yaml"])
def test_check_config_resolves_a_file_as_snakemake_does(repo, tmp_path, capsys, monkeypatch, configfile):
    out = tmp_path / "snakemake_config.json"
    wrapper = tmp_path / "Snakefile"  # the repository's workflow, then its resolved config written out
    wrapper.write_text(f"include: {str(repo / 'Snakefile')!r}\n"
                       f"import json as _json\nwith open({str(out)!r}, 'w') as _f:\n    _json.dump(CFG, _f)\n")
    res = _snakemake(repo, "--snakefile", str(wrapper), "--list", "--configfile", configfile)
    assert res.returncode == 0, res.stderr
    by_snakemake = json.loads(out.read_text())
    monkeypatch.chdir(repo)
    assert main(["check-config", "--config", configfile]) == 0
    printed = capsys.readouterr().out
    assert yaml.safe_load(printed) == by_snakemake
    head = printed.splitlines()[:2]
    if configfile != "config/config.yaml":
        assert head[0] == f"# resolved config: config/config.yaml, then {configfile}; every default filled"
        assert head[1].startswith(f"# {configfile} merged over config/config.yaml (as Snakemake merges --configfile")
        # the file alone, over the schema defaults, is another config (config/config.yaml has the studies)
        assert main(["check-config", "--config", configfile, "--base", "none"]) == 0
        assert yaml.safe_load(capsys.readouterr().out) != by_snakemake
    else:
        assert head[0] == "# resolved config: config/config.yaml; every default filled"


def test_check_config_names_the_file_of_a_bad_key(repo, tmp_path, capsys, monkeypatch):
    mine = tmp_path / "mine.yaml"
    mine.write_text("mesh: {size_factr: 2}\n")
    monkeypatch.chdir(repo)
    assert main(["check-config", "--config", str(mine), "--set", "mesh.order=3"]) == 2
    err = capsys.readouterr().err
    assert f"invalid configuration in config/config.yaml, then {mine}, then --set" in err
    assert f"  mesh.size_factr: in {mine}\n" in err and "  mesh.order: in --set" in err


# -------------------------------------------------------------------- 5. rerun triggers are digests
def test_digest_is_12_hex_characters_of_the_canonical_json():
    assert re.fullmatch(r"[0-9a-f]{12}", config_digest({"a": 1}))
    assert config_digest({"a": 1, "b": [1, 2]}) == config_digest({"b": [1.0, 2], "a": 1.0})
    assert config_digest({"a": 1}) != config_digest({"a": 2})


@pytest.fixture
def small_workflow(repo, tmp_path):
    """A copy of the workflow for the suspended model alone, whose topology and mesh outputs exist
    and are recorded as made (snakemake --touch records the params without running a job)."""
    wf = tmp_path / "wf"
    wf.mkdir()
    shutil.copy(repo / "Snakefile", wf)
    shutil.copytree(repo / "workflow", wf / "workflow", symlinks=True)
    shutil.copytree(repo / "data", wf / "data")
    (wf / "config").mkdir()
    (wf / "config" / "config.yaml").write_text("models: [suspended]\n")
    for name in ("topology/suspended.json", "topology/suspended.png", "meshes/suspended.vtu",
                 "meshes/suspended.npz", "meshes/suspended_quality.json"):
        (wf / "results" / name).parent.mkdir(parents=True, exist_ok=True)
        (wf / "results" / name).write_text("placeholder\n")
    res = _snakemake(wf, "--forceall", "--touch", "results/meshes/suspended.npz")
    assert res.returncode == 0, res.stderr
    return wf


def _planned(wf, *config):
    res = _snakemake(wf, "--dry-run", "results/meshes/suspended.npz", *(("--config", *config) if config else ()))
    assert res.returncode == 0, res.stderr
    text = res.stdout + res.stderr
    rules = set(re.findall(r"^rule (\w+):", text, re.M))
    reasons = [line.strip() for line in text.splitlines() if line.strip().startswith("reason:")]
    return rules, reasons


@needs_snakemake
def test_a_changed_mesh_key_reruns_the_mesh_only_with_a_short_reason(small_workflow):
    assert _planned(small_workflow) == (set(), [])  # nothing changed: nothing to do
    rules, reasons = _planned(small_workflow, "mesh={seed: 3}")
    assert rules == {"mesh"}, reasons
    (reason,) = reasons
    assert "Params have changed" in reason and len(reason) < 300, reason
    assert re.search(r"before: 'geometry:[0-9a-f]{12} mesh:([0-9a-f]{12})' now: 'geometry:[0-9a-f]{12} mesh:(?!\1)[0-9a-f]{12}'",
                     reason), reason
    # a topology key reruns the topology, and the mesh after it; another model's geometry neither
    rules, reasons = _planned(small_workflow, "topology={mt_turn_fraction: 0.7}")
    assert rules == {"topology", "mesh"} and all(len(r) < 300 for r in reasons), reasons
    assert _planned(small_workflow, "geometry={flat: {edge_um: 13.0}}") == (set(), [])
    # the same value written as an int is no change
    assert _planned(small_workflow, "mesh={size_factor: 1}") == (set(), [])


def test_a_bad_main_value_does_not_cascade_into_the_study_points_that_scale_it():
    """A negative cytoplasm modulus is one problem, at the key the user set; the points that scale
    that modulus ({times: 0.5}) are not blamed for it."""
    from endopipe.config import ConfigError, validate_config

    studies = {"moduli": {"runs": ["flat/biaxial/hybrid"],
                          "points": {"half": {"materials.cytoplasm.shear_modulus_Pa": {"times": 0.5}}}}}
    with pytest.raises(ConfigError) as err:
        validate_config({"materials": {"cytoplasm": {"shear_modulus_Pa": -1.0}}, "studies": studies})
    assert err.value.problems == ["materials.cytoplasm.shear_modulus_Pa: -1.0 -- must be > 0"]
    # a study's own mistake is still its own
    with pytest.raises(ConfigError) as err:
        validate_config({"studies": {"moduli": {**studies["moduli"], "points": {
            "neg": {"materials.cytoplasm.shear_modulus_Pa": {"times": -1.0}}}}}})
    assert any(p.startswith("studies.moduli.points.neg") for p in err.value.problems)
