# One self-contained HTML file: every table and figure, the paper's values and our difference, what each effect
# costs and the accuracy-versus-cost study, the configuration and software version, and the runs and CPU-hours
# each item rests on.


rule report:
    input:
        tables=expand("results/tables/{table}.{ext}", table=TABLES, ext=["csv", "html"]),
        figures=expand("results/figures/{figure}.png", figure=FIGURES),
        analyses=analyses(EXPERIMENTS),
        bench="results/bench/effects.json",
        accuracy="results/bench/accuracy_cost.json",
        accuracy_figure="results/figures/accuracy_cost.png",
        runs=[run.path for run in SURVEY.runs.values()],
        captions=[
            workflow.source_path(f"../../reports/captions/{item}.md")
            for item in TABLES + FIGURES + ["accuracy_cost", "onset_fraction", "movie"]
        ],
        templates=[workflow.source_path(f"../../reports/templates/{name}") for name in ("report.html", "items.html")],
        fidelity=[workflow.source_path(f"../../reports/table2/{name}") for name in FIDELITY_SUMMARIES],
        onset_figure="results/figures/onset_fraction.png",
        reference_table2=workflow.source_path("../../reports/reference/table2.csv"),
        movie="results/figures/movie.gif",
        movie_about="results/figures/movie.json",
    output:
        "results/report.html",
    log:
        "results/logs/report.log",
    params:
        survey=survey_json(),
        config=lambda wc: json.dumps(config, sort_keys=True),
        table_experiments=TABLE_EXPERIMENTS,
        figure_experiments=FIGURE_EXPERIMENTS,
        captions_dir=lambda wc, input: os.path.dirname(input.captions[0]),
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/report.py"
