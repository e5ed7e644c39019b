"""Figures drawn from the particles of run files: Fig. 1 (the schematic, from a real snapshot), Fig. 2 (x-y
snapshots) and Fig. 5 (H_q against time); the run-file helpers Fig. 12 shares (_figures_aggregates)."""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np
from _figures_common import (
    NO_AGGREGATE,
    NO_DATA,
    FloatArray,
    Inputs,
    axis_label,
    fmt_km,
    new_figure,
    note,
    unit_text,
)
from matplotlib.axes import Axes
from matplotlib.collections import EllipseCollection
from matplotlib.patches import Circle, Polygon, Rectangle

from ringsim.diagnostics import measures as diagnostics
from ringsim.diagnostics.measures import Box


@dataclass
class Run:
    """One run file, loaded."""

    path: str
    ds: Any

    @property
    def a_km(self) -> float:
        return float(self.ds.attrs.get("scene_a_km", math.nan))

    @property
    def seed(self) -> int:
        return int(self.ds.attrs.get("scene_seed", -1))

    def derived(self, name: str) -> float:
        if f"derived_{name}" in self.ds:
            return float(self.ds[f"derived_{name}"].values)
        return float(self.ds.attrs.get(f"derived_{name}", math.nan))

    @property
    def L(self) -> float:  # noqa: N802
        return self.derived("L")

    @property
    def shear(self) -> bool:
        return str(self.ds.attrs.get("scene_frame", "hill")) == "hill"

    def has_snapshots(self) -> bool:
        return "snapshot" in self.ds.sizes and "x" in self.ds

    def snapshot_times(self) -> FloatArray:
        return np.asarray(self.ds["snapshot"].values, dtype=np.float64) if self.has_snapshots() else np.zeros(0)

    def box(self, s: int) -> Box:
        t = float(self.snapshot_times()[s]) * self.derived("period")
        return Box.at(self.L, self.derived("Omega"), t, self.shear)

    def positions(self, s: int) -> FloatArray:
        return np.stack([np.asarray(self.ds[c].values[s], dtype=np.float64) for c in "xyz"], axis=1)

    def velocities(self, s: int) -> FloatArray:
        if all(c in self.ds for c in ("vx", "vy", "vz")):
            return np.stack([np.asarray(self.ds[c].values[s], dtype=np.float64) for c in ("vx", "vy", "vz")], axis=1)
        return np.zeros((self.ds.sizes["particle"], 3))

    @property
    def radii(self) -> FloatArray:
        return np.asarray(self.ds["radius"].values, dtype=np.float64)

    def time_index(self, s: int) -> int:
        """The sample (on `time`) nearest snapshot s."""
        times = np.asarray(self.ds["time"].values, dtype=np.float64)
        return int(np.argmin(np.abs(times - self.snapshot_times()[s])))

    def labels(self, s: int) -> Any:
        if "clump_label" not in self.ds:
            return np.full(self.ds.sizes["particle"], -1)
        return np.asarray(self.ds["clump_label"].values[self.time_index(s)])

    def settings(self) -> dict[str, Any]:
        try:
            return dict(json.loads(str(self.ds.attrs.get("settings_json", "{}"))))
        except ValueError:
            return {}


def load_runs(paths: list[str], logger: Any) -> list[Run]:
    import xarray as xr

    runs = []
    for path in paths:
        try:
            with xr.open_dataset(path) as ds:
                runs.append(Run(path, ds.load()))
        except (OSError, ValueError) as err:
            logger.warning("cannot read run file %s: %s", path, err)
    return runs


def snapshot_runs(inp: Inputs) -> list[Run]:
    """The runs of the survey's snapshot seed (survey.snapshot_figures.seed), one per distance, by distance."""
    runs = [r for r in load_runs(inp.runs, inp.logger) if r.has_snapshots()]
    seed = (inp.survey.get("snapshot_figures") or {}).get("seed")
    chosen = [r for r in runs if seed is not None and r.seed == int(seed)]
    if not chosen and runs:
        low = min(r.seed for r in runs)
        chosen = [r for r in runs if r.seed == low]
    return sorted(chosen, key=lambda r: r.a_km)


def unwrapped_clump(run: Run, s: int) -> tuple[Any, FloatArray | None]:
    """Members of the largest clump (clump_label == 0 at the sample nearest snapshot s) and their
    image-consistent positions (ringsim.diagnostics.measures.find_clumps on the snapshot; None when it finds no
    clump)."""
    members = run.labels(s) == 0
    if not members.any():
        return members, None
    settings = run.settings()
    try:
        clumps = diagnostics.find_clumps(
            run.positions(s),
            run.velocities(s),
            run.radii,
            run.box(s),
            float(settings.get("link_fraction", 0.05)),
            int(settings.get("n_min", 2)),
        )
    except ValueError:
        return members, None
    if not len(clumps.sizes):
        return members, None
    return members, clumps.unwrapped[members]


def circles(ax: Axes, xy: FloatArray, radii: FloatArray, **kw: Any) -> None:
    """Particles as circles to scale (data units)."""
    if not len(xy):
        return
    d = 2.0 * radii
    coll = EllipseCollection(d, d, np.zeros(len(d)), units="xy", offsets=xy, offset_transform=ax.transData, **kw)
    coll.set_in_layout(False)  # clipped to the axes; its extent before the first draw misleads the layout
    ax.add_collection(coll, autolim=False)


def _xy_labels(ax: Axes, run: Run) -> None:
    ax.set_xlabel(f"x (radial) [{unit_text(run.ds['x'].attrs)}]")
    ax.set_ylabel(f"y (along the orbit) [{unit_text(run.ds['y'].attrs)}]")


# --------------------------------------------------------------------------------------------------------------------
# Fig. 1


def _choose_snapshot(run: Run) -> tuple[int, Any, FloatArray | None, bool]:
    """The latest snapshot whose largest clump straddles a border of the cell, else the latest with a clump, else
    the final one. Returns (index, members, unwrapped positions, straddles)."""
    n = len(run.snapshot_times())
    half = 0.5 * run.L
    with_clump = None
    for s in range(n - 1, -1, -1):
        members, unwrapped = unwrapped_clump(run, s)
        if unwrapped is None:
            continue
        straddles = bool(np.any(np.abs(unwrapped[:, :2]) > half))
        if straddles:
            return s, members, unwrapped, True
        if with_clump is None:
            with_clump = (s, members, unwrapped, False)
    if with_clump is not None:
        return with_clump
    return n - 1, np.zeros(run.ds.sizes["particle"], bool), None, False


def _longest_diameter(xy: FloatArray, radii: FloatArray) -> tuple[float, int, int]:
    """Longest extent of a set of circles in the x-y plane (m) and the two members that span it (searched among
    the convex hull's vertices, where the farthest pair lies, so a clump of thousands stays cheap)."""
    idx = np.arange(len(xy))
    if len(xy) > 3:
        from scipy.spatial import ConvexHull, QhullError

        try:
            idx = ConvexHull(xy).vertices
        except (QhullError, ValueError):
            pass
    p, r = xy[idx], radii[idx]
    diff = p[:, None, :] - p[None, :, :]
    dist = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff)) + r[:, None] + r[None, :]
    i, j = np.unravel_index(int(np.argmax(dist)), dist.shape)
    return float(dist[i, j]), int(idx[i]), int(idx[j])


def _hull(xy: FloatArray) -> FloatArray | None:
    if len(xy) < 3:
        return None
    from scipy.spatial import ConvexHull, QhullError

    try:
        return xy[ConvexHull(xy).vertices]
    except (QhullError, ValueError):
        return None


def fig01(inp: Inputs) -> None:
    runs = snapshot_runs(inp)
    fig, axes = new_figure(1, 1, 9.0, 9.6)
    ax = axes[0][0]
    title = "Fig. 1: the calculation cell, its shear-periodic replicas, a clump and the gravity region"
    if not runs:
        note(ax, "no run file with snapshots given: nothing to draw")
        inp.finish(fig, title)
        return
    run = max(runs, key=lambda r: r.a_km)
    s, members, unwrapped, straddles = _choose_snapshot(run)
    L, half = run.L, 0.5 * run.L
    box = run.box(s)
    shift = box.shear_offset if run.shear else 0.0
    pos = run.positions(s)
    radii = run.radii
    xy = pos[:, :2]
    inp.logger.info(
        "fig01: %s snapshot %d (t = %g), clump of %d, straddles %s",
        run.path,
        s,
        run.snapshot_times()[s],
        int(members.sum()),
        straddles,
    )
    for n in (-1, 0, 1):
        for m in (-1, 0, 1):
            off = np.array([n * L, -n * shift + m * L])
            centre = n == 0 and m == 0
            ax.add_patch(
                Rectangle(
                    (off[0] - half, off[1] - half),
                    L,
                    L,
                    fill=False,
                    lw=2.8 if centre else 0.8,
                    ec="k" if centre else "0.45",
                    zorder=6 if centre else 4,
                )
            )
            rest = ~members
            circles(
                ax,
                xy[rest] + off,
                radii[rest],
                facecolors="#9bb7d4" if centre else "#d5dde6",
                edgecolors="#4a6a8a" if centre else "#aab4c0",
                linewidths=0.4,
                zorder=2,
            )
            if members.any():
                circles(
                    ax,
                    xy[members] + off,
                    radii[members],
                    facecolors="#e4572e" if centre else "#f2b09c",
                    edgecolors="#8a2a10" if centre else "#c98a78",
                    linewidths=0.5,
                    zorder=3,
                )
    r_grav = float(run.ds.attrs.get("scene_gravity_r_grav", math.nan))
    lines = []
    if unwrapped is not None:
        uxy = unwrapped[:, :2]
        ur = radii[members]
        hull = _hull(uxy)
        if hull is not None:
            centre_h = hull.mean(axis=0)
            grow = hull + (hull - centre_h) / np.maximum(np.linalg.norm(hull - centre_h, axis=1), 1e-9)[:, None] * (
                ur.max() * 1.3
            )
            ax.add_patch(
                Polygon(
                    grow,
                    closed=True,
                    fill=False,
                    ls="--",
                    lw=1.6,
                    ec="#8a2a10",
                    zorder=8,
                    label="largest clump (unwrapped across the borders)",
                )
            )
        D, i, j = _longest_diameter(uxy, ur)
        p, q = uxy[i], uxy[j]
        u = (q - p) / max(np.linalg.norm(q - p), 1e-12)
        p_end, q_end = p - u * ur[i], q + u * ur[j]
        ax.annotate(
            "", xy=q_end, xytext=p_end, arrowprops={"arrowstyle": "<->", "color": "#5a1a08", "lw": 1.4}, zorder=12
        )
        below = float(np.min(uxy[:, 1] - ur)) - 0.07 * L
        ax.text(
            float(np.mean(uxy[:, 0])),
            below,
            f"D = {D:.1f} m",
            color="#5a1a08",
            fontsize=10,
            ha="center",
            va="top",
            zorder=13,
            bbox={"fc": "white", "ec": "#8a2a10", "alpha": 0.85, "pad": 2},
        )
        lines.append(f"clump: {int(members.sum())} particles, longest diameter D = {D:.1f} m")
        # the member nearest the cell border carries the gravity region (its circle reaches into the replicas)
        inside = xy[members]
        k = int(np.argmax(np.max(np.abs(inside), axis=1)))
        star = inside[k]
        away = star - uxy.mean(axis=0)
        note_d = D
    else:
        note(ax, NO_AGGREGATE + " (largest clump: none in any snapshot)", y=0.93, size=8.5)
        k = int(np.argmin(np.abs(np.max(np.abs(xy), axis=1) - 0.35 * L)))
        star = xy[k]
        away = -star
        note_d = run.derived("D_clump")
        lines.append(f"D_clump of all N particles in one clump (eq. 11 bound) = {note_d:.1f} m")
    if math.isfinite(r_grav):
        ax.add_patch(Circle(tuple(star), r_grav, fill=False, lw=1.8, ec="k", zorder=9))
        ax.plot([star[0]], [star[1]], marker="*", ms=14, color="k", zorder=10)
        # the parts of the gravity region beyond the cell, copied back into it (dashed, clipped to the cell)
        cell = Rectangle((-half, -half), L, L, transform=ax.transData)
        for n in (-1, 0, 1):
            for m in (-1, 0, 1):
                if n == 0 and m == 0:
                    continue
                c = star + np.array([n * L, -n * shift + m * L])
                img = Circle(tuple(c), r_grav, fill=False, lw=1.0, ls=":", ec="k", zorder=9)
                ax.add_patch(img)
                img.set_clip_path(cell)
        norm = float(np.linalg.norm(away))
        u = away / norm if norm > 1e-9 else np.array([0.0, 1.0])
        end = star + r_grav * u
        ax.annotate("", xy=end, xytext=star, arrowprops={"arrowstyle": "->", "lw": 1.4}, zorder=11)
        ax.text(
            *(end + 0.04 * L * u),
            f"$R_{{grav}}$ = {r_grav:g} m",
            fontsize=10,
            zorder=13,
            ha="left" if u[0] >= 0 else "right",
            va="bottom" if u[1] >= 0 else "top",
            bbox={"fc": "white", "ec": "0.3", "alpha": 0.85, "pad": 2},
        )
        ok1 = r_grav > note_d
        ok2 = r_grav < L - note_d
        lines.append(f"R_grav > D: {'yes' if ok1 else 'NO'};  R_grav < L − D: {'yes' if ok2 else 'NO'}")
    # L across the cell where the clump (in the cell or unwrapped) leaves the most room
    clump_y = xy[members, 1] if members.any() else np.zeros(0)
    if unwrapped is not None:
        clump_y = np.concatenate([clump_y, unwrapped[:, 1]])
    rows = [-half + 0.06 * L, half - 0.12 * L, -0.25 * L, 0.25 * L]
    y_l = min(rows, key=lambda y: int(np.sum(np.abs(clump_y - y) < 0.15 * L)))
    at_bottom = True
    ax.annotate("", xy=(half, y_l), xytext=(-half, y_l), arrowprops={"arrowstyle": "<->", "lw": 1.4}, zorder=12)
    ax.text(
        0,
        y_l + (0.025 if at_bottom else -0.025) * L,
        f"L = {L:.1f} m",
        ha="center",
        va="bottom" if at_bottom else "top",
        fontsize=10,
        zorder=13,
        bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1},
    )
    lim = 1.5 * L + 0.05 * L
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    _xy_labels(ax, run)
    t = float(run.snapshot_times()[s])
    where = "straddles the cell border" if straddles else ("lies inside the cell" if unwrapped is not None else "")
    ax.set_title(
        f"run a = {fmt_km(run.a_km)} km, seed {run.seed}, snapshot t = {t:g} orbital periods; shear offset "
        f"s = 1.5 Ω L t mod L = {shift:.1f} m" + (f"; the clump {where}" if where else ""),
        fontsize=8.5,
        loc="left",
    )
    ax.text(
        0.01,
        0.99,
        "\n".join(lines),
        transform=ax.transAxes,
        va="top",
        fontsize=8.5,
        zorder=20,
        bbox={"fc": "white", "ec": "0.6", "alpha": 0.9},
    )
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color="k", lw=2.8, label="calculation cell"),
        Line2D([], [], color="0.45", lw=0.8, label="replicas (x ± L shifted by ∓ s in y)"),
    ]
    if unwrapped is not None:
        handles += [
            Line2D([], [], ls="", marker="o", mfc="#e4572e", mec="#8a2a10", label="largest clump"),
            Line2D([], [], ls="--", color="#8a2a10", label="clump outline, unwrapped"),
        ]
    if math.isfinite(r_grav):
        who = "a clump member" if unwrapped is not None else "a particle"
        handles += [
            Line2D([], [], color="k", marker="*", lw=1.8, label=f"gravity region $R_{{grav}}$ around {who}"),
            Line2D([], [], color="k", ls=":", label="its parts copied into the cell"),
        ]
    ax.legend(handles=handles, loc="lower right", fontsize=7.5, framealpha=0.9)
    inp.finish(fig, title, extra=f"particles to scale; run file {run.path}")


# --------------------------------------------------------------------------------------------------------------------
# Fig. 2


def _paper_l_over_lambda(inp: Inputs) -> list[tuple[float, float]]:
    """(a_km, L/λ_cr) the paper states for its Fig. 2 frames (text_values.yaml)."""
    out = []
    for entry in inp.ref.matching("Fig. 2", r"L/lambda_cr"):
        match = re.search(r"a\s*=\s*([\d,]+)\s*km", str(entry.get("quantity", "")))
        value = entry.get("value")
        if match and isinstance(value, (int, float)):
            out.append((float(match.group(1).replace(",", "")), float(value)))
    return sorted(out)


def fig02(inp: Inputs) -> None:
    runs = snapshot_runs(inp)
    n = max(1, len(runs))
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    fig, axes = new_figure(nrows, ncols, 5.0 * ncols + 0.4, 5.3 * nrows + 0.9)
    flat = [ax for row in axes for ax in row]
    title = "Fig. 2: snapshots at different distances"
    q = inp.ref.number("fig2_q") or 5.0
    m = int(inp.ref.number("fig2_m") or 32)
    paper = _paper_l_over_lambda(inp)
    if not runs:
        note(flat[0], "no run file with snapshots given: nothing to draw")
    for ax, run in zip(flat, runs, strict=False):
        s = len(run.snapshot_times()) - 1
        pos = run.positions(s)
        half = 0.5 * run.L
        circles(ax, pos[:, :2], run.radii, facecolors="0.15", edgecolors="none")
        ax.set_xlim(-half, half)
        ax.set_ylim(-half, half)
        ax.set_aspect("equal")
        h = diagnostics.renyi_entropy(pos[:, 0], pos[:, 1], run.L, m, m, q)
        ratio = run.derived("L_over_lambda_cr")
        same = [v for a, v in paper if math.isclose(a, run.a_km)]
        paper_text = f" (paper: {same[0]:g})" if same else ""
        ax.set_title(
            f"$H_q$ = {h:.3f}\na = {fmt_km(run.a_km)} km, $L/\\lambda_{{cr}}$ = {ratio:.2f}{paper_text}, "
            f"t = {run.snapshot_times()[s]:g} orbits",
            fontsize=9,
        )
        _xy_labels(ax, run)
    for ax in flat[len(runs) :] if runs else flat[1:]:
        ax.set_visible(False)
    extra = f"H_q with q_H = {q:g}, m_x = m_y = {m} (ringsim.diagnostics.measures.renyi_entropy) on the final snapshot"
    if paper:
        extra += "; the paper (N = 5000, L = 250 m) has " + ", ".join(
            f"L/λ_cr = {v:g} at a = {fmt_km(a)} km" for a, v in paper
        )
    if runs:
        r0 = runs[0]
        extra += f"; here N = {r0.ds.sizes['particle']}, L = {r0.L:.1f} m"
    inp.finish(fig, title, extra=extra)


# --------------------------------------------------------------------------------------------------------------------
# Fig. 5


def fig05(inp: Inputs) -> None:
    runs = snapshot_runs(inp) or sorted(load_runs(inp.runs, inp.logger), key=lambda r: r.a_km)
    fig, axes = new_figure(1, 1, 9.0, 5.4)
    ax = axes[0][0]
    title = "Fig. 5: time evolution of the Renyi entropy in the Fig. 2 runs"
    q = inp.ref.number("fig5_q") or 5.0
    m = int(inp.ref.number("fig2_m") or 32)
    drawn = False
    used_grid = None
    attrs: dict[str, Any] = {}
    starts = [float(r.ds["time"].values[0]) for r in runs if "time" in r.ds]
    discards = [float(r.ds.attrs.get("discard_orbits", math.nan)) for r in runs]
    discards = [d for d in discards if math.isfinite(d)]
    if starts and discards:
        ax.axvspan(min(starts), max(discards), color="0.9", zorder=0, label="start discarded by the analysis")
    for k, run in enumerate(runs):
        if "renyi" not in run.ds:
            continue
        renyi = run.ds["renyi"]
        attrs = dict(renyi.attrs)
        grids = np.asarray(renyi["renyi_grid"].values)
        qs = np.asarray(renyi["renyi_q"].values, dtype=np.float64)
        g = int(grids[int(np.argmin(np.abs(grids - m)))])
        qq = float(qs[int(np.argmin(np.abs(qs - q)))])
        used_grid = (g, qq)
        y = np.asarray(renyi.sel(renyi_grid=g, renyi_q=qq).values, dtype=np.float64)
        t = np.asarray(run.ds["time"].values, dtype=np.float64)
        colour = f"C{k}"
        ax.plot(t, y, color=colour, lw=1.5, label=f"a = {fmt_km(run.a_km)} km (seed {run.seed})")
        drawn |= bool(np.isfinite(y).any())
    if runs:
        ax.set_xlabel(axis_label("time", runs[0].ds["time"].attrs))
    ax.set_ylabel(axis_label("renyi", attrs or {"units": "1"}))
    ax.grid(alpha=0.3)
    if used_grid is not None:
        grid_note = "" if used_grid[0] == m else f" (nearest stored to {m})"
        ax.set_title(
            f"$H_q$ with $q_H$ = {used_grid[1]:g}, $m_x = m_y$ = {used_grid[0]}{grid_note}", fontsize=9, loc="left"
        )
    if not drawn:
        note(ax, NO_DATA + " (no renyi time series in the run files)")
    else:
        ax.legend(fontsize=8, loc="best", framealpha=0.8)
    inp.finish(fig, title, extra="from each run file's renyi variable")
