"""`ringsim animate`: one frame per snapshot, particles through the shear-periodic boundary, and a clump's colour
that follows its members when clumps change rank."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from PIL import Image

from ringsim.run import animate


def test_a_clump_keeps_its_identity_when_its_rank_changes() -> None:
    # frame 0: A (0-4) is clump 0, B (5-7) clump 1; frame 1: B has grown past A and is labelled 0; frame 2: A takes
    # particle 5 from B, what is left of B (8-10) is a clump of its own, and 11-12, in no clump before, form a new one
    labels = np.array(
        [
            [0, 0, 0, 0, 0, 1, 1, 1, -1, -1, -1, -1, -1],
            [1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, -1, -1],
            [0, 0, 0, 0, 0, 0, -1, -1, 2, 2, 2, 1, 1],
        ]
    )
    ids = animate.clump_identities(labels)
    a, b = ids[0, 0], ids[0, 5]
    assert a != b
    assert (ids[1, :5] == a).all() and (ids[1, 5:11] == b).all()
    assert (ids[2, :6] == a).all()  # most of its members were A
    assert (ids[2, 8:11] == b).all()  # all of its members were B
    assert ids[2, 11] == ids[2, 12] and ids[2, 11] not in (a, b)
    assert (ids[labels == -1] == -1).all()


def two_clumps(swap: bool) -> animate.Frames:
    """Two frames of two clumps, A at x < 0 and B at x > 0, whose size ranks swap in the second frame."""
    box = 40.0
    rng = np.random.default_rng(1)
    a = np.column_stack([rng.uniform(-14, -6, 8), rng.uniform(-4, 4, 8)])
    b = np.column_stack([rng.uniform(6, 14, 6), rng.uniform(-4, 4, 6)])
    pos = np.vstack([a, b])
    first = [0] * 8 + [1] * 6
    second = [1] * 8 + [0] * 6 if swap else first
    return animate.Frames(
        x=np.stack([pos[:, 0]] * 2),
        y=np.stack([pos[:, 1]] * 2),
        radius=np.full(14, 1.0),
        times=np.array([0.0, 2.0]),
        clump=np.array([first, second]),
        h_q=np.array([3.0, 2.5]),
        mass_fraction=np.array([8 / 14, 8 / 14]),
        box=box,
        shear_speed=0.0,
        period=1.0,
        title="two clumps",
    )


def palette_pixels(image: np.ndarray, ident: int) -> int:
    from matplotlib import colormaps

    colour = np.asarray(colormaps["tab10"].colors[ident]) * 255
    return int(np.count_nonzero(np.abs(image.astype(float) - colour).max(axis=-1) < 12))


def test_a_clumps_colour_follows_its_members_in_the_rendered_frames() -> None:
    pictures = animate.render(two_clumps(swap=True), size_px=320)
    assert len(pictures) == 2
    for picture in pictures:
        left, right = picture[:, :160], picture[:, 160:]
        # A (identity 0) on the left, B (identity 1) on the right, in both frames although their labels swapped
        assert palette_pixels(left, 0) > 200 and palette_pixels(left, 1) == 0
        assert palette_pixels(right, 1) > 200 and palette_pixels(right, 0) == 0


def test_images_across_the_shear_periodic_boundary() -> None:
    frames = two_clumps(swap=False)
    x = frames.x.copy()
    x[0, 0] = 19.5  # 0.5 m inside the x = +L/2 edge: its image shows at x = -20.5, slid along y by the shear
    slid = animate.Frames(**{**frames.__dict__, "x": x, "shear_speed": 3.0, "times": np.array([0.5, 2.0])})
    index, xs, ys = animate.images(slid, 0)
    copies = np.flatnonzero(index == 0)
    assert sorted(np.round(xs[copies], 6)) == [-20.5, 19.5]
    image = copies[np.argmin(xs[copies])]
    expected = (slid.y[0, 0] + 3.0 * 0.5 * 1.0 + 20.0) % 40.0 - 20.0  # y - (-1) * slide, wrapped into the box
    assert ys[image] == pytest.approx(expected)
    assert (index != 0).sum() == 13  # the others are far from every edge: no copies


def test_ringsim_animate_writes_one_frame_per_snapshot(tmp_path: Path) -> None:
    run = tmp_path / "run.nc"
    cmd = [sys.executable, "-m", "ringsim", "run", "--set", "n_particles=40", "--set", "gravity.r_grav=10"]
    cmd += ["--orbits", "1", "--sample-every", "0.1", "--snapshot-every", "0.2", "-o", str(run)]
    subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=300)
    with xr.open_dataset(run) as ds:
        snapshots = ds.sizes["snapshot"]
    assert snapshots == 6  # t = 0, 0.2, ..., 1 orbit
    movie = tmp_path / "run.gif"
    done = subprocess.run(
        [sys.executable, "-m", "ringsim", "animate", str(run), "-o", str(movie)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    with Image.open(movie) as gif:
        assert gif.n_frames == snapshots and gif.size == (480, 480)
    again = subprocess.run(
        [sys.executable, "-m", "ringsim", "animate", str(run), "-o", str(movie)], capture_output=True, text=True
    )
    assert again.returncode == 2 and "--force" in again.stderr


@pytest.mark.parametrize(
    ("output", "message"),
    [("movie.avi", "a movie is written as .gif"), ("missing/movie.gif", "the folder .* does not exist")],
)
def test_bad_movie_outputs_are_refused(tmp_path: Path, output: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        animate.animate(tmp_path / "nothing.nc", tmp_path / output)


def test_a_file_without_snapshots_is_named(tmp_path: Path) -> None:
    path = tmp_path / "empty.nc"
    xr.Dataset({"T_acc": ((), 1.0)}).to_netcdf(path)
    with pytest.raises(ValueError, match=r"empty\.nc has no particle snapshots"):
        animate.animate(path, tmp_path / "movie.gif")


def test_an_mp4_without_ffmpeg_is_refused_before_any_work(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setattr(animate.shutil, "which", lambda name: None)
    with pytest.raises(ValueError, match=r"MP4 needs ffmpeg on PATH .*\.gif needs nothing more"):
        animate.animate(tmp_path / "nothing.nc", tmp_path / "movie.mp4")


def test_an_mp4_has_one_frame_per_snapshot(tmp_path: Path) -> None:
    import shutil

    if shutil.which("ffmpeg") is None or shutil.which("ffprobe") is None:
        pytest.skip("ffmpeg is not installed (apt-get install ffmpeg); the GIF needs nothing more")
    movie = tmp_path / "two.mp4"
    animate.write(animate.render(two_clumps(swap=True), size_px=160), movie, fps=4.0)
    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries", "stream=nb_read_frames"]
        + ["-of", "csv=p=0", str(movie)],
        capture_output=True,
        text=True,
        check=True,
    )
    assert int(probe.stdout.strip()) == 2
