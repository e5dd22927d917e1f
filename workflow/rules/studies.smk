# Studies (config key `studies`): every point is a results tree results/studies/{study}/{point}/
# built by the ordinary rules; these rules put the points of one study side by side.


rule collect_study:
    """One study: every point's quantities against the swept value, their change from point to
    point (mesh convergence when the sweep is mesh.size_factor), and a plot of each quantity."""
    input:
        study_point_summaries,
    output:
        summary=f"{MAIN}/studies/{{study}}/study_summary.csv",
        changes=f"{MAIN}/studies/{{study}}/changes.csv",
        plot=report(f"{MAIN}/studies/{{study}}/plot.png", caption="../report/study.rst", category="Studies",
                    labels={"study": "{study}"}),
    log:
        f"{MAIN}/logs/studies/{{study}}.log",
    params:
        version=VERSION,
        config=lambda wildcards: resolved_config(MAIN),
        study=lambda wildcards: digest_of({"study": CFG["studies"][wildcards.study]}),
    threads: 1
    conda:
        "../envs/endopipe.yaml"
    resources:
        runtime=5,
        mem_mb=1000,
    shell:
        "endopipe collect-study --config {params.config} --study {wildcards.study} --point-summaries {input}"
        " --out-csv {output.summary} --out-changes-csv {output.changes} --out-png {output.plot} > {log} 2>&1"
