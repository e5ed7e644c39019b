# Figs. 1-13 of the paper, regenerated from the gathered datasets (and, for the snapshot figures, from run
# files), with the paper's published points marked where its text gives them.


rule figure:
    input:
        analyses=lambda wc: analyses(FIGURE_EXPERIMENTS[wc.figure]),
        datasets=lambda wc: datasets(FIGURE_EXPERIMENTS[wc.figure]),
        runs=figure_runs,
        reference=[
            workflow.source_path(f"../../reports/reference/{name}")
            for name in ("table1.csv", "table2.csv", "text_values.yaml")
        ],
    output:
        "results/figures/{figure}.png",
    log:
        "results/logs/figures/{figure}.log",
    params:
        survey=survey_json(),
        reference_dir=lambda wc, input: os.path.dirname(input.reference[0]),
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/figures.py"


# The accuracy-versus-cost figure: error against cost per orbit, one curve per numerical knob, from the study's JSON.


rule figure_accuracy_cost:
    input:
        "results/bench/accuracy_cost.json",
    output:
        "results/figures/accuracy_cost.png",
    log:
        "results/logs/figures/accuracy_cost.log",
    params:
        survey=survey_json(),
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/accuracy_figure.py"


# A movie of the snapshots of one accreting run (the aggregates experiment's first to accrete), as Figs. 2 and 4.


rule movie:
    input:
        runs=lambda wc: SURVEY.run_files(MOVIE_EXPERIMENT),
    output:
        movie="results/figures/movie.gif",
        about="results/figures/movie.json",
    log:
        "results/logs/figures/movie.log",
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/movie.py"
