# Helpers shared by the rules: the files each table and figure reads, a run's parameters and resources. They
# use SURVEY, the validated plan the Snakefile made with ringsim.survey (which the scripts use on their own too).

import json
import os

EXPERIMENTS = list(SURVEY.experiments)
TABLES = ["table1", "table2", "table3", "table4"]
FIGURES = [f"fig{k:02d}" for k in range(1, 14)]

# The experiments each table and figure rests on (for its inputs and for the runs and CPU-hours it reports).
TABLE_EXPERIMENTS = {
    "table1": ["omega0", "gravity_dt", "particles"],
    "table2": ["restitution", "friction", "sizes", "optical_depth"],
    "table3": ["restitution", "friction", "optical_depth"],
    "table4": ["sizes"],
}
FIGURE_EXPERIMENTS = {
    "fig01": ["snapshots"],
    "fig02": ["snapshots"],
    "fig03": ["standard"],
    "fig04": ["standard"],
    "fig05": ["snapshots"],
    "fig06": ["density"],
    "fig07": ["omega0", "gravity_dt", "particles"],
    "fig08": ["restitution", "friction"],
    "fig09": ["sizes"],
    "fig10": ["optical_depth"],
    "fig11": ["optical_depth"],
    "fig12": ["aggregates"],
    "fig13": ["gravity_method"],
}
# Figures drawn from particle snapshots read the run files themselves.
FIGURE_RUNS = {"fig01": "snapshots", "fig02": "snapshots", "fig05": "snapshots", "fig12": "aggregates"}


wildcard_constraints:
    run_id=r"[a-z_0-9]+(/[a-z_0-9]+~[A-Za-z0-9._+-]+)?/a_km~[0-9]+/seed~[0-9]+",
    experiment="|".join(EXPERIMENTS),
    table="|".join(TABLES),
    figure="|".join(FIGURES),


def run_of(wildcards):
    try:
        return SURVEY.runs[wildcards.run_id]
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
    return SURVEY.run_files(wildcards.experiment)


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
