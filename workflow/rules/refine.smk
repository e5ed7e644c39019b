# Distances refined where the accretion outcome changes (ringsim.survey.refine): for a value whose a_km is
# {coarse, resolution}, round k reads the runs of every distance planned so far and adds the midpoints of the
# brackets where "some seed accretes" or "every seed accretes" changes. Each round is a checkpoint: the runs of
# round k + 1 are known only once round k is written. The number of rounds is fixed by the coarse grid, so a
# refinement that finishes early writes its later rounds with nothing added. Rule refined lists the runs of the
# final plan (final.json) for gather: one job per value, so that every value's chain is planned at once.


wildcard_constraints:
    value=r"[A-Za-z0-9._+-]+",
    round=r"[0-9]+",


checkpoint refine:
    input:
        runs=lambda wc: refined_run_files(wc.experiment, wc.value, int(wc.round) - 1),
        previous=lambda wc: [] if int(wc.round) == 1 else [refine_plan(wc.experiment, wc.value, int(wc.round) - 1)],
    output:
        "results/refine/{experiment}/{value}/round~{round}.json",
    log:
        "results/logs/refine/{experiment}/{value}/round~{round}.log",
    params:
        refinement=lambda wc: refinement_json(wc.experiment, wc.value, int(wc.round)),
    localrule: True
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/refine.py"


rule refined:
    input:
        runs=lambda wc: refined_run_files(wc.experiment, wc.value, final_round(wc.experiment, wc.value)),
        previous=lambda wc: (
            [refine_plan(wc.experiment, wc.value, final_round(wc.experiment, wc.value))]
            if final_round(wc.experiment, wc.value) > 0
            else []
        ),
    output:
        "results/refine/{experiment}/{value}/final.json",
    log:
        "results/logs/refine/{experiment}/{value}/final.log",
    params:
        refinement=lambda wc: refinement_json(wc.experiment, wc.value, "final"),
    localrule: True
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/ringsim.yaml"
    script:
        "../scripts/refine.py"
