"""The survey's movie: the snapshots of one accreting run of the aggregates experiment (ringsim.run.animate), the
one that accreted first; where none accreted, the one whose largest clump held most of the mass, said so in
results/figures/movie.json beside the GIF (the report's caption reads it).

Outside Snakemake:
    python workflow/scripts/movie.py results/runs/aggregates/a_km~*/seed~*.nc -o movie.gif
"""

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import logged  # noqa: E402

FPS = 4.0
SIZE_PX = 360  # small enough to embed in the report


def choose(run_files: Sequence[str]) -> dict[str, Any]:
    """The run to show and why: the first to accrete (smallest T_acc), else the largest clump's mass fraction."""
    import numpy as np
    import xarray as xr

    if not run_files:
        raise ValueError("no run files to choose a movie from")
    candidates: list[dict[str, Any]] = []
    for path in run_files:
        with xr.open_dataset(path) as ds:
            t_acc = float(ds["T_acc"].values)
            largest = float(np.nanmax(ds["aggregate_mass_fraction"].values))
            candidates.append(
                {"run": str(path), "a_km": float(ds.attrs["scene_a_km"]), "T_acc": t_acc, "largest": largest}
            )
    accreting = [c for c in candidates if math.isfinite(c["T_acc"])]
    if accreting:
        chosen = min(accreting, key=lambda c: (c["T_acc"], c["run"]))
        chosen["why"] = f"accretes at T_acc = {chosen['T_acc']:.1f} orbits, the first of {len(candidates)} runs"
    else:
        chosen = max(candidates, key=lambda c: (c["largest"], c["run"]))
        chosen["why"] = (
            f"none of the {len(candidates)} runs accretes; this one's largest clump held "
            f"{chosen['largest']:.0%} of the mass"
        )
    chosen["accretes"] = bool(accreting)
    return chosen


def write(run_files: Sequence[str], output: str) -> dict[str, Any]:
    from ringsim.run import animate

    chosen = choose(run_files)
    chosen.update(animate.animate(chosen["run"], output, fps=FPS, size_px=SIZE_PX))
    chosen["T_acc"] = chosen["T_acc"] if math.isfinite(chosen["T_acc"]) else None  # JSON has no inf
    Path(output).with_suffix(".json").write_text(json.dumps(chosen, indent=1), encoding="utf-8")
    return chosen


def main() -> None:
    sm = _sm
    if sm is not None:
        with logged(sm.log[0]) as logger:
            chosen = write(list(sm.input.runs), sm.output.movie)
            logger.info("wrote %s: %s (%s)", sm.output.movie, chosen["run"], chosen["why"])
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="run files to choose from")
    parser.add_argument("-o", "--output", required=True, help="the GIF to write (its .json beside it)")
    args = parser.parse_args()
    with logged(None) as logger:
        chosen = write(args.runs, args.output)
        logger.info("wrote %s: %s (%s)", args.output, chosen["run"], chosen["why"])


if __name__ == "__main__":
    main()
