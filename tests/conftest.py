"""Shared fixtures: the repository root and the shipped configs."""
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture
def repo() -> Path:
    """Repository root (holds Snakefile, config/, workflow/)."""
    return REPO


@pytest.fixture
def default_config() -> dict:
    """The validated default config (config/config.yaml, every default filled)."""
    from endopipe.config import load_config

    return load_config(REPO / "config" / "config.yaml")


@pytest.fixture
def raw_default_config() -> dict:
    """config/config.yaml as written (not validated)."""
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def write_frame(model: str, cfg: dict, d: Path) -> Path:
    """Topology (t.json, t.png) and mesh (m.vtu, m.npz, q.json) of one model in folder d."""
    from endopipe.frame.mesh import write_mesh
    from endopipe.frame.topology import write_topology

    d.mkdir(parents=True, exist_ok=True)
    write_topology(model, cfg, d / "t.json", d / "t.png")
    write_mesh(model, cfg, d / "t.json", d / "m.vtu", d / "m.npz", d / "q.json")
    return d


COARSE = {"mesh.size_factor": 4.0, "mesh.order": 1}  # linear tets, 4x the default element size


@pytest.fixture(scope="session")
def coarse_sphere_frame(tmp_path_factory) -> Path:
    """The suspended cell's topology and a coarse linear mesh (COARSE over config/ci.yaml), built once."""
    from endopipe.config import load_config

    return write_frame("suspended", load_config(REPO / "config" / "ci.yaml", COARSE), tmp_path_factory.mktemp("sphere"))
