"""`ringsim run`: the per-run netCDF file, checkpoints that resume bit for bit after SIGKILL, atomic output,
blow-up handling and the refusal of bad invocations before any work."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr
import yaml

import ringsim
from ringsim import Gravity, Scene, Simulation
from ringsim.run.runner import RunError, RunSettings, checkpoint_path, run

# A small self-gravitating scene: N = 100 gives L = 35.4 m and D_clump = 11 m, so eq. (11) admits r_grav = 15 m.
SMALL = Scene(n_particles=100, a_km=135_000, gravity=Gravity(r_grav=15.0), seed=4)
SETTINGS = RunSettings(orbits=1.0, sample_every=0.1, snapshot_every=0.5, checkpoint_every=0.5, n_min=10)


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "ringsim", *args], capture_output=True, text=True, cwd=cwd, timeout=300, check=False
    )


@pytest.fixture(scope="module")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run") / "small.nc"
    return run(SMALL, out, SETTINGS)


def test_file_is_self_describing(small_run: Path) -> None:
    """Every variable and coordinate has CF `units` and `long_name`; the global attributes hold every scene
    parameter, the derived quantities, software version, git commit, CPU, wall time and counters."""
    ds = xr.open_dataset(small_run)
    for name in list(ds.data_vars) + list(ds.coords):
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs, name
    for key in ("Conventions", "title", "source", "history", "ringsim_version", "git_commit", "cpu", "wall_seconds"):
        assert key in ds.attrs, key
    assert ds.attrs["ringsim_version"] == ringsim.__version__
    flat = {
        "scene_a_km": 135_000.0,
        "scene_n_particles": 100,
        "scene_seed": 4,
        "scene_gravity_r_grav": 15.0,
        "scene_gravity_law": "direct",
        "scene_impacts_restitution": "bridges",
        "scene_friction_k_f": 0.0,
        "scene_sizes_law": "identical",
        "scene_c_init": "none",
    }
    for key, value in flat.items():
        assert ds.attrs[key] == value, key
    n_scene_leaves = sum(len(v) if isinstance(v, dict) else 1 for v in SMALL.as_dict().values())
    assert sum(1 for k in ds.attrs if k.startswith("scene_") and k != "scene_json") == n_scene_leaves
    derived = SMALL.derived
    assert ds.attrs["derived_L"] == pytest.approx(derived["L"], rel=1e-15)
    assert float(ds["derived_Sigma"]) == pytest.approx(derived["Sigma"], rel=1e-15)
    assert ds["derived_Sigma"].attrs["units"] == "kg m-2"
    assert ds.attrs["counter_steps"] == derived["steps_per_orbit"]  # one orbit
    assert Scene.from_dict(__import__("json").loads(ds.attrs["scene_json"])) == SMALL


@pytest.mark.parametrize("stepping", ["paper", "fast"])
def test_source_names_the_stepping(tmp_path: Path, stepping: str) -> None:
    """The file's `source` names the scheme the run took (every file said "paper mode" before, fast ones too)."""
    scene = SMALL.with_values({"stepping": stepping})
    out = run(scene, tmp_path / "run.nc", RunSettings(orbits=0.05, sample_every=0.05, snapshot_every=0.05, n_min=10))
    assert xr.open_dataset(out).attrs["source"] == f"{ringsim.provenance.software()}, {stepping} mode"


def test_file_holds_the_run(small_run: Path) -> None:
    """Time series every 0.1 orbit from 0 to 1, snapshots at 0, 0.5 and 1 orbits that are bit-identical to a
    separate in-memory simulation of the same scene, and the per-run results as scalars; also readable by the
    plain netCDF4 library."""
    ds = xr.open_dataset(small_run)
    np.testing.assert_allclose(ds["time"], np.arange(11) * 0.1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ds["snapshot"], [0.0, 0.5, 1.0], atol=1e-12)
    assert ds["renyi"].dims == ("time", "renyi_grid", "renyi_q")
    assert ds["clump_label"].shape == (11, 100)
    sim = Simulation(SMALL)
    sim.run(0.5)
    assert np.array_equal(ds["x"].sel(snapshot=0.5).values, sim.positions[:, 0])
    assert np.array_equal(ds["vz"].sel(snapshot=0.5).values, sim.velocities[:, 2])
    assert np.array_equal(ds["radius"].values, sim.radii)
    assert float(ds["energy"].isel(time=5)) == sim.energy()
    assert float(ds["impacts_per_particle"].isel(time=5)) == 2 * sim.counters["impacts"] / 100
    for name in ("accreted_2", "accreted_8", "aggregate_time_fraction", "mean_H_q", "T_acc", "N_acc"):
        assert ds[name].ndim == 0
    assert float(ds["T_acc"]) == np.inf or 0 <= float(ds["T_acc"]) <= 1.0
    assert np.all(ds["c_total"] > 0) and np.all(np.isfinite(ds["H_q"]))
    with netCDF4.Dataset(small_run) as nc:
        assert nc.variables["x"].filters()["zlib"]
        assert nc.variables["c_r"].units == "m s-1"


def test_resume_after_sigkill_gives_the_same_data(tmp_path: Path) -> None:
    """A run killed with SIGKILL after its first checkpoint and resumed writes the same data variables, bit for
    bit, as an uninterrupted run (only attributes such as the wall time may differ)."""
    scene_file = tmp_path / "scene.yaml"
    scene_file.write_text(yaml.safe_dump(SMALL.as_dict()), encoding="utf-8")
    args = ["--scene", str(scene_file), "--orbits", "2", "--sample-every", "0.1", "--snapshot-every", "0.5"]
    args += ["--checkpoint-every", "0.3", "--n-min", "10"]
    whole = tmp_path / "whole.nc"
    assert cli("run", *args, "-o", str(whole)).returncode == 0

    killed = tmp_path / "killed.nc"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ringsim", "run", *args, "-o", str(killed)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    ckpt = checkpoint_path(killed)
    deadline = time.monotonic() + 120
    while not ckpt.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert ckpt.exists(), "no checkpoint appeared"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not killed.exists()
    with np.load(ckpt) as saved:
        before = float(saved["wall_seconds"])
    assert before > 0
    resumed = cli("run", *args, "-o", str(killed), "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert not ckpt.exists()  # removed once the file is written

    a, b = xr.open_dataset(whole), xr.open_dataset(killed)
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
    assert a.attrs["counter_impacts"] == b.attrs["counter_impacts"]
    assert b.attrs["wall_seconds"] > before  # the time before the kill is carried over


def test_blow_up_stops_without_output(tmp_path: Path) -> None:
    """A scene whose impacts are far too fast for its spring (ω0/Ω = 10, impacts at ~1 m/s) stops with an error
    naming the particles and the time, leaves no file at the output path and no temporary file beside it."""
    scene = Scene(
        n_particles=100, gravity=Gravity(law="none"), c_init=0.05, impacts=ringsim.Impacts(omega0_over_omega=10)
    )
    out = tmp_path / "blown.nc"
    with pytest.raises(RunError, match=r"particles \d+ and \d+ at t = .* orbits exceeds the bound"):
        run(scene, out, RunSettings(orbits=1.0, checkpoint_every=0.2))
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if not p.name.endswith(".checkpoint.npz")] == []


def test_progress_is_logged_when_not_a_terminal(tmp_path: Path) -> None:
    """Without a terminal the run logs a line every 5 % with orbits per minute and the ETA."""
    out = tmp_path / "p.nc"
    done = cli("run", "--set", "n_particles=60", "--set", "gravity.law=none", "--orbits", "0.4", "-o", str(out))
    assert done.returncode == 0, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.startswith("ringsim run:") and "%" in line]
    assert len(lines) >= 4
    assert "orbits/min" in lines[-1] and "ETA" in lines[-1] and "100.0 %" in lines[-1]
    assert out.exists()


def test_an_audited_run_records_the_audit(tmp_path: Path) -> None:
    """`ringsim run --audit`: the file's counters hold the audit's, none missed; without it, none audited."""
    args = ["--set", "n_particles=60", "--set", "gravity.r_grav=11", "--orbits", "0.2", "--checkpoint-every", "0"]
    for flag, name in ((["--audit"], "audited.nc"), ([], "plain.nc")):
        done = cli("run", *args, *flag, "-o", str(tmp_path / name))
        assert done.returncode == 0, done.stderr
    with xr.open_dataset(tmp_path / "audited.nc") as audited, xr.open_dataset(tmp_path / "plain.nc") as plain:
        assert audited.attrs["counter_missed_contacts"] == 0 and audited.attrs["counter_impacts"] > 0
        assert audited.attrs["counter_impacts"] == plain.attrs["counter_impacts"]
        assert plain.attrs["counter_let_go_touches"] == 0
        np.testing.assert_array_equal(audited["c_total"].values, plain["c_total"].values)


BAD_INVOCATIONS = {
    "unknown key": (["--set", "gravity.rgrav=20"], "gravity.rgrav"),
    "bad value": (["--set", "tau=-1"], "'tau'"),
    "wrong type": (["--set", "n_particles=many"], "'n_particles'"),
    "group given a value": (["--set", "friction=1"], "'friction' is a group"),
    "no equals sign": (["--set", "a_km"], "key=value"),
    "unknown preset": (["--scene", "nonstandard"], "unknown scene 'nonstandard'"),
    "missing scene file": (["--scene", "absent.yaml"], "absent.yaml does not exist"),
    "negative orbits": (["--orbits", "-3"], "'orbits'"),
    "zero sample interval": (["--sample-every", "0"], "'sample_every'"),
    "overlap bound": (["--max-overlap", "2"], "'max_overlap'"),
    "tiny clumps": (["--n-min", "1"], "'n_min'"),
    "eq. 11": (["--set", "gravity.r_grav=60"], "gravity.r_grav"),
}


@pytest.mark.parametrize("case", list(BAD_INVOCATIONS))
def test_bad_invocations_are_refused(case: str, tmp_path: Path) -> None:
    """Each bad invocation exits non-zero before any work, with a message naming the problem, and writes nothing."""
    extra, message = BAD_INVOCATIONS[case]
    out = tmp_path / "out.nc"
    done = cli("run", *extra, "-o", str(out), cwd=tmp_path)
    assert done.returncode != 0
    assert message in done.stderr, done.stderr
    assert not out.exists() and not checkpoint_path(out).exists()


def test_existing_output_resume_and_folders_are_checked(tmp_path: Path) -> None:
    """An existing output needs --force, --resume needs a checkpoint, the output folder must exist, and a YAML
    file with an unknown key or bad syntax is refused; all exit non-zero and leave the existing file untouched."""
    out = tmp_path / "exists.nc"
    out.write_bytes(b"precious")
    cases = [
        (["-o", str(out)], "exists: use --force"),
        (["-o", str(tmp_path / "new.nc"), "--resume"], "no checkpoint to resume from"),
        (["-o", str(tmp_path / "missing" / "x.nc")], "does not exist"),
        ([], "the following arguments are required: -o/--output"),
    ]
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("a_km: 130000\ngravity: {rgrav: 3}\n", encoding="utf-8")
    cases.append((["--scene", str(bad_yaml), "-o", str(tmp_path / "y.nc")], "gravity.rgrav"))
    broken = tmp_path / "broken.yaml"
    broken.write_text("a_km: [130000\n", encoding="utf-8")
    cases.append((["--scene", str(broken), "-o", str(tmp_path / "z.nc")], "not valid YAML"))
    for args, message in cases:
        done = cli("run", *args)
        assert done.returncode != 0, args
        assert message in done.stderr, (args, done.stderr)
    assert out.read_bytes() == b"precious"


# --------------------------------------------------------------------------------------------------------------------
# Runs that stop at their accretion


def accreting_scene(a_km: float, seed: int) -> Scene:
    """N = 100 with soft springs: aggregates within a few orbits at 160 000 km, none at 125 000 km."""
    return Scene(n_particles=100, a_km=a_km, gravity=Gravity(r_grav=15.0), seed=seed).with_values(
        {"impacts.omega0_over_omega": 100}
    )


def test_a_run_stopped_at_its_accretion_keeps_the_onset(tmp_path: Path) -> None:
    """On the same seeds, with and without stop_when_accreted: identical accretion begins / continuous distances
    and per-run accreted_2, T_acc and N_acc; the stopped runs end 2 orbits after the first post-discard aggregate
    at the latest check (every orbit), say so in their attributes and leave the whole-run measures unmeasured."""
    from ringsim.diagnostics.analysis import accretion_distances

    distances, seeds = (125_000.0, 160_000.0), (1, 2)
    whole_settings = RunSettings(orbits=6, discard=2, n_min=10, checkpoint_every=0, max_overlap=0.45)
    results = {}
    for stop in (False, True):
        settings = RunSettings(**{**whole_settings.__dict__, "stop_when_accreted": stop})
        for a in distances:
            for seed in seeds:
                if stop and (a, seed) == (160_000.0, 2):  # one of them through the command line
                    scene_file = tmp_path / "scene.yaml"
                    scene_file.write_text(yaml.safe_dump(accreting_scene(a, seed).as_dict()), encoding="utf-8")
                    out = tmp_path / "cli.nc"
                    args = ["--orbits", "6", "--discard", "2", "--n-min", "10", "--checkpoint-every", "0"]
                    args += ["--max-overlap", "0.45", "--stop-when-accreted", "-o", str(out)]
                    assert cli("run", "--scene", str(scene_file), *args).returncode == 0
                    path = out
                else:
                    path = run(accreting_scene(a, seed), tmp_path / f"{stop}-{a:g}-{seed}.nc", settings)
                results[stop, a, seed] = xr.open_dataset(path).load()
    grids = {
        stop: np.array([[float(results[stop, a, s]["accreted_2"]) for s in seeds] for a in distances])
        for stop in (False, True)
    }
    assert grids[True][1].sum() == 2 and grids[True][0].sum() == 0  # the test means something: both kinds of layer
    assert accretion_distances(distances, grids[True]) == accretion_distances(distances, grids[False])
    for a in distances:
        for seed in seeds:
            whole, stopped = results[False, a, seed], results[True, a, seed]
            for name in ("accreted_2", "T_acc", "N_acc"):
                assert float(whole[name]) == float(stopped[name]), (a, seed, name)
            if float(stopped["accreted_2"]):
                end = float(stopped["time"].values[-1])
                assert stopped.attrs["stopped_early"] == 1 and stopped.attrs["stopped_at_orbits"] == end
                assert end < 6 and "accretion confirmed" in stopped.attrs["stop_reason"]
                for name in ("accreted_8", "aggregate_time_fraction", "mean_H_q"):
                    assert np.isnan(float(stopped[name])) and "not measured" in stopped[name].attrs["long_name"]
                # the clump that confirmed it was seen >= 2 orbits earlier, and less than one check interval more
                seen = float(stopped.attrs["stop_reason"].split("t = ")[1].split(" ")[0])
                assert 2.0 - 1e-9 <= end - seen < 3.0 + 1e-9 and seen >= 2.0 - 1e-9
                assert np.array_equal(stopped["x"].values, whole["x"].sel(snapshot=stopped["snapshot"]).values)
            else:
                assert stopped.attrs["stopped_early"] == 0 and float(stopped["time"].values[-1]) == 6.0


def test_impacts_count_for_both_particles(tmp_path: Path) -> None:
    """The paper's impact frequency: one head-on impact between two of 12 particles (the other 10 far apart and at
    rest in a plain periodic box) is one impact for each of the two, 2/12 impacts per particle."""
    from two_body import free_scene

    from ringsim.run.runner import Sampler
    from ringsim.studies.accuracy import pair_state

    scene = free_scene().with_values({"n_particles": 12})
    radii = np.ones(12)
    pos, vel = np.zeros((12, 3)), np.zeros((12, 3))
    pos[:2], vel[:2], _ = pair_state(radii[:2], np.array([2.01, 0.0, 0.0]), np.array([-1e-3, 0.0, 0.0]))
    pos[2:, 1] = 10.0 * np.arange(1, 11)
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii)
    sampler = Sampler(scene, RunSettings(), 12, None)
    sampler.sample(sim, 0.0)
    sim.advance(round(30.0 / sim.derived["dt"]))  # touch after 10 s, apart again well before 30 s
    sampler.sample(sim, 0.0)
    assert sim.counters["impacts"] == 1
    assert sampler.records["impacts_per_particle"] == [0.0, 2.0 / 12.0]
    span = sampler.records["time"][1]
    assert sampler.records["impact_rate"][1] == pytest.approx(2.0 / 12.0 / span, rel=1e-12)
