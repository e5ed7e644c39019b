# Tables 1-4 of the paper, ours beside the paper's published values (reports/reference/), as CSV and as an
# HTML fragment for the report.


rule table:
    input:
        analyses=lambda wc: analyses(TABLE_EXPERIMENTS[wc.table]),
        datasets=lambda wc: datasets(TABLE_EXPERIMENTS[wc.table]) if wc.table == "table4" else [],
        reference=[
            workflow.source_path(f"../../reports/reference/{name}")
            for name in ("table1.csv", "table2.csv", "table3.csv", "text_values.yaml")
        ],
        templates=[workflow.source_path("../../reports/templates/tables.html")],
    output:
        csv="results/tables/{table}.csv",
        html="results/tables/{table}.html",
    log:
        "results/logs/tables/{table}.log",
    params:
        survey=survey_json(),
        reference_dir=lambda wc, input: os.path.dirname(input.reference[0]),
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/tables.py"
