"""A solve's rerun trigger covers what it reads: an actin change reruns no run without actin."""
import copy

import pytest

from endopipe.config import config_digest, validate_config
from endopipe.config.solve_reads import solve_reads
from endopipe.job.cases import cases_by_model
from endopipe.names import VARIANTS


def _digests(cfg):
    return {(m, c, v): config_digest(solve_reads(cfg, m, c, v)) for m, cases in cases_by_model().items() for c in cases for v in VARIANTS}


@pytest.mark.parametrize("section, key, kept_by", [
    ("actin_filament", "prestrain", {"hybrid", "no_MT", "no_IF"}),
    ("microtubule", "youngs_modulus_Pa", {"hybrid", "no_AF", "no_IF"}),
    ("intermediate_filament", "prestrain", {"hybrid", "no_AF", "no_MT"}),
    ("cytoplasm", "shear_modulus_Pa", set(VARIANTS)),
])
def test_a_material_change_reruns_only_the_runs_that_keep_its_family(section, key, kept_by):
    base = validate_config({})
    changed = copy.deepcopy(base)
    changed["materials"][section][key] *= 0.5
    before, after = _digests(base), _digests(changed)
    rerun = {job for job in before if before[job] != after[job]}
    assert {v for _, _, v in rerun} == kept_by


def test_a_load_case_change_reruns_only_its_model():
    base = validate_config({})
    changed = copy.deepcopy(base)
    changed["cases"]["flat"]["shear"]["top_displacement_fraction"] = 0.1
    before, after = _digests(base), _digests(changed)
    assert {job[0] for job in before if before[job] != after[job]} == {"flat"}
