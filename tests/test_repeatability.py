"""Repeat runs are identical: the same config on the same machine gives the same bytes.

Meshing (gmsh, seeded by mesh.seed) and the cytoskeleton generator are deterministic, and a
solve followed by the collect step gives a bitwise-identical summary.csv.  (The npz mesh
files are compared array by array: the zip container stores a time stamp.)  .ci/run repeats
the check on the CI config: it reruns solves of every model and compares results/summary.csv.
"""
import numpy as np
import pytest

from endopipe.config import load_config
from endopipe.job.run import run_job
from endopipe.results.collect import collect_summaries

from conftest import COARSE, write_frame


@pytest.mark.parametrize("model", ["suspended", "adherent", "flat", "dome"])
def test_topology_and_mesh_are_repeatable(tmp_path, model):
    cfg = load_config("config/ci.yaml", {"mesh.size_factor": 4.0})
    a, b = write_frame(model, cfg, tmp_path / "a"), write_frame(model, cfg, tmp_path / "b")
    assert (a / "t.json").read_bytes() == (b / "t.json").read_bytes()
    assert (a / "m.vtu").read_bytes() == (b / "m.vtu").read_bytes()
    with np.load(a / "m.npz") as ma, np.load(b / "m.npz") as mb:
        assert sorted(ma.files) == sorted(mb.files)
        for key in ma.files:
            assert np.array_equal(ma[key], mb[key]), key


def test_solve_and_collect_are_bitwise_repeatable(tmp_path):
    cfg = load_config("config/ci.yaml", COARSE)
    cfg["cases"]["suspended"]["tension"].update(n_increments=4, prestress_increments=2, bond_increments=2)
    frame = write_frame("suspended", cfg, tmp_path / "frame")
    tables = []
    for name in ("first", "second"):
        out = tmp_path / name / "suspended" / "tension" / "hybrid"
        run_job("suspended", "tension", "hybrid", cfg, frame / "m.npz", frame / "t.json", out)
        collect_summaries([out / "status.json"], tmp_path / name / "summary.csv")
        tables.append(out)
    first, second = tables
    for f in ("summary.json", "curve.csv", "filaments.csv", "final.vtu"):
        assert (first / f).read_bytes() == (second / f).read_bytes(), f
    assert (tmp_path / "first" / "summary.csv").read_bytes() == (tmp_path / "second" / "summary.csv").read_bytes()
