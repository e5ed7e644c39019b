"""Draws the accuracy-versus-cost figure from `ringsim bench --study accuracy --json`
(results/bench/accuracy_cost.json): error against wall time per orbit of the standard scene, one panel per error
measure and one curve per numerical knob through its values, the default value marked. Log axes; a setting whose
error is 0 by construction (the most accurate value, the reference of its knob's ε_n change, spin and c_total
errors) sits on the panel's bottom edge.

Outside Snakemake:
    python workflow/scripts/accuracy_figure.py --json results/bench/accuracy_cost.json \\
        --survey-config config/config.yaml -o accuracy_cost.png
"""

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

# Snakemake runs a copy of this file from .snakemake/scripts/: its `snakemake` object knows the real folder
_sm = globals().get("snakemake")
sys.path.insert(0, str(_sm.scriptdir) if _sm is not None else str(Path(__file__).resolve().parent))

import matplotlib  # noqa: E402

matplotlib.use("Agg")

from _script import logged, plan_from_config  # noqa: E402

PANELS = (
    ("eps_n", r"$\epsilon_n$ error $|\epsilon_n - \epsilon_n^{target}|$"),
    ("eps_n_change", r"$\epsilon_n$ change $|\epsilon_n - \epsilon_n^{most\ accurate}|$"),
    ("energy", r"energy-integral drift $|\Delta E/E|$ per orbit"),
    ("aggregate_spin", r"aggregate spin error $|\Delta\omega_z/\Omega|$"),
    ("c_total", r"$c_{total}$ deviation (relative)"),
)
MARKERS = ("o", "s", "^", "D", "P", "X", "h")  # no "v": it marks the zero errors


def _finite_positive(x: Any) -> bool:
    return isinstance(x, int | float) and math.isfinite(x) and x > 0


def _value_text(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def draw(results: dict[str, Any], output: str, survey: dict[str, Any]) -> None:
    import matplotlib.pyplot as plt
    from _figures_common import COLOURS, finish, new_figure, note
    from matplotlib.lines import Line2D
    from matplotlib.ticker import FuncFormatter
    from matplotlib.transforms import blended_transform_factory

    knobs = results["knobs"]
    rows = [r for r in results["rows"] if _finite_positive(r.get("s_per_orbit"))]
    style = {k["knob"]: (COLOURS[i % len(COLOURS)], MARKERS[i % len(MARKERS)]) for i, k in enumerate(knobs)}
    fig, axes = new_figure(2, 3, 15.0, 8.4)
    for ax in axes.flat[len(PANELS) :]:
        ax.set_visible(False)
    for ax, (measure, ylabel) in zip(axes.flat, PANELS, strict=False):
        ax.set_xscale("log")
        ax.set_yscale("log")
        on_edge = blended_transform_factory(ax.transData, ax.transAxes)
        drawn = 0
        for knob in knobs:
            mine = [r for r in rows if r["knob"] == knob["knob"] and r["errors"].get(measure) is not None]
            if not mine:
                continue
            colour, marker = style[knob["knob"]]
            pos = [r for r in mine if _finite_positive(r["errors"][measure])]
            if pos:
                ax.plot(
                    [r["s_per_orbit"] for r in pos],
                    [r["errors"][measure] for r in pos],
                    color=colour,
                    marker=marker,
                    ms=5,
                    lw=1.3,
                )
                for r in pos:
                    if r["default"]:
                        continue  # the star marks it, and the legend names its value
                    ax.annotate(
                        _value_text(r["value"]),
                        (r["s_per_orbit"], r["errors"][measure]),
                        textcoords="offset points",
                        xytext=(4, 3),
                        fontsize=6.5,
                        color=colour,
                    )
                drawn += len(pos)
            for r in mine:
                if r["errors"][measure] == 0:  # the reference of a relative measure: 0 by construction
                    ax.plot(
                        r["s_per_orbit"],
                        0.0,
                        marker="v",
                        ms=6,
                        mfc="none",
                        mec=colour,
                        transform=on_edge,
                        clip_on=False,
                    )
                if r["default"] and _finite_positive(r["errors"][measure]):
                    ax.plot(r["s_per_orbit"], r["errors"][measure], marker="*", ms=13, mfc="none", mec="black", mew=1.1)
        if not drawn:
            note(ax, "no setting has a nonzero error of this kind")
        plain = FuncFormatter(lambda v, _pos: f"{v:g}")
        ax.xaxis.set_major_formatter(plain)
        ax.xaxis.set_minor_formatter(plain)
        ax.tick_params(axis="x", which="minor", labelsize=7)
        ax.set_xlabel("wall time per orbit of the standard scene [s]")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="major", color="0.88", lw=0.6)
    handles = [
        Line2D(
            [],
            [],
            color=style[k["knob"]][0],
            marker=style[k["knob"]][1],
            lw=1.3,
            label=(
                f"{k['label']} (default {_value_text(k['default'])})"
                if len(k["values"]) > 1
                else f"{k['label']}: {_value_text(k['default'])}, the default scene"
            ),
        )
        for k in knobs
    ]
    handles.append(Line2D([], [], ls="none", marker="*", ms=11, mfc="none", mec="black", label="default value"))
    handles.append(Line2D([], [], ls="none", marker="v", ms=6, mfc="none", mec="0.3", label="error 0 (the reference)"))
    s = results["settings"]
    extra = (
        f"ringsim bench --study accuracy, {results['size']} size: the standard scene at "
        f"a = {results['a_km']:,.0f} km in paper mode, median of {s['repeats']} interleaved runs of {s['orbits']:g} "
        f"orbits; CPU: {results['cpu']}; "
        f"{results.get('software', '')}"
    )
    finish(
        fig,
        output,
        "Accuracy against cost of the numerical knobs",
        survey,
        extra=extra,
        handles=handles,
        handles_title="knob (points: its values; lines join them in order)",
    )
    plt.close("all")


def main() -> None:
    sm = _sm
    if sm is not None:
        with logged(sm.log[0]) as logger:
            results = json.loads(Path(sm.input[0]).read_text(encoding="utf-8"))
            draw(results, sm.output[0], json.loads(sm.params.survey))
            logger.info("wrote %s from %s", sm.output[0], sm.input[0])
        return
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", required=True, help="ringsim bench --study accuracy --json output")
    parser.add_argument("--survey-config", help="survey configuration for the labels (default: none)")
    parser.add_argument("-o", "--output", required=True, help="the PNG to write")
    args = parser.parse_args()
    survey: dict[str, Any] = {"label": "accuracy study", "reduced": ""}
    if args.survey_config:
        from ringsim.survey.plan import survey_info

        survey = survey_info(plan_from_config(args.survey_config))
    with logged(None) as logger:
        draw(json.loads(Path(args.json).read_text(encoding="utf-8")), args.output, survey)
        logger.info("wrote %s", args.output)


if __name__ == "__main__":
    main()
