# Per experiment and distance: accretion by methods 1-3, the accretion distances of Tables 1-2 with bootstrap
# intervals over seeds, timescales (Fig. 11) and the steady-state properties (Tables 3-4).


rule analyse:
    input:
        "results/datasets/{experiment}.nc",
    output:
        "results/analysis/{experiment}.nc",
    log:
        "results/logs/analyse/{experiment}.log",
    params:
        survey=survey_json(),
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/analyse.py"
