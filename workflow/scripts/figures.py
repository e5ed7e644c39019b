"""Draws one of the paper's Figs. 1-13 from the survey's analysed and gathered datasets (and, for the snapshot
figures 1, 2, 5 and 12, from run files), with the paper's published values (reports/reference/) marked where it
gives them. One PNG, labelled with the survey and what it reduces.

Outside Snakemake, e.g. in a folder holding a finished survey's results/:
    python workflow/scripts/figures.py --figure fig07 \\
        --analyses results/analysis/omega0.nc results/analysis/gravity_dt.nc results/analysis/particles.nc \\
        --datasets results/datasets/omega0.nc results/datasets/gravity_dt.nc results/datasets/particles.nc \\
        --survey-config config/smoke.yaml -o fig07.png
    python workflow/scripts/figures.py --figure fig02 --analyses results/analysis/snapshots.nc \\
        --datasets results/datasets/snapshots.nc --runs results/runs/snapshots/a_km~*/seed~01.nc -o fig02.png
Without --survey-config the labels come from the datasets' survey_json attribute.
"""

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

import matplotlib  # noqa: E402

matplotlib.use("Agg")

from _script import REPO, logged, plan_from_config  # noqa: E402

FIGURES = [f"fig{k:02d}" for k in range(1, 14)]


def _drawers() -> dict[str, Callable[[Any], None]]:
    import _figures_aggregates as aggregates
    import _figures_curves as curves
    import _figures_runs as runs

    return {
        "fig01": runs.fig01,
        "fig02": runs.fig02,
        "fig03": curves.fig03,
        "fig04": curves.fig04,
        "fig05": runs.fig05,
        "fig06": curves.fig06,
        "fig07": curves.fig07,
        "fig08": curves.fig08,
        "fig09": curves.fig09,
        "fig10": curves.fig10,
        "fig11": curves.fig11,
        "fig12": aggregates.fig12,
        "fig13": aggregates.fig13,
    }


def _open_all(paths: list[str]) -> dict[str, Any]:
    """Datasets by their experiment attribute (the file stem when it has none), loaded into memory."""
    import xarray as xr

    out: dict[str, Any] = {}
    for path in paths:
        with xr.open_dataset(path) as ds:
            data = ds.load()
        out[str(data.attrs.get("experiment") or Path(path).stem)] = data
    return out


def _survey_of(survey: dict[str, Any] | None, datasets: dict[str, Any]) -> dict[str, Any]:
    """The survey's labels: given (Snakemake's params.survey), else from a dataset's survey_json attribute."""
    if survey:
        return survey
    for ds in datasets.values():
        text = ds.attrs.get("survey_json")
        if text:
            try:
                return dict(json.loads(str(text)))
            except ValueError:
                continue
        if ds.attrs.get("survey"):
            return {"label": ds.attrs["survey"], "reduced": ds.attrs.get("reduced", "")}
    return {"label": "survey", "reduced": ""}


def figure(
    name: str,
    analyses: list[str],
    datasets: list[str],
    runs: list[str],
    output: str,
    survey: dict[str, Any] | None,
    reference_dir: str | None,
    log: str | None,
) -> None:
    from _figures_common import Inputs, Reference

    with logged(log) as logger:
        if name not in FIGURES:
            raise ValueError(f"unknown figure {name!r}: one of {', '.join(FIGURES)}")
        started = time.monotonic()
        dsets = _open_all(datasets)
        inp = Inputs(
            analyses=_open_all(analyses),
            datasets=dsets,
            runs=list(runs),
            survey=_survey_of(survey, dsets),
            ref=Reference.load(reference_dir, REPO / "reports" / "reference"),
            output=output,
            logger=logger,
        )
        logger.info("%s: %d analyses, %d datasets, %d run files", name, len(analyses), len(datasets), len(runs))
        for key in ("table1.csv", "table2.csv", "text_values.yaml"):
            logger.info("paper values %s: %s", key, inp.ref.sources.get(key, "not found"))
        _drawers()[name](inp)
        logger.info("wrote %s in %.1f s", output, time.monotonic() - started)


def main() -> None:
    sm = _sm
    if sm is not None:
        figure(
            str(sm.wildcards.figure),
            list(sm.input.analyses),
            list(sm.input.datasets),
            list(sm.input.runs),
            sm.output[0],
            json.loads(sm.params.survey),
            str(getattr(sm.params, "reference_dir", "") or "") or None,
            sm.log[0],
        )
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--figure", required=True, choices=FIGURES)
    parser.add_argument("--analyses", nargs="*", default=[], help="analysis files (results/analysis/<exp>.nc)")
    parser.add_argument("--datasets", nargs="*", default=[], help="gathered datasets (results/datasets/<exp>.nc)")
    parser.add_argument("--runs", nargs="*", default=[], help="run files (figs. 1, 2, 5, 12)")
    parser.add_argument("--survey-config", help="survey configuration for the labels (default: the datasets')")
    parser.add_argument(
        "--reference-dir", default=str(REPO / "reports" / "reference"), help="the paper's values (default: %(default)s)"
    )
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    survey = None
    if args.survey_config:
        from ringsim.survey.plan import survey_info

        survey = survey_info(plan_from_config(args.survey_config))
    figure(args.figure, args.analyses, args.datasets, args.runs, args.output, survey, args.reference_dir, None)


if __name__ == "__main__":
    main()
