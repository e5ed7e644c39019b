"""One refinement round of a value's distances (ringsim.survey.refine): reads the accretion outcome (method 1) of every
run planned so far and writes the distances so far plus the midpoints of the brackets where it changes. With
"round": "final", lists the final plan's points and run files (final.json, what gather reads).

Outside Snakemake:
    python workflow/scripts/refine.py --refinement '{"coarse": [...], "resolution": 1000, ...}' \\
        --previous round~1.json -o round~2.json results/runs/standard/a_km~*/seed~*.nc
"""

import argparse
import json
import sys
from pathlib import Path

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

from _script import logged  # noqa: E402

from ringsim.diagnostics import onsets  # noqa: E402
from ringsim.survey.refine import Refinement, brackets, next_distances  # noqa: E402


def outcomes_of(files: list[str]) -> dict[int, tuple[int, int]]:
    """a_km -> (seeds that accrete, seeds run) from run files."""
    runs = onsets.from_runs(files, "", "", "", "").runs
    return {int(f["a_km"]): (int(f["accreting"]), int(f["seeds"])) for f in onsets.fractions(runs, 0.68)}


def write_json(data: dict, output: str) -> None:
    Path(output).parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(output).with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    tmp.replace(output)


def final(files: list[str], spec: dict, planned: list[int], output: str) -> None:
    """The final plan's points (label, a_km, seed) with their run files, in the order the workflow lists them."""
    seeds = range(1, int(spec["seeds"]) + 1)
    points = [[spec["value"], a, s] for a in planned for s in seeds]
    if len(points) != len(files):
        raise ValueError(f"{len(files)} run files for the {len(points)} points of the final plan")
    write_json({**spec, "distances": planned, "points": [p + [f] for p, f in zip(points, files, strict=True)]}, output)


def refine(files: list[str], spec: dict, previous: str | None, output: str, log: str | None) -> None:
    refinement = Refinement(tuple(spec["coarse"]), int(spec["resolution"]))
    with logged(log) as logger:
        planned = json.loads(Path(previous).read_text(encoding="utf-8"))["distances"] if previous else spec["coarse"]
        if spec["round"] == "final":
            final(files, spec, planned, output)
            logger.info("%s %s: %d distances, %d runs", spec["experiment"], spec["value"], len(planned), len(files))
            return
        outcomes = outcomes_of(files)
        missing = sorted(set(planned) - set(outcomes))
        if missing:
            raise ValueError(f"round {spec['round']}: no run files at the planned distances {missing} km")
        added = next_distances(outcomes, refinement)
        plan = {
            **spec,
            "outcomes": {str(a): list(kn) for a, kn in outcomes.items()},
            "brackets": [list(b) for b in brackets(outcomes, refinement)],
            "added": added,
            "distances": sorted({*planned, *added}),
        }
        write_json(plan, output)
        logger.info(
            "%s %s round %d/%d: outcomes %s; adds %s",
            spec["experiment"],
            spec["value"],
            spec["round"],
            spec["rounds"],
            plan["outcomes"],
            f"{added} km" if added else "nothing",
        )


def main() -> None:
    sm = _sm
    if sm is not None:
        previous = sm.input.previous[0] if sm.input.previous else None
        refine(list(sm.input.runs), json.loads(sm.params.refinement), previous, sm.output[0], sm.log[0])
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="the run files of every distance planned so far")
    parser.add_argument(
        "--refinement",
        required=True,
        help="JSON: experiment, value, round (or final), rounds, seeds, coarse, resolution",
    )
    parser.add_argument("--previous", help="the previous round's plan (none for round 1)")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    refine(args.runs, json.loads(args.refinement), args.previous, args.output, None)


if __name__ == "__main__":
    main()
