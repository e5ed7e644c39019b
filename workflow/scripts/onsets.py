"""An experiment's per-run accretion onsets as a small CSV: for every value, distance and seed whether the run
accreted (method 1), when (T_acc) and after how many impacts per particle (N_acc), how long it ran, whether it
stopped at its accretion, and its wall time; the provenance (survey, software, commit, CPU) in '#' lines.
This is the summary committed under reports/table2/ from a Table 2 survey (config/table2.yaml), and what the
report reads (ringsim.diagnostics.onsets) to show that survey beside the paper's and the quick survey's.

Outside Snakemake:  python workflow/scripts/onsets.py results/datasets/standard.nc -o standard.csv
or, from run files while a survey is still running (what has finished so far):
    python workflow/scripts/onsets.py --runs results/runs/standard/a_km~*/seed~*.nc --experiment standard \
        --survey "Table 2 at paper fidelity" --status "partial: ..." -o reports/table2/standard.csv
"""

import argparse
import sys
from pathlib import Path

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import logged  # noqa: E402

from ringsim.diagnostics import onsets  # noqa: E402


def write(dataset: str, output: str, log: str | None) -> None:
    import xarray as xr

    with logged(log) as logger, xr.open_dataset(dataset) as ds:
        table = onsets.from_dataset(ds.load())
        Path(output).parent.mkdir(parents=True, exist_ok=True)
        onsets.write_csv(table, output)
        logger.info("wrote %s: %d runs, %.3f core-hours", output, len(table.runs), table.core_hours)


def main() -> None:
    sm = _sm
    if sm is not None:
        write(sm.input[0], sm.output[0], sm.log[0])
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset", nargs="?", help="a gathered experiment (results/datasets/<experiment>.nc)")
    parser.add_argument("--runs", nargs="+", help="run files instead of a dataset, all of one value")
    parser.add_argument("--experiment", default="standard", help="with --runs: the experiment (default standard)")
    parser.add_argument("--value", default="all", help="with --runs: the value's label (default all)")
    parser.add_argument("--survey", default="", help="with --runs: the survey's label")
    parser.add_argument("--status", default="partial", help="with --runs: how complete the runs are")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    if args.runs:
        table = onsets.from_runs(args.runs, args.experiment, args.value, args.survey, args.status)
        onsets.write_csv(table, args.output)
        print(f"wrote {args.output}: {len(table.runs)} runs, {table.core_hours:.3f} core-hours")
    elif args.dataset:
        write(args.dataset, args.output, None)
    else:
        parser.error("give a dataset or --runs")


if __name__ == "__main__":
    main()
