# Helpers shared by the rules: the files each table and figure reads, a run's parameters and resources. They
# use SURVEY, the validated plan the Snakefile made with ringsim.survey.plan (which the scripts use on their own too).

import json
import os
from pathlib import Path

EXPERIMENTS = list(SURVEY.experiments)
TABLES = list(ringsim_survey.TABLES)
FIGURES = list(ringsim_survey.FIGURES)
# The experiments each table and figure rests on, and the figures that read run files (ringsim.survey.plan).
TABLE_EXPERIMENTS = ringsim_survey.TABLE_EXPERIMENTS
FIGURE_EXPERIMENTS = ringsim_survey.FIGURE_EXPERIMENTS
FIGURE_RUNS = ringsim_survey.FIGURE_RUNS
MOVIE_EXPERIMENT = ringsim_survey.MOVIE_EXPERIMENT
# The experiments whose per-run onsets a Table 2 survey summarises (results/onsets/), standard first.
ONSET_EXPERIMENTS = [name for name in ["standard", *TABLE_EXPERIMENTS["table2"]] if name in SURVEY.experiments]
# The per-run summaries of the Table 2 survey at paper fidelity, committed under reports/table2/ (the report's
# paper-fidelity rows); the standard row's figure needs standard.csv.
FIDELITY_SUMMARIES = sorted(p.name for p in Path(workflow.basedir, "..", "reports", "table2").glob("*.csv"))


wildcard_constraints:
    run_id=r"[a-z_0-9]+(/[a-z_0-9]+~[A-Za-z0-9._+-]+)?/a_km~[0-9]+/seed~[0-9]+",
    experiment="|".join(EXPERIMENTS),
    table="|".join(TABLES),
    figure="|".join(FIGURES),


def run_of(wildcards):
    try:
        return SURVEY.run_of(wildcards.run_id)
    except KeyError:
        raise ValueError(f"results/runs/{wildcards.run_id}.nc is not a run of this survey's configuration")


def run_params(wildcards):
    """The run's scene and settings as JSON: a change reruns exactly the runs it touches."""
    run = run_of(wildcards)
    import dataclasses

    return json.dumps(
        {"scene": run.scene.as_dict(), "settings": dataclasses.asdict(run.settings)}, sort_keys=True
    )


def experiment_runs(wildcards):
    """The run files of the experiment's fixed-grid values (a refined value's are listed by its final.json)."""
    return SURVEY.run_files(wildcards.experiment)


def experiment_plans(wildcards):
    """The final run list of each refined value of the experiment (rule refined)."""
    exp = SURVEY.experiments[wildcards.experiment]
    return [f"results/refine/{exp.name}/{v.label}/final.json" for v in exp.refined()]


def final_round(experiment, label):
    return SURVEY.experiments[experiment].value(label).refine.rounds


def refine_plan(experiment, label, round_):
    """The plan file of a refinement round; asking for it makes Snakemake run the rounds before it."""
    return checkpoints.refine.get(experiment=experiment, value=label, round=str(round_)).output[0]


def refined_distances(experiment, label, round_):
    """The distances of a refined value after `round_` rounds (0: its coarse grid)."""
    value = SURVEY.experiments[experiment].value(label)
    if round_ == 0:
        return list(value.a_km)
    with open(refine_plan(experiment, label, round_), encoding="utf-8") as f:
        return json.load(f)["distances"]


def refined_run_files(experiment, label, round_):
    exp = SURVEY.experiments[experiment]
    return [
        SURVEY.point_run(experiment, label, a, seed).path
        for a in refined_distances(experiment, label, round_)
        for seed in range(1, exp.seeds + 1)
    ]


def refinement_json(experiment, label, round_):
    value = SURVEY.experiments[experiment].value(label)
    return json.dumps(
        {
            "experiment": experiment,
            "value": label,
            "round": round_,
            "rounds": value.refine.rounds,
            "seeds": SURVEY.experiments[experiment].seeds,
            "coarse": list(value.refine.coarse),
            "resolution": value.refine.resolution,
        }
    )


def analyses(names):
    return [f"results/analysis/{name}.nc" for name in names]


def datasets(names):
    return [f"results/datasets/{name}.nc" for name in names]


def survey_json():
    """What every script needs to label its outputs."""
    return json.dumps(ringsim_survey.survey_info(SURVEY), sort_keys=True)


def experiment_json(name):
    return ringsim_survey.experiment_json(SURVEY, name)


def figure_runs(wildcards):
    """Run files a snapshot figure draws particles from (empty for the others)."""
    name = FIGURE_RUNS.get(wildcards.figure)
    return SURVEY.run_files(name) if name else []


def accuracy_params(wildcards):
    """The study's settings (config bench.accuracy) as command-line options."""
    acc = config["bench"]["accuracy"]
    return (
        f"--size {acc['size']} --orbits {acc['orbits']} --repeats {acc['repeats']} --samples {acc['samples']} "
        f"--speeds {','.join(str(v) for v in acc['speeds'])} --energy-orbits {acc['energy_orbits']} "
        f"--aggregate-orbits {acc['aggregate_orbits']}"
    )
