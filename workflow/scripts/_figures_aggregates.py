"""Figures of the aggregates' rotation and shape: Fig. 12 (the largest clumps of the aggregates runs with their
fitted ellipsoids, and spin and axis ratios against r_p) and Fig. 13 (spin against time for the gravity methods)."""

from __future__ import annotations

import math
from typing import Any, cast

import matplotlib.pyplot as plt
import numpy as np
from _figures_common import (
    NO_AGGREGATE,
    Inputs,
    axis_label,
    colour_map,
    errorbar,
    finite,
    fmt_km,
    labels_of,
    new_figure,
    note,
    unit_text,
)
from _figures_runs import Run, circles, load_runs, unwrapped_clump
from matplotlib.axes import Axes
from matplotlib.patches import Ellipse
from matplotlib.ticker import MaxNLocator

# --------------------------------------------------------------------------------------------------------------------
# Fig. 12


def _aggregate_at(run: Run, s: int, name: str) -> float:
    var = f"aggregate_{name}"
    if var not in run.ds:
        return math.nan
    return float(run.ds[var].values[run.time_index(s)])


def fig12(inp: Inputs) -> None:
    runs = sorted([r for r in load_runs(inp.runs, inp.logger) if r.has_snapshots()], key=lambda r: (r.a_km, r.seed))
    ds = inp.dataset("aggregates")
    n = max(1, len(runs))
    ncols = min(n, 4)
    nrows_a = math.ceil(n / ncols)
    fig = plt.figure(figsize=(max(10.0, 3.3 * ncols + 1.0), 3.6 * nrows_a + 5.0), layout="constrained")
    sub_a, sub_b = cast(Any, fig.subfigures(2, 1, height_ratios=[3.6 * nrows_a, 4.6]))  # an array of two
    axes_a = sub_a.subplots(nrows_a, ncols, squeeze=False)
    flat = [ax for row in axes_a for ax in row]
    title = "Fig. 12: rotation and shape of the aggregates"
    sub_a.suptitle(
        "(a) largest clump of the final snapshot, x-y projection, with the fitted ellipsoid "
        "(same scale in every panel)",
        fontsize=9,
        x=0.01,
        ha="left",
    )
    shapes: list[Any] = []
    for run in runs:
        s = len(run.snapshot_times()) - 1
        members, unwrapped = unwrapped_clump(run, s)
        if unwrapped is None:
            shapes.append((run, s, None, None, {}))
            continue
        m = np.asarray(run.ds["mass"].values, dtype=np.float64)[members]
        centre = (m @ unwrapped) / m.sum()
        d = unwrapped - centre
        props = {
            k: _aggregate_at(run, s, k)
            for k in ("a", "b_over_a", "c_over_a", "long_axis_angle_deg", "spin_z_over_omega")
        }
        shapes.append((run, s, d, run.radii[members], props))
    extent = 0.0
    for _, _, d, r, props in shapes:
        if d is not None:
            extent = max(extent, float(np.max(np.abs(d[:, :2]) + r[:, None])))
            if math.isfinite(props.get("a", math.nan)):
                extent = max(extent, props["a"])
    extent = 1.12 * extent if extent > 0 else 0.5 * max((r.L for r in runs), default=1.0)
    if not runs:
        note(flat[0], "no run file with snapshots given: nothing to draw")
    for ax, (run, s, d, r, props) in zip(flat, shapes, strict=False):
        ax.set_aspect("equal")
        ax.set_xlim(-extent, extent)
        ax.set_ylim(-extent, extent)
        t = float(run.snapshot_times()[s])
        ax.set_title(f"a = {fmt_km(run.a_km)} km, $r_p$ = {run.derived('r_p'):.2f}\nt = {t:g} orbits", fontsize=8.5)
        ax.set_xlabel(f"x − x_c (radial) [{unit_text(run.ds['x'].attrs)}]", fontsize=8)
        ax.set_ylabel(f"y − y_c [{unit_text(run.ds['y'].attrs)}]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.yaxis.set_major_locator(MaxNLocator(5))
        if d is None:
            pos = run.positions(s)
            circles(ax, pos[:, :2], run.radii, facecolors="0.85", edgecolors="0.6", linewidths=0.3)
            note(ax, NO_AGGREGATE + " (all particles shown, box centred)", size=8)
            continue
        circles(ax, d[:, :2], r, facecolors="#9bb7d4", edgecolors="#34506e", linewidths=0.4)
        a = props.get("a", math.nan)
        ba = props.get("b_over_a", math.nan)
        ang = props.get("long_axis_angle_deg", math.nan)
        if all(math.isfinite(v) for v in (a, ba, ang)):
            ax.add_patch(Ellipse((0.0, 0.0), 2 * a, 2 * a * ba, angle=ang, fill=False, ec="#c0392b", lw=1.6))
            ax.text(
                0.02,
                0.02,
                f"{int(len(r))} particles\na = {a:.1f} m, b/a = {ba:.2f}, "
                f"c/a = {props.get('c_over_a', math.nan):.2f}\nlong axis {ang:.0f}° from radial",
                transform=ax.transAxes,
                fontsize=6.5,
                va="bottom",
            )
        else:
            ax.text(0.02, 0.02, f"{int(len(r))} particles; no ellipsoid stored", transform=ax.transAxes, fontsize=7)
    for ax in flat[len(shapes) :] if shapes else flat[1:]:
        ax.set_visible(False)
    ax_b = sub_b.subplots(1, 1)
    _fig12b(ax_b, inp, ds)
    inp.finish(
        fig,
        title,
        extra="ellipse: homogeneous ellipsoid with the clump's second moments (run variables aggregate_a, "
        "aggregate_b_over_a, aggregate_long_axis_angle_deg at the snapshot's sample)",
    )


def _fig12b(ax: Axes, inp: Inputs, ds: Any) -> None:
    ax.set_title(
        r"(b) spin $\omega_z/\Omega$ and axis ratios against $r_p$ (error bars: standard deviation over "
        "the last 10 orbits; one point per run)",
        fontsize=9,
        loc="left",
    )
    if ds is None:
        note(ax, "experiment 'aggregates' is not part of this survey")
        return
    rp = np.asarray(ds["r_p"].values, dtype=np.float64).ravel()
    styles = (
        ("spin_z_over_omega", r"$\omega_z/\Omega$ of the largest clump", "o", "C0"),
        ("b_over_a", "b/a", "s", "C1"),
        ("c_over_a", "c/a", "^", "C2"),
    )
    for name, text, marker, colour in styles:
        if name not in ds:
            continue
        y = np.asarray(ds[name].values, dtype=np.float64).ravel()
        err = np.asarray(ds[f"{name}_std"].values, dtype=np.float64).ravel() if f"{name}_std" in ds else None
        order = np.argsort(rp)
        errorbar(
            ax,
            rp[order],
            y[order],
            None if err is None else err[order],
            label=text,
            color=colour,
            marker=marker,
            ms=6,
            ls="-",
            lw=0.8,
        )
    sync = inp.ref.number("synchronous")
    if sync is not None:
        ax.axhline(sync, color="C0", ls="--", lw=1.0, label=r"synchronous rotation $\omega_z/\Omega$ = 1")
    ax.set_xlabel(axis_label("r_p", ds["r_p"].attrs, r"$r_p$ (identical particles)"))
    units = unit_text(ds["b_over_a"].attrs) if "b_over_a" in ds else "dimensionless"
    ax.set_ylabel(f"$\\omega_z/\\Omega$, b/a, c/a [{units}]")
    vals = finite([ds[n].values for n, *_ in styles if n in ds])
    spread = [
        np.asarray(ds[n].values, dtype=np.float64) + sign * np.asarray(ds[f"{n}_std"].values, dtype=np.float64)
        for n, *_ in styles
        if n in ds and f"{n}_std" in ds
        for sign in (-1.0, 1.0)
    ]
    limits = finite(np.concatenate([vals, *(x.ravel() for x in spread)]))
    xs = finite(rp)
    if xs.size:
        span = xs.max() - xs.min() if xs.size > 1 else 0.1
        ax.set_xlim(xs.min() - 0.15 * span, xs.max() + 0.3 * span)
    lo = min([0.0, *limits.tolist()])
    hi = max([1.2, *limits.tolist()])
    ax.set_ylim(lo - 0.1, hi + 0.1)
    for key, text, colour in (("roche_b", "b/a", "C1"), ("roche_c", "c/a", "C2")):
        value = inp.ref.number(key)
        if value is None:
            continue
        x1 = ax.get_xlim()[1]
        ax.annotate(
            f"Roche {text} = {value:g}",
            xy=(x1, value),
            xycoords="data",
            xytext=(-70, 12 if key == "roche_b" else -14),
            textcoords="offset points",
            fontsize=7.5,
            color=colour,
            arrowprops={"arrowstyle": "->", "color": colour},
            ha="right",
            va="center",
        )
    if not vals.size:
        note(ax, NO_AGGREGATE)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper left", framealpha=0.8)


# --------------------------------------------------------------------------------------------------------------------
# Fig. 13: gravity methods


def _method_label(ds: Any, label: str) -> tuple[str, str, float]:
    """('const'|'linear', legend text, ΔT) of a gravity-method value."""
    expansion, _, dt_text = label.partition("_")
    if "value_gravity_expansion" in ds.coords:
        expansion = str(ds["value_gravity_expansion"].sel(value=label).values)
    dt = math.nan
    if "value_gravity_dt_orbits" in ds.coords:
        dt = float(ds["value_gravity_dt_orbits"].sel(value=label).values)
    else:
        try:
            dt = float(dt_text)
        except ValueError:
            pass
    short = "const" if expansion.startswith("const") else "linear" if expansion.startswith("lin") else expansion
    text = f"{short} ΔT={dt:g}" if math.isfinite(dt) else f"{short} ({label})"
    return short, text, dt


def _running_mean(y: Any) -> Any:
    y = np.asarray(y, dtype=np.float64)
    ok = np.isfinite(y)
    total = np.cumsum(np.where(ok, y, 0.0))
    count = np.cumsum(ok)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / count, np.nan)


def fig13(inp: Inputs) -> None:
    ds = inp.dataset("gravity_method")
    fig, axes = new_figure(1, 2, 13.0, 5.0, gridspec_kw={"width_ratios": [3, 2]})
    main, inset = axes[0]
    title = "Fig. 13: constant against linear gravity during ΔT"
    var = "ts_aggregate_spin_z_over_omega"
    if ds is None or var not in ds:
        return inp.absent(fig, axes[0], "gravity_method", title)
    t = np.asarray(ds["time"].values, dtype=np.float64)
    labels = labels_of(ds)
    colours = colour_map(labels)
    sync = inp.ref.number("synchronous")
    linear = []
    for label in labels:
        kind, text, dt = _method_label(ds, label)
        block = ds[var].sel(value=label)
        first = True
        for ia in range(block.sizes["a_km"]):
            for iseed in range(block.sizes["seed"]):
                y = np.asarray(block.isel(a_km=ia, seed=iseed).values, dtype=np.float64)
                if not np.isfinite(y).any():
                    continue
                main.plot(t, y, color=colours[label], lw=1.2, label=text if first else None, alpha=0.9)
                if kind == "linear":
                    linear.append((dt, text, colours[label], y))
                first = False
        if first:
            main.plot([], [], color=colours[label], label=f"{text} (no aggregate)")
    for ax in (main, inset):
        if sync is not None:
            ax.axhline(sync, color="k", ls="--", lw=1.0, label=r"synchronous rotation $\omega_z/\Omega$ = 1")
        ax.set_xlabel(axis_label("time", ds["time"].attrs))
        ax.set_ylabel(axis_label(var, ds[var].attrs))
        ax.grid(alpha=0.3)
    a_text = ", ".join(fmt_km(float(a)) for a in ds["a_km"].values)
    main.set_title(f"(main) spin of the largest clump, a = {a_text} km", fontsize=9, loc="left")
    if not finite(ds[var].values).size:
        note(main, NO_AGGREGATE)
    main.legend(fontsize=7.5, loc="best", framealpha=0.8)
    inset.set_title(
        "(insert) linear expansion only: points instantaneous,\nlines the running time average", fontsize=9, loc="left"
    )
    if linear:
        longest = max(dt for dt, *_ in linear)
        for dt, text, colour, y in linear:
            inset.plot(t, y, ls="", marker=".", ms=3, color=colour, label=f"{text}")
            inset.plot(
                t,
                _running_mean(y),
                color=colour,
                lw=1.6,
                ls="--" if dt == longest else "-",
                label=f"{text}: running mean",
            )
        vals = finite([y for *_, y in linear])
        if vals.size:
            lo, hi = vals.min(), vals.max()
            if sync is not None:
                lo, hi = min(lo, sync), max(hi, sync)
            pad = 0.1 * (hi - lo) if hi > lo else 0.1
            inset.set_ylim(lo - pad, hi + pad)
        inset.legend(fontsize=7, loc="best", framealpha=0.8)
    else:
        note(inset, "no linear-expansion run with an aggregate in this survey")
    inp.finish(
        fig,
        title,
        extra="time series of the largest clump's omega_z/Omega (NaN while no clump exists)",
    )
