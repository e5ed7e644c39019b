"""The fraction of seeds that accrete (method 1) against distance, with Wilson intervals, for the standard row:
this survey's runs beside the Table 2 survey at paper fidelity (its committed summary, reports/table2/), with the
paper's accretion distances marked.

Outside Snakemake:
    python workflow/scripts/onset_figure.py --ours results/onsets/standard.csv \\
        --paper-fidelity reports/table2/standard.csv -o onset_fraction.png
"""

import argparse
import csv
import json
import sys
from pathlib import Path
from typing import Any

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

import matplotlib  # noqa: E402

matplotlib.use("Agg")

from _script import REPO, logged  # noqa: E402

from ringsim.diagnostics import onsets  # noqa: E402

CONFIDENCE = 0.68  # the intervals of the report's accretion distances (bootstrap.confidence)


def paper_standard(reference: str) -> tuple[float, float]:
    with open(reference, encoding="utf-8", newline="") as f:
        for row in csv.DictReader(f):
            if row["experiment"] == "restitution" and row["value"] == "bridges":
                return float(row["begins_km"]), float(row["continuous_km"])
    raise ValueError(f"{reference}: no standard row (restitution, bridges)")


def draw(series: list[tuple[str, onsets.OnsetTable]], reference: str, output: str, survey: dict[str, Any]) -> None:
    from _figures_common import COLOURS, finish, new_figure, note

    fig, axes = new_figure(1, 1, 8.0, 5.2)
    ax = axes[0, 0]
    begins, continuous = paper_standard(reference)
    ax.axvline(begins / 1e3, color="0.4", ls="--", lw=1)
    ax.axvline(continuous / 1e3, color="0.4", ls=":", lw=1)
    ax.text(begins / 1e3, 1.04, " paper: begins", fontsize=7.5, color="0.3", transform=ax.get_xaxis_transform())
    ax.text(continuous / 1e3, 1.04, " continuous", fontsize=7.5, color="0.3", transform=ax.get_xaxis_transform())
    drawn = 0
    rests = []
    for k, (label, table) in enumerate(series):
        runs = table.select("standard", "all")
        if not runs:
            continue
        rows = onsets.fractions(runs, CONFIDENCE)
        x = [r["a_km"] / 1e3 + (k - 0.5) * 0.15 for r in rows]  # a small offset keeps the two series apart
        y = [r["fraction"] for r in rows]
        # max(0, ...): at a fraction of 0 or 1 the interval's end sits on it up to rounding
        err = [[max(0.0, r["fraction"] - r["lo"]) for r in rows], [max(0.0, r["hi"] - r["fraction"]) for r in rows]]
        seeds = sorted({r["seeds"] for r in rows})
        seeds_text = f"{seeds[0]}" if len(seeds) == 1 else f"{seeds[0]}-{seeds[-1]}"
        ax.errorbar(
            x, y, yerr=err, fmt="o-", ms=4, lw=1, capsize=2, color=COLOURS[k], label=f"{label} ({seeds_text} seeds)"
        )
        drawn += 1
        rests.append(f"{label}: {len(runs)} runs, {sum(r['wall_seconds'] for r in runs) / 3600:.3g} core-h")
    if not drawn:
        note(ax, "no runs of the standard case")
    ax.set_xlabel("distance from Saturn a [1000 km]")
    ax.set_ylabel("fraction of seeds that accrete (method 1)")
    ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    extra = (
        f"Bars: Wilson {CONFIDENCE:.0%} intervals of the binomial fraction. " + "; ".join(rests) + ". "
        "Dashed and dotted: the paper's accretion begins and continuous accretion (Table 2, 20 seeds every 1000 km)."
    )
    finish(fig, output, "Fraction of seeds that accrete, standard case", survey, extra=extra)


def main() -> None:
    sm = _sm
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ours", help="this survey's onsets of the standard experiment (results/onsets/standard.csv)")
    parser.add_argument("--paper-fidelity", default=str(REPO / "reports" / "table2" / "standard.csv"))
    parser.add_argument("--reference", default=str(REPO / "reports" / "reference" / "table2.csv"))
    parser.add_argument("--survey", default="{}", help="JSON with the survey's label (as the workflow passes it)")
    parser.add_argument("-o", "--output", required=True)
    if sm is not None:
        ours, fidelity, reference = sm.input.ours, sm.input.paper_fidelity, sm.input.reference
        survey, output, log = json.loads(sm.params.survey), sm.output[0], sm.log[0]
    else:
        args = parser.parse_args()
        ours, fidelity, reference = args.ours, args.paper_fidelity, args.reference
        survey, output, log = json.loads(args.survey), args.output, None
    with logged(log) as logger:
        committed = onsets.read_csv(fidelity)
        label = committed.provenance.get("survey", "Table 2 at paper fidelity")
        partial = committed.provenance.get("status", "").startswith("partial")
        series = [(f"{label} (reports/table2{', partial' if partial else ''})", committed)]
        if ours:
            mine = onsets.read_csv(ours)
            if mine.runs != committed.runs:  # a Table 2 survey that has just written what is committed: once
                series.append((str(survey.get("label") or mine.provenance.get("survey", "this survey")), mine))
        draw(series, reference, output, survey)
        logger.info("wrote %s (%d series)", output, len(series))


if __name__ == "__main__":
    main()
