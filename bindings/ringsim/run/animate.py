"""A run's particle snapshots as a movie (`ringsim animate RUN.nc -o RUN.gif|mp4`), as the paper's Fig. 2 and 4.

Each frame is one snapshot seen from above (x radial, y along the orbit, metres from the box centre), particles
drawn to scale with their images across the shear-periodic boundary, coloured by the clump they belong to at that
time (grey: in no clump). A clump keeps its colour from frame to frame: it takes the colour of the previous
frame's clump with which it shares most members, so a colour follows the particles and not the clump's rank by
size, which changes as clumps grow and merge. The title gives the time, H_q and the largest clump's mass fraction.
"""

from __future__ import annotations

import shutil
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ringsim.run.files import open_run

FORMATS = {".gif": "GIF (Pillow)", ".mp4": "MP4 (ffmpeg)"}
NO_CLUMP = -1
GREY = (0.72, 0.72, 0.72, 1.0)


@dataclass(frozen=True)
class Frames:
    """What the movie draws, read from a run file."""

    x: np.ndarray  # (snapshot, particle) m
    y: np.ndarray
    radius: np.ndarray  # (particle,) m
    times: np.ndarray  # (snapshot,) orbital periods
    clump: np.ndarray  # (snapshot, particle) clump label at the sample nearest each snapshot, -1: none
    h_q: np.ndarray  # (snapshot,) at the same samples
    mass_fraction: np.ndarray  # (snapshot,) of the largest clump
    box: float  # m, the box's side
    shear_speed: float  # m s-1, (3/2) Omega L: how fast the x = +-L/2 images slide along y
    period: float  # s
    title: str


def clump_identities(labels: np.ndarray) -> np.ndarray:
    """Per-frame clump labels (frames, particles; -1 outside clumps) to identities kept across frames: each clump,
    largest first, takes the identity most of its members had in the previous frame if no larger clump took it,
    else a new one."""
    labels = np.asarray(labels)
    out = np.full(labels.shape, NO_CLUMP, dtype=np.int64)
    next_id = 0
    for k, frame in enumerate(labels):
        clumps = [c for c in np.unique(frame) if c != NO_CLUMP]
        clumps.sort(key=lambda c: (-int(np.count_nonzero(frame == c)), int(c)))
        taken: set[int] = set()
        for c in clumps:
            members = frame == c
            ident = None
            if k > 0:
                before = Counter(int(i) for i in out[k - 1][members] if i != NO_CLUMP)
                ident = next((i for i, _ in before.most_common() if i not in taken), None)
            if ident is None:
                ident, next_id = next_id, next_id + 1
            taken.add(ident)
            out[k][members] = ident
    return out


def read(path: str | Path) -> Frames:
    """The snapshots of a run file; ValueError naming the file where it has none or does not open."""
    path = Path(path)
    with open_run(path) as ds:
        missing = [v for v in ("x", "y", "radius", "clump_label", "H_q", "aggregate_mass_fraction") if v not in ds]
        if missing or "snapshot" not in ds.dims or ds.sizes["snapshot"] == 0:
            raise ValueError(
                f"run file {path} has no particle snapshots to animate (missing: {', '.join(missing) or 'snapshot'});"
                " `ringsim run` writes them every --snapshot-every orbits"
            )
        times = np.asarray(ds["snapshot"].values, dtype=np.float64)
        sample = np.asarray(ds["time"].values, dtype=np.float64)
        nearest = np.abs(sample[None, :] - times[:, None]).argmin(axis=1)
        box = float(ds["derived_L"].values)
        omega = float(ds["derived_Omega"].values)
        title = (
            f"a = {float(ds.attrs['scene_a_km']):,.0f} km, N = {int(ds.sizes['particle'])}, "
            f"seed {int(ds.attrs['scene_seed'])}"
        )
        return Frames(
            x=np.asarray(ds["x"].values, dtype=np.float64),
            y=np.asarray(ds["y"].values, dtype=np.float64),
            radius=np.asarray(ds["radius"].values, dtype=np.float64),
            times=times,
            clump=np.asarray(ds["clump_label"].values)[nearest],
            h_q=np.asarray(ds["H_q"].values, dtype=np.float64)[nearest],
            mass_fraction=np.asarray(ds["aggregate_mass_fraction"].values, dtype=np.float64)[nearest],
            box=box,
            shear_speed=1.5 * omega * box,
            period=float(ds["derived_period"].values),
            title=title,
        )


def images(frames: Frames, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Indices and centres of every particle image that reaches into the box at snapshot k: the particle and its
    copies one box away, those across x = +-L/2 slid along y by the shear."""
    box, r = frames.box, frames.radius
    half = box / 2
    slide = (frames.shear_speed * frames.times[k] * frames.period) % box
    index, xs, ys = [], [], []
    for i in (-1, 0, 1):
        for j in (-1, 0, 1):
            x = frames.x[k] + i * box
            # the box one L outward moves along y at -(3/2) Omega L relative to this one
            y = (frames.y[k] - i * slide + half) % box - half + j * box
            inside = (np.abs(x) - r < half) & (np.abs(y) - r < half)
            index.append(np.flatnonzero(inside))
            xs.append(x[inside])
            ys.append(y[inside])
    return np.concatenate(index), np.concatenate(xs), np.concatenate(ys)


def colours(identities: np.ndarray) -> np.ndarray:
    """RGBA per particle: a clump identity's colour from a qualitative palette, grey outside clumps."""
    from matplotlib import colormaps

    palette = colormaps["tab10"](np.arange(10))[:, :3]
    out = np.tile(np.asarray(GREY), (identities.size, 1))
    for n, ident in enumerate(identities):
        if ident != NO_CLUMP:
            out[n, :3] = palette[int(ident) % len(palette)]
    return out


def render(frames: Frames, size_px: int = 480) -> list[np.ndarray]:
    """One RGB image (size_px square) per snapshot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection

    identities = clump_identities(frames.clump)
    dpi = 100
    fig, ax = plt.subplots(figsize=(size_px / dpi, size_px / dpi), dpi=dpi)
    out: list[np.ndarray] = []
    half = frames.box / 2
    for k in range(frames.times.size):
        ax.clear()
        index, x, y = images(frames, k)
        d = 2 * frames.radius[index]
        ax.add_collection(
            EllipseCollection(
                d, d, np.zeros_like(d), units="xy", offsets=np.column_stack([x, y]),
                offset_transform=ax.transData, facecolors=colours(identities[k][index]), edgecolors="none",
            )
        )  # fmt: skip
        ax.set_xlim(-half, half)
        ax.set_ylim(-half, half)
        ax.set_aspect("equal")
        ax.set_xlabel("x (radial) [m]", fontsize=8)
        ax.set_ylabel("y (along the orbit) [m]", fontsize=8)
        ax.tick_params(labelsize=7)
        fraction = frames.mass_fraction[k]
        largest = f"{fraction:.0%}" if np.isfinite(fraction) else "none"
        ax.set_title(
            f"{frames.title}\nt = {frames.times[k]:.1f} orbits · H_q = {frames.h_q[k]:.2f} · "
            f"largest clump {largest} of the mass",
            fontsize=8,
        )
        fig.tight_layout()
        fig.canvas.draw()
        out.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())  # type: ignore[attr-defined]
    plt.close(fig)
    return out


def check_output(output: str | Path) -> str:
    """The movie's format from its name, refused before any work where it cannot be written."""
    suffix = Path(output).suffix.lower()
    if suffix not in FORMATS:
        allowed = ", ".join(f"{k} ({v})" for k, v in FORMATS.items())
        raise ValueError(f"-o {output}: a movie is written as {allowed}; got {suffix or 'no extension'!r}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ValueError(f"-o {output}: MP4 needs ffmpeg on PATH (apt-get install ffmpeg); a .gif needs nothing more")
    return suffix


def write(frames: list[np.ndarray], output: str | Path, fps: float) -> None:
    """The frames as a GIF (Pillow) or MP4 (ffmpeg), written to a temporary name and renamed."""
    output = Path(output)
    suffix = check_output(output)
    tmp = output.with_name(f".{output.name}.tmp{suffix}")
    if suffix == ".gif":
        from PIL import Image

        pictures = [Image.fromarray(f).quantize(colors=64, method=Image.Quantize.MEDIANCUT) for f in frames]
        pictures[0].save(
            tmp, save_all=True, append_images=pictures[1:], duration=int(round(1000 / fps)), loop=0, optimize=True
        )
    else:
        import subprocess

        height, width = frames[0].shape[:2]
        cmd = ["ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24"]
        cmd += ["-s", f"{width}x{height}", "-r", f"{fps:g}", "-i", "-", "-pix_fmt", "yuv420p", "-vf"]
        cmd += ["pad=ceil(iw/2)*2:ceil(ih/2)*2", str(tmp)]
        subprocess.run(cmd, input=b"".join(f.tobytes() for f in frames), check=True, capture_output=True)
    tmp.replace(output)


def animate(run_file: str | Path, output: str | Path, fps: float = 4.0, size_px: int = 480) -> dict[str, Any]:
    """The run's snapshots to a movie; returns what was drawn (frames, times, largest clump fraction)."""
    check_output(output)
    if not (fps > 0 and np.isfinite(fps)):
        raise ValueError(f"--fps = {fps}: frames per second must be a positive number")
    if not (64 <= size_px <= 4096):
        raise ValueError(f"--size = {size_px}: the movie's side in pixels must be within 64-4096")
    parent = Path(output).resolve().parent
    if not parent.is_dir():
        raise ValueError(f"-o {output}: the folder {parent} does not exist")
    frames = read(run_file)
    pictures = render(frames, size_px)
    write(pictures, output, fps)
    return {
        "frames": len(pictures),
        "times": frames.times.tolist(),
        "largest_clump_fraction": float(np.nanmax(frames.mass_fraction)) if frames.times.size else float("nan"),
    }
