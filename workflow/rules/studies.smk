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


rule analyse_sensitivity:
    """One sensitivity study (a study with a `sensitivity` section): its sample with the outputs,
    the Morris or Sobol indices of every output, the range each output reached against the
    paper's value, and a bar chart of the indices (endopipe.results.sensitivity)."""
    input:
        f"{MAIN}/studies/{{study}}/study_summary.csv",
    output:
        samples=f"{MAIN}/studies/{{study}}/sensitivity_samples.csv",
        indices=f"{MAIN}/studies/{{study}}/sensitivity_indices.csv",
        ranges=f"{MAIN}/studies/{{study}}/sensitivity_ranges.csv",
        plot=report(f"{MAIN}/studies/{{study}}/sensitivity.png", caption="../report/sensitivity.rst",
                    category="Sensitivity", labels={"study": "{study}"}),
    log:
        f"{MAIN}/logs/studies/{{study}}_sensitivity.log",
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
        "endopipe analyse-sensitivity --config {params.config} --study {wildcards.study}"
        " --study-summary {input} --out-samples-csv {output.samples} --out-indices-csv {output.indices}"
        " --out-ranges-csv {output.ranges} --out-png {output.plot} > {log} 2>&1"
