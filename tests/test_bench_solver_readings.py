"""The argument checks of benchmarks/bench_solver_readings.py (its figures are measurements)."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import bench_solver_readings  # noqa: E402


@pytest.mark.parametrize("argv", [["--key", "contact_reactivation_um", "--values", "1e-3"],
                                  ["--set", "contact_reactivation_um=1e-3"]])
def test_a_key_the_solver_section_lacks_is_refused_before_any_run(argv, capsys):
    """A SolverOptions field that is no config key used to run every job with the default."""
    with pytest.raises(SystemExit) as exit_info:
        bench_solver_readings.main(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "'contact_reactivation_um' is not a key of the config's solver section" in err
    assert "contact_update," in err  # the keys it accepts


def test_a_settings_value_names_its_keys_and_a_bad_one_is_refused(capsys):
    assert bench_solver_readings._settings("easy_iterations=6,correction_estimate=true") == [
        ("easy_iterations", 6), ("correction_estimate", True)]
    assert bench_solver_readings._settings("-") == []
    with pytest.raises(SystemExit) as exit_info:
        bench_solver_readings.main(["--key", "settings", "--values", "-", "easy_iterations=6,easy_iteration=5"])
    assert exit_info.value.code == 2
    assert "'easy_iteration' is not a key of the config's solver section" in capsys.readouterr().err
