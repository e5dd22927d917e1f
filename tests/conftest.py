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
