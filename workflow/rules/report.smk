# The reproduction check, the report and the final verdict of the main tree.
import os


def config_files_name():
    """The config file(s) this run was made from, as named at the top of the report: the
    Snakefile's own, then each --configfile merged over it, then the keys given by --config."""
    cli = [os.path.relpath(f) for f in workflow.overwrite_configfiles]
    files = [os.path.relpath(f) for f in workflow.configfiles]
    names = list(dict.fromkeys([f for f in files if f not in cli] + cli))
    given = sorted((getattr(workflow.config_settings, "config", None) or {}).keys())
    return " + ".join(names or ["the Snakemake config"]) + (f" + --config {', '.join(given)}" if given else "")



rule validate:
    """results/validation.csv: every paper target and check, ours beside the paper's, with a verdict."""
    input:
        unpack(validation_study_files),
        summary=f"{MAIN}/summary.csv",
        status=f"{MAIN}/run_status.csv",
    output:
        report(f"{MAIN}/validation.csv", caption="../report/validation.rst", category="Validation"),
    log:
        f"{MAIN}/logs/validate.log",
    params:
        version=VERSION,
        config=resolved_config(MAIN),
        results=MAIN,
        sections=digest_of({k: CFG[k] for k in ("validation", "geometry")}),
        studies=lambda wildcards, input: " ".join(
            f"--{option.replace('_', '-')} {input[option]}" for option in VALIDATION_STUDY_FILES
            if option in input.keys()),
    threads: 1
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=5,
        mem_mb=1000,
    shell:
        "endopipe validate --config {params.config} --summary {input.summary} --run-status {input.status}"
        " --runs-dir {params.results}/runs {params.studies} --out-csv {output} > {log} 2>&1"


rule report:
    """results/report/index.html with its figures beside it, readable offline."""
    input:
        frame_targets(),
        study_targets(),
        summary=f"{MAIN}/summary.csv",
        status=f"{MAIN}/run_status.csv",
        validation=f"{MAIN}/validation.csv",
        experimental=EXPERIMENTAL_FILES,
        study_status=study_run_status_files(),
    output:
        f"{MAIN}/report/index.html",
    log:
        f"{MAIN}/logs/report.log",
    params:
        version=VERSION,
        config=resolved_config(MAIN),
        studies=" ".join(STUDIES),
        config_name=config_files_name(),
        results=MAIN,
        experimental_dir=EXPERIMENTAL_DIR,  # the folder whose curves common.smk checks (EXPERIMENTAL_FILES)
    threads: 1
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=20,
        mem_mb=4000,
    shell:
        ONE_THREAD + "endopipe report --config {params.config}"
        " --config-name {params.config_name:q} --results {params.results} --out-dir {params.results}/report"
        " --experimental-dir {params.experimental_dir} > {log} 2>&1"


rule check:
    """The final verdict: fails (after the report is written) when a run failed or a verdict listed
    in validation.required does not agree; results/check.txt records a pass."""
    input:
        validation=f"{MAIN}/validation.csv",
        status=f"{MAIN}/run_status.csv",
        report=f"{MAIN}/report/index.html",
        study_status=study_run_status_files(),
    output:
        f"{MAIN}/check.txt",
    log:
        f"{MAIN}/logs/check.log",
    params:
        version=VERSION,
        config=resolved_config(MAIN),
        required=digest_of({k: CFG["validation"][k] for k in ("required", "expected_failures")}),
        results=MAIN,
    threads: 1
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=2,
        mem_mb=500,
    shell:
        "endopipe check --config {params.config} --validation {input.validation} --run-status {input.status}"
        " --results {params.results} --out {output} 2>&1 | tee {log}"
