# The load cases (issue in progress): not part of `rule all` yet, run them with
#   snakemake -j2 runs
# Every job is one (model, case, variant); a solve that fails leaves curve.partial.csv and
# failed.json in its run folder and no summary.json.


rule runs:
    """Every enabled load case and knockout of the config, and the tidy results table."""
    input:
        "results/summary.csv",


rule solve:
    """One load case of one model in one knockout variant: prestress, then the load (endopipe solve)."""
    input:
        unpack(shear_reference),
        mesh="results/meshes/{model}.npz",
        topology="results/topology/{model}.json",
    output:
        summary="results/runs/{model}/{case}/{variant}/summary.json",
        curve="results/runs/{model}/{case}/{variant}/curve.csv",
        filaments="results/runs/{model}/{case}/{variant}/filaments.csv",
        final="results/runs/{model}/{case}/{variant}/final.vtu",
        prestressed="results/runs/{model}/{case}/{variant}/prestressed.vtu",
    log:
        "results/logs/solve/{model}_{case}_{variant}.log",
    params:
        version=VERSION,
        config=RESOLVED_CONFIG,
        sections=config_of("materials", "mesh", "topology", "cases", "solver"),
        shear=lambda wildcards, input: f"--shear-reference {input.shear_reference}" if "shear_reference" in input.keys() else "",
    threads: 1
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=60,
        mem_mb=6000,
    shell:
        # One BLAS/OpenMP/MKL thread per job: with -j2 on two cores more threads only slow things down.
        "OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 endopipe solve --config {params.config}"
        " --model {wildcards.model} --case {wildcards.case} --variant {wildcards.variant}"
        " --mesh {input.mesh} --topology {input.topology} --out-dir results/runs/{wildcards.model}/{wildcards.case}/{wildcards.variant}"
        " {params.shear} > {log} 2>&1"


rule collect_runs:
    """One tidy table of every run's quantities: model, case, variant, quantity, value, unit."""
    input:
        run_summaries(),
    output:
        report("results/summary.csv", caption="../report/summary.rst", category="Results"),
    log:
        "results/logs/collect_runs.log",
    params:
        version=VERSION,
    threads: 1
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=5,
        mem_mb=1000,
    shell:
        "endopipe collect-runs --summaries {input} --out-csv {output} > {log} 2>&1"
