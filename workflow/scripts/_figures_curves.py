"""Figures drawn from the analysed and gathered datasets: Figs. 3, 4 and 6-11 (curves against distance or
r_p)."""

from __future__ import annotations

import math
from typing import Any

import matplotlib
import matplotlib.transforms as mtransforms
import numpy as np
from _figures_common import (
    NO_AGGREGATE,
    NO_DATA,
    Inputs,
    axis_label,
    colour_map,
    errorbar,
    finite,
    fmt_km,
    include_paper_range,
    km_axis,
    labels_of,
    mark_distances,
    marker_legend_handles,
    missing,
    nanmean,
    new_figure,
    note,
    rp_axis,
    unit_text,
    value_label,
)
from matplotlib.axes import Axes
from matplotlib.ticker import FuncFormatter, NullFormatter

# Quantities that exist only when a clump formed: an all-NaN (or all-zero) panel of these says no aggregate formed
AGGREGATE_VARS = {
    "p_accreted_2",
    "p_accreted_8",
    "aggregate_time_fraction",
    "omega_acc",
    "omega_acc_over_coll",
    "spin_z_over_omega",
    "b_over_a",
    "c_over_a",
}


def _empty_note(ax: Axes, var: str, values: Any) -> None:
    """The note of a panel whose quantity has no finite value, or (for accretion measures) only zeros."""
    vals = finite(values)
    if var in AGGREGATE_VARS:
        if not vals.size or not np.any(vals != 0):
            note(ax, NO_AGGREGATE, y=0.55)
    elif not vals.size:
        note(ax, NO_DATA, y=0.55)


def value_panel(
    ax: Axes,
    inp: Inputs,
    experiment: str,
    var: str,
    title: str,
    scaled_q: bool = False,
    marks: bool = True,
) -> tuple[bool, bool]:
    """One curve per value of an experiment against distance, with error bars (Wilson interval for
    probabilities, standard error over seeds otherwise), the paper's and our accretion distances marked."""
    an = inp.analysis(experiment)
    ax.set_title(title, fontsize=9, loc="left")
    if an is None or var not in an:
        missing(ax, experiment)
        return False, False
    labels = labels_of(an)
    colours = colour_map(labels)
    a = np.asarray(an["a_km"].values, dtype=np.float64)
    for label in labels:
        row = an.sel(value=label)
        y = np.asarray(row[var].values, dtype=np.float64)
        if f"{var}_lo" in row and f"{var}_hi" in row:
            yerr: Any = np.vstack([y - row[f"{var}_lo"].values, row[f"{var}_hi"].values - y])
        elif f"{var}_sem" in row:
            yerr = row[f"{var}_sem"].values
        else:
            yerr = None
        errorbar(ax, a, y, yerr, label=value_label(an, label, with_q=scaled_q), color=colours[label])
    ax.set_ylabel(axis_label(var, an[var].attrs))
    km_axis(ax, an["a_km"].attrs)
    span = a.max() - a.min() if a.size > 1 else 10000.0
    ax.set_xlim(a.min() - 0.08 * span, a.max() + 0.08 * span)
    if var.startswith("p_accreted") or var == "aggregate_time_fraction":
        extra = 0.07 * len(labels)
        ax.set_ylim(-0.12 - extra, 1.12 + 0.5 * extra)
    else:
        ax.margins(y=0.12 + 0.07 * len(labels))
    paper = ours = False
    if marks:
        include_paper_range(ax, experiment, inp.ref, labels)
        paper, ours = mark_distances(ax, experiment, an, inp.ref, colours, labels)
    rp_axis(ax, an)
    _empty_note(ax, var, an[var].values)
    ax.legend(fontsize=7, loc="best", framealpha=0.8)
    ax.grid(alpha=0.3)
    return paper, ours


def marks_handles(inp: Inputs, experiments: list[str], shown: list[tuple[bool, bool]]) -> list[Any]:
    """Legend entries of the accretion-distance marks drawn in any panel."""
    paper = any(p for p, _ in shown)
    ours = any(o for _, o in shown)
    tables = sorted({inp.ref.table_of(e) for e in experiments})
    return marker_legend_handles(" and ".join(tables), paper, ours)


MARKS_TITLE = "accretion distances, in the colour of each value (paper: top of a panel; ours: bottom)"


# --------------------------------------------------------------------------------------------------------------------
# Fig. 3 and 4: the standard experiment


def fig03(inp: Inputs) -> None:
    an = inp.analysis("standard")
    fig, axes = new_figure(1, 3, 14.0, 4.9)
    ax1, ax2, ax3 = axes[0]
    if an is None:
        return inp.absent(fig, axes[0], "standard", "Fig. 3: methods of detecting accretion")
    a = np.asarray(an["a_km"].values, dtype=np.float64)
    row = an.isel(value=0)
    dodge = 0.006 * (a.max() - a.min() if a.size > 1 else 10000.0)  # the two series side by side
    for k, (s, style) in enumerate((("2", "-"), ("8", "--"))):
        y = row[f"p_accreted_{s}"].values
        err = np.vstack([y - row[f"p_accreted_{s}_lo"].values, row[f"p_accreted_{s}_hi"].values - y])
        errorbar(
            ax1,
            a + (2 * k - 1) * dodge,
            y,
            err,
            label=f"clump surviving ≥ {s} orbits",
            color="k" if k == 0 else "0.4",
            ls=style,
            mfc="white" if s == "8" else None,
        )
    ax1.set_ylim(-0.1, 1.1)
    ax1.set_ylabel(axis_label("p_accreted_2", an["p_accreted_2"].attrs))
    ax1.set_title("(a) method 1: runs with a visible clump (Wilson 68%)", fontsize=9, loc="left")
    _empty_note(ax1, "p_accreted_2", np.concatenate([row["p_accreted_2"].values, row["p_accreted_8"].values]))
    rng = inp.ref.pair("standard_range")
    if rng is not None:
        ax1.axvspan(
            rng[0],
            rng[1],
            color="0.85",
            zorder=0,
            label=f"paper: accretion {fmt_km(rng[0])}–{fmt_km(rng[1])} km (abstract)",
        )
    errorbar(
        ax2,
        a,
        row["aggregate_time_fraction"].values,
        row["aggregate_time_fraction_sem"].values,
        label="seed mean ± s.e.m.",
        color="k",
    )
    ax2.set_ylim(-0.1, 1.1)
    ax2.set_ylabel(axis_label("aggregate_time_fraction", an["aggregate_time_fraction"].attrs))
    ax2.set_title("(b) method 2: fraction of time with an aggregate", fontsize=9, loc="left")
    _empty_note(ax2, "aggregate_time_fraction", row["aggregate_time_fraction"].values)
    errorbar(ax3, a, row["mean_H_q"].values, row["mean_H_q_sem"].values, label="seed mean ± s.e.m.", color="k")
    ax3.margins(y=0.15)
    q = float(an["q_H"].values[0]) if "q_H" in an.coords else math.nan
    ax3.set_ylabel(axis_label("mean_H_q", an["mean_H_q"].attrs))
    ax3.set_title(f"(c) method 3: Renyi entropy, $q_H$ = {q:g}, ~5 particles per cell", fontsize=9, loc="left")
    _empty_note(ax3, "mean_H_q", row["mean_H_q"].values)
    span = a.max() - a.min() if a.size > 1 else 10000.0
    for ax in (ax1, ax2, ax3):
        km_axis(ax, an["a_km"].attrs)
        lo, hi = a.min() - 0.08 * span, a.max() + 0.08 * span
        if rng is not None:
            lo, hi = min(lo, rng[0] - 0.03 * span), max(hi, rng[1] + 0.03 * span)
        ax.set_xlim(lo, hi)
        rp_axis(ax, an)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best", framealpha=0.8)
    seeds = finite(an["n_seeds"].values) if "n_seeds" in an else np.zeros(0)
    n = int(seeds.max()) if seeds.size else 0
    inp.finish(fig, "Fig. 3: methods of detecting accretion, standard case", extra=f"{n} seeds per distance")


def _nearest(values: Any, target: float) -> int:
    arr = np.asarray(values, dtype=np.float64)
    return int(np.argmin(np.abs(arr - target)))


def default_grid(ds: Any, q_index: int) -> int | None:
    """Index of the Renyi grid the gathered mean_H_q used (the one whose mean_renyi equals it)."""
    if "mean_H_q" not in ds or "mean_renyi" not in ds:
        return None
    target = np.asarray(ds["mean_H_q"].values, dtype=np.float64)
    best, best_diff = None, math.inf
    for g in range(ds.sizes["renyi_grid"]):
        vals = np.asarray(ds["mean_renyi"].isel(renyi_grid=g, renyi_q=q_index).values, dtype=np.float64)
        ok = np.isfinite(vals) & np.isfinite(target)
        if not ok.any():
            continue
        diff = float(np.max(np.abs(vals[ok] - target[ok])))
        if diff < best_diff:
            best, best_diff = g, diff
    return best if best_diff < 1e-6 else None


def fig04(inp: Inputs) -> None:
    ds = inp.dataset("standard")
    fig, axes = new_figure(1, 2, 12.0, 5.0)
    left, right = axes[0]
    if ds is None or "mean_renyi" not in ds:
        return inp.absent(fig, axes[0], "standard", "Fig. 4: Renyi grid and exponent")
    q_paper = inp.ref.number("fig3_q") or 5.0
    m_paper = inp.ref.number("fig3_m") or 10.0
    mr = ds["mean_renyi"].isel(value=0)
    mean = nanmean(mr.values, axis=1)  # (a_km, grid, q): seed mean
    a = np.asarray(ds["a_km"].values, dtype=np.float64)
    grids = [int(g) for g in ds["renyi_grid"].values]
    qs = [float(q) for q in ds["renyi_q"].values]
    qi = _nearest(qs, q_paper)
    gd = default_grid(ds, qi)
    cmap = matplotlib.colormaps["viridis"]
    for g_index, g in enumerate(grids):
        thick = g_index == gd
        colour = "k" if thick else cmap(g_index / max(1, len(grids) - 1))
        label = f"$m_x = m_y$ = {g}" + (" (default: ~5 particles per cell)" if thick else "")
        errorbar(
            left,
            a,
            mean[:, g_index, qi],
            None,
            label=label,
            color=colour,
            lw=2.6 if thick else 1.0,
            marker="*" if thick else "o",
            ms=9 if thick else 3.5,
            zorder=5 if thick else 3,
        )
    left.set_title(f"(left) grid subdivisions, $q_H$ = {qs[qi]:g}", fontsize=9, loc="left")
    gi = _nearest(grids, m_paper)
    for q_index, q in enumerate(qs):
        thick = q_index == qi
        colour = "k" if thick else cmap(q_index / max(1, len(qs) - 1))
        errorbar(
            right,
            a,
            mean[:, gi, q_index],
            None,
            label=f"$q_H$ = {q:g}",
            color=colour,
            lw=2.6 if thick else 1.0,
            marker="*" if thick else "o",
            ms=9 if thick else 3.5,
        )
    grid_note = "" if grids[gi] == int(m_paper) else f" (nearest stored grid to the paper's {m_paper:g})"
    right.set_title(f"(right) Renyi exponent, $m_x = m_y$ = {grids[gi]}{grid_note}", fontsize=9, loc="left")
    span = a.max() - a.min() if a.size > 1 else 10000.0
    for ax in (left, right):
        ax.set_ylabel(axis_label("mean_renyi", ds["mean_renyi"].attrs))
        km_axis(ax, ds["a_km"].attrs)
        ax.set_xlim(a.min() - 0.08 * span, a.max() + 0.08 * span)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best", framealpha=0.8)
    if not finite(mean).size:
        note(left, NO_DATA)
        note(right, NO_DATA)
    an = inp.analysis("standard")
    if an is not None:
        rp_axis(left, an)
        rp_axis(right, an)
    inp.finish(
        fig,
        "Fig. 4: Renyi entropy against the grid and the exponent, standard case",
        extra="seed means of H_q after the discarded start",
    )


# --------------------------------------------------------------------------------------------------------------------
# Fig. 6: r_p scaling with density


def fig06(inp: Inputs) -> None:
    an = inp.analysis("density")
    fig, axes = new_figure(1, 2, 12.0, 5.0, sharey=True, sharex=True)
    title = "Fig. 6: accuracy of the r_p scaling (internal density)"
    if an is None:
        return inp.absent(fig, axes[0], "density", title)
    groups: dict[str, list[tuple[str, str]]] = {}
    for label in labels_of(an):
        rho, _, eps = label.partition("_")
        groups.setdefault(eps, []).append((rho, label))
    panels = [("bridges", r"(left) $\epsilon_n(v_n)$ of Bridges et al."), ("0.5", r"(right) $\epsilon_n$ = 0.5")]
    for eps in groups:
        if eps not in {p for p, _ in panels}:
            panels.append((eps, f"$\\epsilon_n$ = {eps}"))
    colours = colour_map(list(dict.fromkeys(label.partition("_")[0] for label in labels_of(an))))
    for k, (eps, text) in enumerate(panels[:2]):
        ax = axes[0][k]
        ax.set_title(text, fontsize=9, loc="left")
        members = groups.get(eps, [])
        if k == 1:
            for extra, _ in panels[2:]:
                members = members + groups.get(extra, [])
        if not members:
            note(ax, f"no '{eps}' series in this survey (labels '<density>_{eps}')")
        for rho, label in members:
            row = an.sel(value=label)
            errorbar(
                ax,
                row["r_p"].values,
                row["mean_H_q"].values,
                row["mean_H_q_sem"].values,
                label=f"$\\rho$ = {rho} kg m$^{{-3}}$" + ("" if label.endswith(eps) else f" ({label})"),
                color=colours[rho],
            )
            for x, y, km in zip(row["r_p"].values, row["mean_H_q"].values, an["a_km"].values, strict=True):
                if math.isfinite(x) and math.isfinite(y):
                    ax.annotate(
                        f"{km / 1000:g}",
                        (x, y),
                        textcoords="offset points",
                        xytext=(3, 4),
                        fontsize=6,
                        color=colours[rho],
                    )
        if members and not finite([an.sel(value=lab)["mean_H_q"].values for _, lab in members]).size:
            note(ax, NO_DATA)
        ax.set_xlabel(axis_label("r_p", an["r_p"].attrs, r"$r_p$ (identical particles)"))
        if k == 0:
            ax.invert_xaxis()  # shared with the right panel: once
        ax.grid(alpha=0.3)
        if members:
            ax.legend(fontsize=7.5, loc="best", framealpha=0.8)
    axes[0][0].set_ylabel(axis_label("mean_H_q", an["mean_H_q"].attrs))
    axes[0][0].margins(y=0.15)
    inp.finish(
        fig,
        title,
        extra="numbers beside the points: distance a in 10^3 km; r_p decreases outward (axis reversed)",
    )


# --------------------------------------------------------------------------------------------------------------------
# Figs. 7-10: parameters against distance, with the paper's accretion distances


def _value_figure(inp: Inputs, title: str, panels: list[tuple[str, str, str, bool]], ncols: int) -> None:
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = new_figure(nrows, ncols, 6.4 * ncols, 4.6 * nrows + 0.6)
    shown = []
    flat = [ax for row in axes for ax in row]
    for ax, (experiment, var, text, scaled) in zip(flat, panels, strict=False):
        shown.append(value_panel(ax, inp, experiment, var, text, scaled_q=scaled))
    for ax in flat[len(panels) :]:
        ax.set_visible(False)
    extra = "error bars: standard error over seeds (H_q), Wilson 68% interval (fractions of runs)"
    if not any(o for _, o in shown):
        extra += "; ours: no accretion distance within the distances run (no seed accreted)"
    inp.finish(
        fig,
        title,
        extra=extra,
        handles=marks_handles(inp, sorted({p[0] for p in panels}), shown),
        handles_title=MARKS_TITLE,
    )


def fig07(inp: Inputs) -> None:
    _value_figure(
        inp,
        "Fig. 7: simulation parameters and accretion",
        [
            ("omega0", "mean_H_q", r"(a) spring constant $\omega_0/\Omega$: $\langle H_q\rangle$", False),
            ("gravity_dt", "mean_H_q", r"(b) gravity update interval $\Delta T$: $\langle H_q\rangle$", False),
            ("particles", "mean_H_q_scaled", r"(c) number of particles N: $\langle H_q\rangle$, scaled $q_H$", True),
            ("particles", "p_accreted_2", "(d) number of particles N: method 1 (clump ≥ 2 orbits)", False),
        ],
        2,
    )


def fig08(inp: Inputs) -> None:
    _value_figure(
        inp,
        "Fig. 8: restitution and friction",
        [
            ("restitution", "mean_H_q", r"(a) coefficient of restitution $\epsilon_n$: $\langle H_q\rangle$", False),
            ("friction", "mean_H_q", r"(b) coefficient of friction $k_f$: $\langle H_q\rangle$", False),
        ],
        2,
    )


def fig09(inp: Inputs) -> None:
    _value_figure(
        inp,
        "Fig. 9: size distribution",
        [
            ("sizes", "mean_H_q", r"(a) size distribution: $\langle H_q\rangle$", False),
            ("sizes", "p_accreted_2", "(b) size distribution: method 1 (clump ≥ 2 orbits)", False),
        ],
        2,
    )


def fig10(inp: Inputs) -> None:
    _value_figure(
        inp,
        "Fig. 10: optical depth",
        [
            ("optical_depth", "mean_H_q_scaled", r"(a) optical depth $\tau$: $\langle H_q\rangle$, scaled $q_H$", True),
            ("optical_depth", "p_accreted_2", r"(b) optical depth $\tau$: method 1 (clump ≥ 2 orbits)", False),
        ],
        2,
    )


# --------------------------------------------------------------------------------------------------------------------
# Fig. 11: accretion timescales


def _inverse(x: Any) -> Any:
    x = np.asarray(x, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(x > 0, 1.0 / np.where(x > 0, x, 1.0), np.inf)


def _log_panel(ax: Axes, an: Any, var: str, limit: float | None, right_label: str) -> None:
    labels = labels_of(an)
    colours = colour_map(labels)
    a = np.asarray(an["a_km"].values, dtype=np.float64)
    trans = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
    zeros = False
    for label in labels:
        y = np.asarray(an[var].sel(value=label).values, dtype=np.float64)
        pos = np.isfinite(y) & (y > 0)
        text = value_label(an, label)
        if pos.any():
            ax.plot(a[pos], y[pos], marker="o", ms=4, color=colours[label], label=text)
        else:
            ax.plot([], [], marker="o", color=colours[label], label=f"{text} (no accretion)")
        zero = np.isfinite(y) & (y == 0)
        if zero.any():
            zeros = True
            ax.plot(
                a[zero],
                np.full(zero.sum(), 0.03),
                ls="",
                marker="v",
                mfc="white",
                mec=colours[label],
                ms=6,
                transform=trans,
                clip_on=False,
            )
    ax.set_yscale("log")
    vals = finite(an[var].values)
    vals = vals[vals > 0]
    hi_ref = limit if limit is not None else 1.0
    if vals.size:
        lo, hi = min(vals.min(), hi_ref) / 3.0, max(vals.max(), hi_ref) * 3.0
    else:
        lo, hi = hi_ref / 1000.0, hi_ref * 4.0
        note(ax, NO_AGGREGATE, y=0.45)
    if hi / lo < 100.0:  # at least two decades, so that the log axis has labelled decades
        lo = hi / 100.0
    ax.set_ylim(lo, hi)
    plain = FuncFormatter(lambda v, _pos: f"{v:g}")
    ax.yaxis.set_major_formatter(plain)
    ax.yaxis.set_minor_formatter(NullFormatter())
    if limit is not None:
        ax.axhline(
            limit,
            color="k",
            ls="--",
            lw=1.0,
            label=f"paper: upper limit {limit:g} per orbit (snapshots every 2 orbits)",
        )
    if zeros:
        ax.plot([], [], ls="", marker="v", mfc="white", mec="k", label="0 (no run accreted), drawn at the bottom")
    sec = ax.secondary_yaxis("right", functions=(_inverse, _inverse))
    sec.set_ylabel(right_label, fontsize=8)
    sec.yaxis.set_major_formatter(plain)
    sec.yaxis.set_minor_formatter(NullFormatter())
    ax.set_ylabel(axis_label(var, an[var].attrs))
    km_axis(ax, an["a_km"].attrs)
    span = a.max() - a.min() if a.size > 1 else 10000.0
    ax.set_xlim(a.min() - 0.08 * span, a.max() + 0.08 * span)
    rp_axis(ax, an)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", framealpha=0.8)


def fig11(inp: Inputs) -> None:
    an = inp.analysis("optical_depth")
    fig, axes = new_figure(1, 2, 13.0, 5.2)
    title = "Fig. 11: timescales of accretion against optical depth"
    left, right = axes[0]
    left.set_title(
        r"(a) accretion frequency $\omega_{acc} = \langle 1/T_{acc}\rangle$ (eq. 32)", fontsize=9, loc="left"
    )
    right.set_title(
        r"(b) accretion frequency per impact frequency $\langle 1/N_{acc}\rangle$ (eq. 33)", fontsize=9, loc="left"
    )
    if an is None:
        return inp.absent(fig, axes[0], "optical_depth", title)
    time_units = unit_text({"units": "1", "long_name": "orbital periods"})
    _log_panel(
        left,
        an,
        "omega_acc",
        inp.ref.number("omega_acc_limit"),
        f"accretion timescale $1/\\omega_{{acc}}$ [{time_units}]",
    )
    _log_panel(right, an, "omega_acc_over_coll", None, "impacts per particle before accretion [dimensionless]")
    inp.finish(fig, title, extra="a run without an aggregate counts as 1/T_acc = 0; means over seeds")
