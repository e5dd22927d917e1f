rule topology:
    """Cytoskeleton of one model: FAs, centrosome, MTs, AFs/ABs, IFs (JSON + picture)."""
    output:
        json="{root}/topology/{model}.json",
        png=report(
            "{root}/topology/{model}.png",
            caption="../report/topology.rst",
            category="Cytoskeleton",
            labels={"model": "{model}", "tree": "{root}"},
        ),
    log:
        "{root}/logs/topology/{model}.log",
    params:
        version=VERSION,
        config=lambda wildcards: resolved_config(wildcards.root),
        sections=config_of("topology", frame=True),  # geometry only: materials reach the solves, not the cytoskeleton
    threads: 1
    priority: frame_priority_of  # the frame before the solves that read it, the longest first
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=10,
        mem_mb=1000,
    shell:
        ONE_THREAD + "endopipe topology --config {params.config} --model {wildcards.model}"
        " --out-json {output.json} --out-png {output.png} > {log} 2>&1"
