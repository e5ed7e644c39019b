"""Analyses one gathered experiment (ringsim.diagnostics.analysis.analyse): accretion by methods 1-3, the accretion
distances with bootstrap intervals over seeds, timescales and steady-state properties.

Outside Snakemake:  python workflow/scripts/analyse.py results/datasets/friction.nc -o friction_analysis.nc
"""

import argparse
import json
import sys
from pathlib import Path

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import logged, write_dataset  # noqa: E402

from ringsim.diagnostics import analysis  # noqa: E402


def analyse(dataset_path: str, output: str, bootstrap: dict | None, log: str | None) -> None:
    import xarray as xr

    with logged(log) as logger, xr.open_dataset(dataset_path) as ds:
        ds = ds.load()
        settings = bootstrap or json.loads(ds.attrs["survey_json"])["bootstrap"]
        logger.info(
            "analysing %s (%d values x %d distances x %d seeds)",
            dataset_path,
            *(ds.sizes[d] for d in ("value", "a_km", "seed")),
        )
        result = analysis.analyse(ds, settings)
        write_dataset(result, output)
        for label in result["value"].values:
            row = result.sel(value=label)
            logger.info(
                "%s: begins %s km, continuous %s km",
                label,
                row["begins_km"].item(),
                row["continuous_km"].item(),
            )


def main() -> None:
    sm = _sm
    if sm is not None:
        analyse(sm.input[0], sm.output[0], json.loads(sm.params.survey)["bootstrap"], sm.log[0])
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    analyse(args.dataset, args.output, None, None)


if __name__ == "__main__":
    main()
