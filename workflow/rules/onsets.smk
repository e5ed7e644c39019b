# Per-run accretion onsets of an experiment (a small CSV, what reports/table2/ keeps of a Table 2 survey), and the
# fraction of seeds that accrete against distance with Wilson intervals: the standard row of this survey beside the
# Table 2 survey's committed summary.


rule onsets:
    input:
        "results/datasets/{experiment}.nc",
    output:
        "results/onsets/{experiment}.csv",
    log:
        "results/logs/onsets/{experiment}.log",
    localrule: True
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/onsets.py"


rule figure_onset_fraction:
    input:
        ours="results/onsets/standard.csv",
        paper_fidelity=workflow.source_path("../../reports/table2/standard.csv"),
        reference=workflow.source_path("../../reports/reference/table2.csv"),
    output:
        "results/figures/onset_fraction.png",
    log:
        "results/logs/figures/onset_fraction.log",
    params:
        survey=survey_json(),
    localrule: True
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/onset_figure.py"
