"""Gathers an experiment's run files into one netCDF dataset (ringsim.diagnostics.analysis.gather).

Outside Snakemake:
    python workflow/scripts/gather.py --config config/config.yaml --experiment friction -o friction.nc
reads the run files the configuration names under results/runs/ (run them first); an experiment with refined
distances also needs --plans results/refine/<experiment>/<value>/final.json for each refined value.
"""

import argparse
import json
import sys
from pathlib import Path

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import logged, plan_from_config, write_dataset  # noqa: E402

from ringsim.diagnostics import analysis  # noqa: E402
from ringsim.survey.plan import experiment_json, survey_info  # noqa: E402


def with_refined(files: list[str], experiment: dict, plans: list[str]) -> tuple[list[str], dict]:
    """The fixed-grid run files and points followed by each refined value's, from its final.json (rule refined)."""
    points = list(experiment["points"])
    files = list(files)
    for path in plans:
        for label, a_km, seed, run_file in json.loads(Path(path).read_text(encoding="utf-8"))["points"]:
            points.append([label, a_km, seed])
            files.append(run_file)
    return files, {**experiment, "points": points}


def gather(files: list[str], experiment: dict, survey: dict, output: str, log: str | None) -> None:
    with logged(log) as logger:
        logger.info("gathering %d run files of experiment %s", len(files), experiment["name"])
        dataset = analysis.gather(files, experiment, survey)
        write_dataset(dataset, output)
        logger.info("wrote %s: %s runs, %.3f CPU-hours", output, dataset.attrs["n_runs"], dataset.attrs["cpu_hours"])


def main() -> None:
    sm = _sm
    if sm is not None:
        files, experiment = with_refined(list(sm.input.runs), json.loads(sm.params.experiment), list(sm.input.plans))
        gather(files, experiment, json.loads(sm.params.survey), sm.output[0], sm.log[0])
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--experiment", required=True)
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--plans", nargs="*", default=[], help="each refined value's final.json (rule refined)")
    args = parser.parse_args()
    survey = plan_from_config(args.config)
    exp = survey.experiments[args.experiment]
    files, experiment = with_refined(
        survey.run_files(exp.name), json.loads(experiment_json(survey, exp.name)), args.plans
    )
    gather(files, experiment, survey_info(survey), args.output, None)


if __name__ == "__main__":
    main()
