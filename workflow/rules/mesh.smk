rule mesh:
    """Tetrahedral mesh of one model, conforming to the nucleus, with the cytoskeleton's end points as nodes."""
    input:
        topology="{root}/topology/{model}.json",
    output:
        vtu="{root}/meshes/{model}.vtu",
        npz="{root}/meshes/{model}.npz",
        quality="{root}/meshes/{model}_quality.json",
    log:
        "{root}/logs/mesh/{model}.log",
    params:
        version=VERSION,
        config=lambda wildcards: resolved_config(wildcards.root),
        sections=config_of("mesh", frame=True),
    threads: 1
    priority: frame_priority_of  # the frame before the solves that read it, the longest first
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=60,
        mem_mb=4000,
    shell:
        ONE_THREAD + "endopipe mesh --config {params.config} --model {wildcards.model}"
        " --topology {input.topology} --out-vtu {output.vtu} --out-npz {output.npz}"
        " --out-quality {output.quality} > {log} 2>&1"


rule collect_frame:
    """Tables over all models: mesh quality and cytoskeleton counts (ours beside the paper's)."""
    input:
        quality=expand(f"{MAIN}/meshes/{{model}}_quality.json", model=MODELS),
        topology=expand(f"{MAIN}/topology/{{model}}.json", model=MODELS),
    output:
        quality=report(
            f"{MAIN}/meshes/quality.csv", caption="../report/quality.rst", category="Meshes"
        ),
        counts=report(
            f"{MAIN}/topology/counts.csv", caption="../report/counts.rst", category="Cytoskeleton"
        ),
    log:
        f"{MAIN}/logs/collect_frame.log",
    params:
        version=VERSION,
    threads: 1
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=5,
        mem_mb=1000,
    shell:
        ONE_THREAD + "endopipe collect-frame --quality {input.quality} --topology {input.topology}"
        " --out-quality-csv {output.quality} --out-counts-csv {output.counts} > {log} 2>&1"
