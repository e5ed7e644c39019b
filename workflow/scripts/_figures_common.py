"""What the figure scripts share: the paper's reference values (read from reports/reference), axis labels with
the datasets' units, legend labels of an experiment's values, the survey footer, notes for empty panels, the
accretion-distance marks and the curve helpers (NaN-tolerant)."""

from __future__ import annotations

import math
import re
import textwrap
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402
from _text import read_csv, same_label  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.layout_engine import ConstrainedLayoutEngine, TightLayoutEngine  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

FloatArray = npt.NDArray[np.float64]

DPI = 110
NO_AGGREGATE = "no aggregate formed in these runs"
NO_DATA = "no data in these runs"
COLOURS = plt.get_cmap("tab10").colors  # type: ignore[attr-defined]  # a ListedColormap; the stub says Colormap

# Text-value ids of the analysis parameters the paper states for the figures (reports/reference/text_values.yaml)
TEXT_IDS = {
    "fig2_q": "fig2_q_h",
    "fig2_m": "fig2_m_x",
    "fig3_q": "fig3_q_h",
    "fig3_m": "fig3_m_x",
    "fig5_q": "fig5_q_h",
    "omega_acc_limit": "fig11_omega_acc_upper_limit",
    "roche_b": "fig12_roche_b_over_a",
    "roche_c": "fig12_roche_c_over_a",
    "synchronous": "rotation_aggregate_synchronous",
    "standard_range": "abstract_standard_accretion_range",
}

# How each experiment's dimension reads in a legend (mathtext)
DIM_SYMBOLS = {
    "omega0_over_omega": r"$\omega_0/\Omega$",
    "dt_orbits": r"$\Delta T$",
    "n_particles": r"$N$",
    "eps_n": r"$\epsilon_n$",
    "k_f": r"$k_f$",
    "tau": r"$\tau$",
}
DIM_UNITS = {"dt_orbits": "orbits"}

# Symbols of the plotted quantities (mathtext); the units come from the datasets
SYMBOLS = {
    "p_accreted_2": r"fraction of runs accreting",
    "p_accreted_8": r"fraction of runs accreting",
    "aggregate_time_fraction": r"fraction of time with aggregates",
    "mean_H_q": r"$\langle H_q \rangle$",
    "mean_H_q_scaled": r"$\langle H_q \rangle$ (scaled $q_H$)",
    "mean_renyi": r"$\langle H_q \rangle$",
    "omega_acc": r"$\omega_{acc}$",
    "omega_acc_over_coll": r"$\omega_{acc}/\omega_{coll}$",
    "r_p": r"$r_p$",
    "a_km": r"distance from Saturn $a$",
    "time": r"time $t$",
    "renyi": r"$H_q$",
    "ts_aggregate_spin_z_over_omega": r"$\langle\omega_z\rangle/\Omega$",
    "spin_z_over_omega": r"$\omega_z/\Omega$",
}

UNIT_TEXT = {
    "m s-1": r"m s$^{-1}$",
    "kg m-2": r"kg m$^{-2}$",
    "kg m-3": r"kg m$^{-3}$",
    "s-1": r"s$^{-1}$",
    "rad s-1": r"rad s$^{-1}$",
    "degree": "deg",
}


# --------------------------------------------------------------------------------------------------------------------
# Numbers


def nanmean(values: Any, axis: int | None = None) -> Any:
    """np.nanmean without the empty-slice warning (all-NaN gives NaN)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)
        return np.nanmean(np.asarray(values, dtype=np.float64), axis=axis)


def finite(values: Any) -> FloatArray:
    """The finite numbers of an array, or of a list of arrays of any shapes, flattened."""
    if isinstance(values, (list, tuple)):
        parts = [np.asarray(v, dtype=np.float64).ravel() for v in values]
        arr = np.concatenate(parts) if parts else np.zeros(0)
    else:
        arr = np.asarray(values, dtype=np.float64).ravel()
    return arr[np.isfinite(arr)]


def any_positive(values: Any) -> bool:
    arr = finite(values)
    return bool(np.any(arr > 0))


def fmt_km(value: float) -> str:
    """140000 -> '140 000'."""
    return f"{value:,.0f}".replace(",", "\u2009") if math.isfinite(value) else "–"


# --------------------------------------------------------------------------------------------------------------------
# The paper's values


@dataclass
class Reference:
    """The paper's published numbers (data files of reports/reference/)."""

    rows: list[dict[str, str]] = field(default_factory=list)
    text: dict[str, dict[str, Any]] = field(default_factory=dict)

    sources: dict[str, str] = field(default_factory=dict)

    @classmethod
    def load(cls, *folders: str | Path | None) -> Reference:
        """Reads table1.csv, table2.csv and text_values.yaml, each from the first of `folders` that has it (the
        rule's reference_dir may be a cache holding only the file Snakemake tracks)."""
        ref = cls()
        roots = [Path(f) for f in folders if f]

        def find(name: str) -> Path | None:
            for root in roots:
                if (root / name).is_file():
                    ref.sources[name] = str(root / name)
                    return root / name
            return None

        for name in ("table1.csv", "table2.csv"):
            path = find(name)
            if path is not None:
                ref.rows.extend(read_csv(path))
        path = find("text_values.yaml")
        if path is not None:
            import yaml

            data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
            for entry in data.get("values", []) or []:
                if isinstance(entry, dict) and "id" in entry:
                    ref.text[str(entry["id"])] = entry
        return ref

    def distances(self, experiment: str, label: str) -> tuple[float, float] | None:
        """(begins_km, continuous_km) of the paper's Table 1/2 row for an experiment's value label."""
        for row in self.rows:
            if row.get("experiment") == experiment and same_label(row.get("value", ""), label):
                return _float(row.get("begins_km")), _float(row.get("continuous_km"))
        return None

    def table_of(self, experiment: str) -> str:
        for row in self.rows:
            if row.get("experiment") == experiment:
                return "Table 1" if experiment in ("omega0", "gravity_dt", "particles") else "Table 2"
        return "Table"

    def number(self, key: str) -> float | None:
        """A scalar of text_values.yaml by the short keys of TEXT_IDS (None when the entry is missing)."""
        entry = self.text.get(TEXT_IDS.get(key, key))
        if entry is None:
            return None
        value = entry.get("value")
        if isinstance(value, (int, float)):
            return float(value)
        return None

    def pair(self, key: str) -> tuple[float, float] | None:
        entry = self.text.get(TEXT_IDS.get(key, key))
        if entry is None:
            return None
        value = entry.get("value")
        if isinstance(value, list) and len(value) == 2:
            return float(value[0]), float(value[1])
        return None

    def matching(self, figure: str, quantity_pattern: str) -> list[dict[str, Any]]:
        """Entries of one figure whose quantity matches a regular expression."""
        rx = re.compile(quantity_pattern, re.IGNORECASE)
        return [e for e in self.text.values() if e.get("figure") == figure and rx.search(str(e.get("quantity", "")))]


def _float(text: str | None) -> float:
    try:
        return float(text) if text not in (None, "") else math.nan
    except ValueError:
        return math.nan


# --------------------------------------------------------------------------------------------------------------------
# Labels


def unit_text(attrs: dict[str, Any]) -> str:
    """Axis-label units from a variable's attributes ('1' reads as dimensionless, or as orbital periods when the
    long name says so)."""
    units = str(attrs.get("units", "")).strip()
    long_name = str(attrs.get("long_name", ""))
    if units in ("", "1"):
        if "per orbital period" in long_name:
            return r"orbit$^{-1}$"
        if "orbital period" in long_name:
            return "orbital periods"
        return "dimensionless"
    return UNIT_TEXT.get(units, units)


def axis_label(name: str, attrs: dict[str, Any], symbol: str | None = None) -> str:
    return f"{symbol or SYMBOLS.get(name, name)} [{unit_text(attrs)}]"


def value_label(ds: Any, label: str, with_q: bool = False) -> str:
    """Legend text of one value of an experiment: '$\\omega_0/\\Omega$ = 100', 'ε_n(v_n) (Bridges)', 'N = 80'."""
    dim = str(ds.attrs.get("dim", ""))
    text = str(label)
    if text == "all":
        text = str(ds.attrs.get("experiment", "standard"))
    elif dim == "eps_n" and text == "bridges":
        text = r"$\epsilon_n(v_n)$ (Bridges et al.)"
    elif dim == "k_f" and same_label(text, "0"):
        text = r"$k_f$ = 0 (no friction)"
    elif dim == "sizes":
        text = text.replace("_", " ")
    elif dim in DIM_SYMBOLS:
        unit = DIM_UNITS.get(dim)
        text = f"{DIM_SYMBOLS[dim]} = {text}" + (f" {unit}" if unit else "")
    elif dim:
        text = f"{dim} = {text}"
    if with_q and "q_H" in ds.coords:
        q = float(ds["q_H"].sel(value=label).values)
        text += f" ($q_H$ = {q:g})"
    return text


# --------------------------------------------------------------------------------------------------------------------
# Figures


def new_figure(nrows: int, ncols: int, width: float, height: float, **kw: Any) -> tuple[Figure, Any]:
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, height), layout="constrained", squeeze=False, **kw)
    return fig, axes


def finish(
    fig: Figure,
    output: str,
    title: str,
    survey: dict[str, Any],
    datasets: Sequence[Any] = (),
    extra: str = "",
    handles: Sequence[Any] = (),
    handles_title: str = "",
) -> None:
    """Suptitle with the survey label, a wrapped footer with what the survey reduces and what the figure rests on,
    and the PNG."""
    label = str(survey.get("label") or (datasets[0].attrs.get("survey") if datasets else "") or "survey")
    reduced = str(survey.get("reduced") or (datasets[0].attrs.get("reduced") if datasets else "") or "")
    width_in = fig.get_size_inches()[0]
    chars = max(60, int(width_in * 17))
    fig.suptitle("\n".join(textwrap.wrap(f"{title} — ringsim {label}", max(60, int(width_in * 11)))), fontsize=11)
    parts = [f"ringsim {label}" + (f" (reduced: {reduced})" if reduced else " (the paper's full survey)")]
    rests = []
    for ds in datasets:
        try:
            rests.append(
                f"{ds.attrs.get('experiment', '?')}: {int(ds.attrs.get('n_runs', 0))} runs, "
                f"{float(ds.attrs.get('cpu_hours', math.nan)):.3g} CPU-h"
            )
        except (TypeError, ValueError):
            continue
    if rests:
        parts.append("data: " + "; ".join(rests))
    if extra:
        parts.append(extra)
    lines: list[str] = []
    for part in parts:
        lines.extend(textwrap.wrap(part, chars))
    height_in = fig.get_size_inches()[1]
    line_h = 7.5 * 1.35 / 72.0
    bottom = (len(lines) * line_h + 0.08) / height_in
    if handles:  # a figure legend between the panels and the footer
        ncols = min(4, len(handles))
        rows = math.ceil(len(handles) / ncols) + (1 if handles_title else 0)
        fig.legend(
            handles=list(handles),
            loc="lower center",
            bbox_to_anchor=(0.5, bottom),
            ncols=ncols,
            fontsize=7.5,
            title=handles_title or None,
            title_fontsize=7.5,
            frameon=True,
        )
        bottom += (rows * 0.19 + 0.12) / height_in
    engine = fig.get_layout_engine()
    if isinstance(engine, ConstrainedLayoutEngine | TightLayoutEngine):
        engine.set(rect=(0.0, bottom, 1.0, 1.0 - bottom))  # (left, bottom, width, height)
    fig.text(0.01, 0.01, "\n".join(lines), fontsize=7.5, color="0.25", ha="left", va="bottom", family="sans-serif")
    Path(output).parent.mkdir(parents=True, exist_ok=True)
    fig.set_dpi(DPI)
    if engine is not None:
        engine.execute(fig)  # a first layout pass: constrained layout settles on the second (mathtext titles)
    fig.savefig(output, dpi=DPI)
    plt.close(fig)


def note(ax: Axes, text: str, y: float = 0.5, size: float = 9.0) -> None:
    """A boxed message in the middle of a panel that has nothing (or too little) to show."""
    ax.text(
        0.5,
        y,
        "\n".join(textwrap.wrap(text, 38)),
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize=size,
        color="0.2",
        bbox={"boxstyle": "round,pad=0.4", "fc": "lightyellow", "ec": "0.6", "alpha": 0.9},
        zorder=20,
    )


def missing(ax: Axes, experiment: str) -> None:
    """A panel of an experiment the survey does not run."""
    note(ax, f"experiment '{experiment}' is not part of this survey")
    ax.set_xticks([])
    ax.set_yticks([])


def km_axis(ax: Axes, attrs: dict[str, Any]) -> None:
    """x axis in distance from Saturn, ticks in thousands of the dataset's unit."""
    unit = unit_text(attrs) if attrs else "km"
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _pos: f"{x / 1000:g}"))
    ax.set_xlabel(f"{SYMBOLS['a_km']} [$10^3$ {unit}]")


def rp_constant(analysis: Any) -> float | None:
    """C in r_p = C / a (r_p scales as 1/a at fixed density and size), when it is the same for all points."""
    if "r_p" not in analysis:
        return None
    a = np.asarray(analysis["a_km"].values, dtype=np.float64)
    c = np.asarray(analysis["r_p"].values, dtype=np.float64) * a[None, :]
    c = c[np.isfinite(c) & (c > 0)]
    if not c.size or (c.max() - c.min()) > 1e-6 * c.max():
        return None
    return float(c.mean())


def rp_axis(ax: Axes, analysis: Any) -> bool:
    """A top axis in r_p (identical particles) when r_p = C/a holds for every value of the experiment."""
    c = rp_constant(analysis)
    if c is None:
        return False

    def forward(a: Any) -> Any:
        a = np.asarray(a, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(a > 0, c / np.where(a > 0, a, 1.0), np.inf)

    sec = ax.secondary_xaxis("top", functions=(forward, forward))
    sec.set_xlabel(axis_label("r_p", analysis["r_p"].attrs, r"$r_p$ (identical particles)"), fontsize=8)
    sec.tick_params(labelsize=7)
    sec.xaxis.set_major_formatter(FuncFormatter(lambda x, _pos: f"{x:.3g}"))
    return True


def errorbar(
    ax: Axes,
    x: Any,
    y: Any,
    yerr: Any = None,
    label: str | None = None,
    color: Any = None,
    **kw: Any,
) -> bool:
    """Points (and a line through the finite ones) with error bars; returns whether anything finite was drawn."""
    x = np.asarray(x, dtype=np.float64).ravel()
    y = np.asarray(y, dtype=np.float64).ravel()
    ok = np.isfinite(x) & np.isfinite(y)
    if not ok.any():
        # keep the legend entry so the reader sees which series had nothing
        ax.plot([], [], label=f"{label} (no data)" if label else None, color=color, **kw)
        return False
    err = None
    if yerr is not None:
        e = np.asarray(yerr, dtype=np.float64)
        if e.ndim == 2:
            err = np.where(np.isfinite(e[:, ok]), np.clip(e[:, ok], 0, None), 0.0)
        else:
            err = np.where(np.isfinite(e.ravel()[ok]), e.ravel()[ok], 0.0)
    kw.setdefault("marker", "o")
    kw.setdefault("ms", 4)
    kw.setdefault("capsize", 2)
    ax.errorbar(x[ok], y[ok], yerr=err, label=label, color=color, **kw)
    return True


def mark_distances(
    ax: Axes,
    experiment: str,
    analysis: Any,
    ref: Reference,
    colours: dict[str, Any],
    labels: Iterable[str] | None = None,
) -> tuple[bool, bool]:
    """The paper's (Table 1/2) and our accretion distances of each value as small markers: paper at the top of
    the panel (open), ours at the bottom (filled, with the bootstrap interval). Returns (paper shown, ours shown)."""
    import matplotlib.transforms as mtransforms

    trans = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
    values = list(labels) if labels is not None else [str(v) for v in analysis["value"].values]
    paper_any = ours_any = False
    for k, label in enumerate(values):
        colour = colours.get(label, "k")
        dy = 0.035 * k
        paper = ref.distances(experiment, label)
        if paper is not None:
            for km, marker in zip(paper, ("v", "s"), strict=True):
                if math.isfinite(km):
                    ax.plot(
                        [km],
                        [0.965 - dy],
                        marker=marker,
                        mfc="white",
                        mec=colour,
                        mew=1.4,
                        ms=6,
                        transform=trans,
                        clip_on=False,
                        zorder=15,
                    )
                    paper_any = True
        if "begins_km" in analysis:
            row = analysis.sel(value=label)
            for row_k, (key, marker) in enumerate((("begins", "^"), ("continuous", "s"))):
                km = float(row[f"{key}_km"].values)
                if not math.isfinite(km):
                    continue
                lo = float(row[f"{key}_lo_km"].values) if f"{key}_lo_km" in row else math.nan
                hi = float(row[f"{key}_hi_km"].values) if f"{key}_hi_km" in row else math.nan
                y = 0.03 + 2 * dy + row_k * 0.035  # begins and continuous on rows of their own
                if math.isfinite(lo) and math.isfinite(hi) and hi > lo:
                    ax.plot([lo, hi], [y, y], color=colour, lw=1.0, transform=trans, zorder=14)
                ax.plot([km], [y], marker=marker, color=colour, ms=6, transform=trans, clip_on=False, zorder=15)
                ours_any = True
    return paper_any, ours_any


def include_paper_range(ax: Axes, experiment: str, ref: Reference, labels: Iterable[str]) -> None:
    """Widens the x range so that the paper's marks of the plotted values are visible."""
    kms: list[float] = []
    for label in labels:
        d = ref.distances(experiment, label)
        if d is not None:
            kms.extend(v for v in d if math.isfinite(v))
    if not kms:
        return
    lo, hi = ax.get_xlim()
    pad = 0.03 * (max(hi, max(kms)) - min(lo, min(kms)))
    ax.set_xlim(min(lo, min(kms) - pad), max(hi, max(kms) + pad))


def marker_legend_handles(paper_table: str, paper: bool, ours: bool) -> list[Line2D]:
    handles = []
    if paper:
        handles += [
            Line2D([], [], ls="", marker="v", mfc="white", mec="k", label=f"paper {paper_table}: accretion begins"),
            Line2D([], [], ls="", marker="s", mfc="white", mec="k", label=f"paper {paper_table}: continuous accretion"),
        ]
    if ours:
        handles += [
            Line2D([], [], ls="-", lw=1, marker="^", color="k", label="ours: accretion begins (68% bootstrap)"),
            Line2D([], [], ls="-", lw=1, marker="s", color="k", label="ours: continuous accretion (68% bootstrap)"),
        ]
    return handles


def colour_map(labels: Sequence[str]) -> dict[str, Any]:
    return {label: COLOURS[k % len(COLOURS)] for k, label in enumerate(labels)}


def labels_of(ds: Any) -> list[str]:
    return [str(v) for v in ds["value"].values]


@dataclass
class Inputs:
    """What one figure reads: analyses and datasets by experiment name, run files, the survey's labels, the
    paper's values and where the PNG goes."""

    analyses: dict[str, Any]
    datasets: dict[str, Any]
    runs: list[str]
    survey: dict[str, Any]
    ref: Reference
    output: str
    logger: Any

    def analysis(self, name: str) -> Any | None:
        return self.analyses.get(name)

    def dataset(self, name: str) -> Any | None:
        return self.datasets.get(name)

    def all_datasets(self) -> list[Any]:
        return list(self.datasets.values()) or list(self.analyses.values())

    def finish(self, fig: Figure, title: str, **kw: Any) -> None:
        """The figure's footer and PNG (`finish`), resting on every dataset given."""
        finish(fig, self.output, title, self.survey, self.all_datasets(), **kw)

    def absent(self, fig: Figure, axes: Iterable[Axes], experiment: str, title: str) -> None:
        """A figure of an experiment the survey does not run: every panel says so."""
        for ax in axes:
            missing(ax, experiment)
        self.finish(fig, title)
