# One simulation per (experiment, value, distance, seed): one netCDF file (ringsim.run.runner), single-threaded.
# Identical scenes shared by several experiments are simulated once (ringsim.survey.plan).


rule simulate:
    output:
        "results/runs/{run_id}.nc",
    log:
        "results/logs/runs/{run_id}.log",
    params:
        run=run_params,
    threads: 1
    resources:
        mem_mb=lambda wc: run_of(wc).estimate()["mem_mb"],
        runtime=lambda wc: run_of(wc).estimate()["runtime_min"],
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/simulate.py"
