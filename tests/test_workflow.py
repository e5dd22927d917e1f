"""The Snakemake workflow parses, lists only real rules and stops early on a bad config."""
import math
import re
import shutil
import subprocess
import sys

import pytest

RULES = {"topology", "mesh", "collect_frame", "all", "solve", "collect_runs", "runs", "collect_study", "validate",
         "report", "check", "analyse_sensitivity"}

pytestmark = pytest.mark.skipif(shutil.which("snakemake") is None, reason="snakemake is not installed")


def snakemake(repo, *args):
    """Dry run; --forceall lists every job even when results/ is up to date."""
    return subprocess.run([sys.executable, "-m", "snakemake", "--cores", "1", "--dry-run", "--forceall", *args],
                          cwd=repo, capture_output=True, text=True, timeout=300)


def job_counts(stdout):
    """{rule: count} from the dry run's job-stats table."""
    table = stdout.split("Job stats:")[1].split("total")[0]
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.M)}


def test_dry_run_of_the_default_config(repo):
    """`snakemake -j2` plans everything: frame, every run, the studies, validation, report, check."""
    res = snakemake(repo)
    assert res.returncode == 0, res.stderr
    counts = job_counts(res.stdout)
    assert set(counts) <= RULES, f"unknown rules: {set(counts) - RULES}"
    # main tree: 5 + 5 + 5 + 5 + 1 + 1 solves and 5 + 5 biaxial (flat, dome).  Studies: no job
    # runs twice.  mesh_convergence's size-1 point is the main config (it reads results/); its
    # size-2 point has the config of flat_shear_cytoplasm_modulus at 170 Pa, af_prestrain at
    # -0.24, load_steps at 20 increments, flat_compression_faces bonded_bottom,
    # flat_shear_top_face x_increment, biaxial_strain at 7% and biaxial_ratio's equibiaxial
    # point, so one tree runs their 8 + 2
    # distinct jobs; then 3 x 1 + 3 x 1 (the other moduli and prestrains),
    # 2 x 2 (load_steps 10, 40), 1 x 2 (flat_compression_faces sliding, whose tree
    # flat_compression_membrane's paper modulus shares), 2 x 3 (flat_shear_top_face's other
    # readings), 8 x 8 (each reading's tree holds 5 tension and 3 compression jobs of
    # readings_tension and readings_compression), 2 x 3 (readings_compression's two support
    # readings), 2 x 1 (the other membrane moduli), 3 x 2 (biaxial_strain at 3, 5 and 10%),
    # 2 x 2 (biaxial_ratio's half and uniaxial points), 3 x 10 (compression_as_stretch: each
    # point's 5 stretches and 5 compressions) and 4 x 2 (biaxial_moduli's scaled points; its
    # default point is the size-2 tree's)
    assert counts["solve"] == 32 + 10 + 3 + 3 + 4 + 2 + 6 + 64 + 9 + 2 + 6 + 4 + 30 + 8
    assert counts["collect_runs"] == 1 + 1 + 3 + 3 + 2 + 1 + 2 + 8 + 3 + 2 + 3 + 2 + 3 + 4
    assert counts["collect_study"] == 13
    assert counts["validate"] == counts["report"] == counts["check"] == counts["collect_frame"] == 1
    # frames (topology + mesh) are shared by every tree with the same geometry, topology and
    # mesh sections: the main 4; the size-2 trees (mesh_convergence's, and the studies at size 2
    # that change only materials, cases or the solver) 3 models; the readings at size 3, suspended
    # only: 7 of their 8 points (actin_first shares the default point's frame: prestress_order
    # is read by the solves only)
    assert counts["mesh"] == counts["topology"] == 4 + 3 + 7
    assert counts["collect_runs"] - 1 > counts["mesh"] - 4  # more study trees than frames of their own
    assert "results/studies/mesh_convergence/size_factor_1.0/" not in res.stdout
    assert "results/studies/af_prestrain/prestrain_-0.24/" not in res.stdout
    assert "results/runs/flat/shear/hybrid/status.json" in res.stdout
    assert "results/studies/af_prestrain/prestrain_-0.16/runs/suspended/tension/hybrid/status.json" in res.stdout
    assert "results/studies/mesh_convergence/size_factor_2.0/runs/suspended/compression/no_CSK/status.json" in res.stdout
    # every frame job outranks each solve that reads it, so the main suspended mesh is built
    # before the study solves and the longest solves start at once (Snakemake does not pass a
    # solve's priority on to the jobs it waits for)
    frame_priority = {**job_priorities(res.stdout, "mesh"), **job_priorities(res.stdout, "topology")}
    solves = solve_blocks(res.stdout)
    assert len(solves) == counts["solve"]
    for block in solves:
        inputs = re.search(r"input: (.*)", block).group(1).split(", ")
        mesh, = [f for f in inputs if f.endswith(".npz")]
        topology, = [f for f in inputs if "/topology/" in f]
        priority = block_priority(block)
        assert frame_priority[mesh] > priority and frame_priority[topology] > priority, block
    assert frame_priority["results/meshes/suspended.npz"] > max(frame_priority[f"results/meshes/{m}.npz"]
                                                                for m in ("adherent", "flat", "dome"))


def test_dry_run_of_the_sensitivity_overlay(repo):
    """config/sensitivity.yaml alone over the default: the main runs at size factor 3, the Morris
    screening's 4 x (9 + 1) sample trees of 8 runs each, one analysis, no default study."""
    res = snakemake(repo, "--configfile", "config/sensitivity.yaml")
    assert res.returncode == 0, res.stderr
    counts = job_counts(res.stdout)
    assert counts["solve"] == 32 + 40 * 8 and counts["collect_runs"] == 1 + 40
    assert counts["collect_study"] == counts["analyse_sensitivity"] == 1
    # samples share a frame when they sample the same FA latitude and MT turn fraction: fewer
    # frames than samples, more than the main four
    assert 4 < counts["topology"] == counts["mesh"] < 4 + 2 * 40
    assert "results/sensitivity/studies/morris_screening/sensitivity_indices.csv" in res.stdout
    assert "results/sensitivity/studies/morris_screening/sample_0039/runs/flat/shear/hybrid/status.json" in res.stdout


def test_dry_run_of_the_load_cases(repo):
    """`runs` plans one solve job per enabled (model, case, variant) of the main tree."""
    res = snakemake(repo, "runs")
    assert res.returncode == 0, res.stderr
    counts = job_counts(res.stdout)
    assert counts["solve"] == 32 and counts["collect_runs"] == 1 and counts["runs"] == 1  # 22 + 10 biaxial
    # the longest solves first: priority = the runtime estimate (minutes) of the model and case
    priority = job_priorities(res.stdout, "solve")
    assert len(priority) == 32
    longest = priority["results/runs/suspended/compression/no_MT/status.json"]
    assert longest == max(priority.values()) > priority["results/runs/suspended/tension/no_MT/status.json"] \
        > priority["results/runs/adherent/compression/hybrid/status.json"] \
        > priority["results/runs/flat/compression/hybrid/status.json"]


def test_a_solve_time_limit_is_its_estimate_times_runtime_scale_plus_the_warning(repo):
    """The solve's runtime (minutes; a cluster executor's time limit) is ceil(resources.runtime_scale
    x estimate) + 2, the 2 for the SLURM profile's time-limit warning; its priority stays the
    estimate, so the frames still outrank every solve."""
    from endopipe.config.job_estimates import solve_runtime_min

    estimate = solve_runtime_min("suspended", "compression", 2.5)  # config/ci.yaml's mesh
    target = "results/ci/runs/suspended/compression/hybrid/status.json"
    for scale, expected in ((None, estimate + 2), (2.5, math.ceil(2.5 * estimate) + 2)):
        overlay = ["--config", f"resources={{runtime_scale: {scale}}}"] if scale else []
        res = snakemake(repo, target, "--configfile", "config/ci.yaml", *overlay)
        assert res.returncode == 0, res.stderr
        block, = solve_blocks(res.stdout)
        assert f"runtime={expected}," in block and block_priority(block) == estimate, block


def job_blocks(stdout, rule) -> list[str]:
    """The text of each `rule` job in a dry run's job listing (its input, output, ... lines)."""
    return re.findall(rf"^rule {rule}:\n(.*?)(?=^\S|\Z)", stdout, re.S | re.M)


def solve_blocks(stdout) -> list[str]:
    return job_blocks(stdout, "solve")


def block_priority(block) -> int:
    """A job's priority from its block of the job listing (0 if it has none)."""
    found = re.search(r"priority: (\d+)", block)
    return int(found.group(1)) if found else 0


def job_priorities(stdout, rule) -> dict:
    """{each output of a `rule` job: the job's priority} from a dry run's job listing (a solve
    job has one output, its status.json)."""
    return {output: block_priority(block) for block in job_blocks(stdout, rule)
            for output in re.search(r"output: (.*)", block).group(1).split(", ")}


def test_dry_run_of_a_subset(repo):
    res = snakemake(repo, "--configfile", "config/ci.yaml", "--config", "models=[flat]")
    assert res.returncode == 0, res.stderr
    counts = job_counts(res.stdout)
    # the main tree meshes the flat model only; the CI studies mesh only the frames no earlier
    # tree has: mesh_convergence's size 1.5 (flat) and size 3 (flat, dome and suspended: the tree
    # that flat_shear_top_face's readings and the readings' default point share), and the
    # suspended cell of the three readings that change the cytoskeleton (mt_single_beam,
    # fa_prism_proportions, axis_along_diameter); flat_compression_faces' sliding plates (size 3)
    # read the size-3 tree's flat frame; the monolayer studies mesh three monolayers (a study's
    # runs name their models, whatever the main tree's): the 7-cell patch that the elongation
    # study's first point and the boundary study's patch_7 share, the elongated patch and the
    # periodic cell
    assert counts["topology"] == counts["mesh"] == 1 + 1 + 3 + 3 + 3
    shared = [b for b in solve_blocks(res.stdout) if "studies/flat_compression_faces/plates_sliding/runs" in b]
    size_3 = "results/ci/studies/mesh_convergence/size_factor_3.0"
    assert shared and all(f"input: {size_3}/meshes/flat.npz, {size_3}/topology/flat.json" in b for b in shared)
    assert "flat_compression_faces/plates_sliding/meshes" not in res.stdout
    # config/ci.yaml's results_root: the coarse run never writes into the default config's tree
    assert "results/ci/meshes/flat.npz" in res.stdout and "results/ci/meshes/suspended.npz" not in res.stdout
    assert not re.search(r"results/(meshes|runs|topology)/", res.stdout)


def test_bad_config_stops_before_any_job(repo):
    res = snakemake(repo, "--config", "mesh={size_factor: 0}", "models=[suspended, cube]")
    assert res.returncode != 0
    text = res.stdout + res.stderr
    assert "mesh.size_factor: 0" in text and "models[1]: 'cube'" in text
    assert "Job stats" not in text


def test_a_config_error_is_printed_plainly_without_a_traceback(repo):
    res = snakemake(repo, "--config", "mesh={size_factor: 0}")
    text = res.stdout + res.stderr
    assert res.returncode == 1
    assert "endopipe: invalid configuration" in text and "mesh.size_factor: 0" in text
    assert "WorkflowError" not in text and 'File "' not in text and "Traceback" not in text


@pytest.mark.parametrize("target, message", [
    ("results/runs/suspended/tension/hybird/status.json", "no variant 'hybird'; the variants: hybrid, no_AF"),
    ("results/runs/sphere/tension/hybrid/status.json", "no model 'sphere'; the models: suspended, adherent"),
    ("results/runs/flat/tension/hybrid/status.json", "model flat has no case 'tension'; its cases: compression"),
    ("results/runs/suspended/tension/hybrid", "a run folder is not a target; give its status.json"),
    ("results/ci/runs/suspended/tension/hybrid/status.json", "(e.g. results/ci: --configfile config/ci.yaml)"),
    ("elsewhere/summary.csv", "not under this config's results_root (results/)"),
    ("hybird", "no such rule; the rules: all, analyse_sensitivity, check"),
])
def test_a_mistyped_target_is_named_with_the_valid_names(repo, target, message):
    res = snakemake(repo, target)
    text = res.stdout + res.stderr
    assert res.returncode == 1 and message in text, text
    assert "MissingRuleException" not in text and "No rule to produce" not in text


def test_a_target_after_configfile_is_named_as_a_target(repo, tmp_path):
    run = tmp_path / "results" / "runs" / "suspended" / "tension" / "hybrid"
    run.mkdir(parents=True)
    (run / "status.json").write_text('{"model": "suspended", "case": "tension", "variant": "hybrid", "status": "converged"}')
    res = snakemake(repo, "--configfile", "config/ci.yaml", str(run / "status.json"))
    text = res.stdout + res.stderr
    assert res.returncode == 1 and "this looks like a target" in text and "put targets before --configfile" in text
    assert "unknown key" not in text


def test_an_actin_change_reruns_only_the_runs_with_actin(repo, tmp_path):
    """A dry run after changing the AF prestrain schedules the hybrid, no_MT and no_IF solves and
    no no_AF or no_CSK one (their rerun trigger covers the materials their variant keeps).  Every
    output of a one-model tree is made up to date first (files created, then `--touch`)."""
    listed = subprocess.run(["git", "ls-files", "-z"], cwd=repo, capture_output=True, check=True).stdout
    for name in filter(None, listed.decode().split("\0")):
        if (repo / name).is_file():
            (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(repo / name, tmp_path / name)
    (tmp_path / "t.yaml").write_text("results_root: results/t\nmodels: [suspended]\n")
    base = [sys.executable, "-m", "snakemake", "--cores", "1", "results/t/summary.csv", "--configfile", "t.yaml"]

    def run(*args):
        return subprocess.run([*base, *args], cwd=tmp_path, capture_output=True, text=True, timeout=300)

    summary = run("--summary")
    assert summary.returncode == 0, summary.stderr
    for line in summary.stdout.splitlines()[1:]:
        path = tmp_path / line.split("\t")[0]
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch()
    assert run("--touch").returncode == 0
    changed = run("--dry-run", "--config", "materials={actin_filament: {prestrain: -0.12}}")
    assert changed.returncode == 0, changed.stderr
    solves = set(re.findall(r"model=suspended, case=(\w+), variant=(\w+)", changed.stdout))
    assert solves == {(c, v) for c in ("compression", "tension") for v in ("hybrid", "no_MT", "no_IF")}, solves
