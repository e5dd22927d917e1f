# endopipe: finite-element bendotensegrity models of endothelial cells.
# Run: snakemake -j2   (see README.md; every config key: config/README.md)
from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/topology.smk"
include: "workflow/rules/mesh.smk"
include: "workflow/rules/runs.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        all_targets(),
    default_target: True


check_targets()
