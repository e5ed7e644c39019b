# The runs of one experiment as one dataset: dims (value, a_km, seed) for per-run scalars, plus time series.


rule gather:
    input:
        runs=experiment_runs,
        plans=experiment_plans,
    output:
        "results/datasets/{experiment}.nc",
    log:
        "results/logs/gather/{experiment}.log",
    params:
        survey=survey_json(),
        experiment=lambda wc: experiment_json(wc.experiment),
    resources:
        mem_mb=4000,
        runtime=30,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/gather.py"
