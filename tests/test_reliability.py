"""Bad input is refused before any work with a message that names the parameter or file, the value and what is
allowed; damaged files say which file and what to do; a run killed at any moment, even between a checkpoint's write
and its rename, resumes bit for bit. docs/reliability.md lists these cases by class.

"Before any work" is asserted, not timed: the classes that do the work (the simulation, the benchmark studies) are
replaced by ones that fail the test when they are built.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import xarray as xr
import yaml

import ringsim
from ringsim import Friction, Gravity, Impacts, Scene, Sizes, cli
from ringsim.run import files
from ringsim.run.runner import CheckpointError, RunSettings, checkpoint_path, run

SMALL = Scene(n_particles=60, a_km=135_000, gravity=Gravity(r_grav=11.0), seed=3)
QUICK = RunSettings(orbits=0.6, sample_every=0.1, snapshot_every=0.3, checkpoint_every=0.2, n_min=10, discard=0.0)


class WorkStarted(AssertionError):
    pass


@pytest.fixture
def no_work(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any simulation or benchmark study started fails the test."""

    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise WorkStarted("work started before the refusal")

    monkeypatch.setattr("ringsim.run.runner.Simulation", refuse)
    monkeypatch.setattr("ringsim.simulation.Simulation", refuse)
    monkeypatch.setattr("ringsim.studies.effect_costs.effect_costs", refuse)
    monkeypatch.setattr("ringsim.studies.effect_costs.accuracy_cost", refuse)
    monkeypatch.setattr("ringsim.studies.speed.speed_study", refuse)


def refused(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    """`ringsim ARGS` in this process: exit status 2 (a refused input), its message."""
    code = cli.main(list(args))
    err = capsys.readouterr().err
    assert code == 2, (args, code, err)
    return err


def write(path: Path, text: str | bytes) -> Path:
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return path


# --------------------------------------------------------------------------------------------------------------------
# 1-2. Outputs and checkpoints, checked before the run


def test_outputs_that_cannot_be_written_are_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_work: None
) -> None:
    """A folder as output, an empty name, a missing folder and a folder that cannot be written (here /proc, which
    refuses new files whoever asks; a chmod-ed folder does not stop root) are refused naming the path. A 50-orbit
    run is asked for: had the work started, the patched simulation would have failed the test."""
    long = ["run", "--orbits", "50"]
    assert "is a folder" in refused(capsys, *long, "-o", str(tmp_path))
    assert "give a file name" in refused(capsys, *long, "-o", "")
    assert "does not exist" in refused(capsys, *long, "-o", str(tmp_path / "absent" / "x.nc"))
    assert "/proc cannot be written" in refused(capsys, *long, "-o", "/proc/ringsim-test.nc")
    if os.geteuid() != 0:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        assert f"{locked} cannot be written" in refused(capsys, *long, "-o", str(locked / "x.nc"))
    message = refused(capsys, "bench", "--json", str(tmp_path / "absent" / "bench.json"))
    assert "--json folder" in message and "does not exist" in message


def test_a_checkpoint_is_never_overwritten_without_force(tmp_path: Path) -> None:
    """An output whose checkpoint exists is refused without --resume or --force (naming both) and the checkpoint is
    left as it was; --force starts again and removes it, --resume continues it."""
    out = tmp_path / "run.nc"
    ckpt = checkpoint_path(out)
    write(ckpt, b"an interrupted run's state")
    with pytest.raises(ValueError, match="--resume.*--force"):
        run(SMALL, out, QUICK)
    assert ckpt.read_bytes() == b"an interrupted run's state" and not out.exists()
    run(SMALL, out, QUICK, force=True)
    assert out.exists() and not ckpt.exists()


# --------------------------------------------------------------------------------------------------------------------
# 3. Settings that would have no effect


INERT = {
    "friction.k_f": (dict(friction=Friction(law="none", k_f=0.1)), "friction.law = 'none'"),
    "impacts.eps_n": (dict(impacts=Impacts(restitution="bridges", eps_n=1.5)), "impacts.restitution = 'bridges'"),
    "impacts.v_c": (dict(impacts=Impacts(restitution="constant", v_c=1e-4)), "impacts.restitution = 'constant'"),
    "gravity.r_grav": (dict(gravity=Gravity(law="none", r_grav=1e4)), "gravity.law = 'none'"),
    "gravity.precision": (dict(gravity=Gravity(law="none", precision="mixed")), "gravity.law = 'none'"),
    "sizes.r_min": (dict(sizes=Sizes(law="identical", r_min=5.0, r_max=0.5)), "sizes.law = 'identical'"),
    "sizes.radius": (dict(sizes=Sizes(law="power_law", radius=2.0)), "sizes.law = 'power_law'"),
}


@pytest.mark.parametrize("name", list(INERT))
def test_a_setting_its_switch_makes_inert_is_refused(name: str) -> None:
    """A parameter set away from its default under a switch that ignores it is refused naming both."""
    overrides, switch = INERT[name]
    with pytest.raises(ValueError, match=rf"'{name}' = .* has no effect with {switch}"):
        Scene(**overrides).validate()


def test_inert_settings_are_refused_on_the_command_line(capsys: pytest.CaptureFixture[str], no_work: None) -> None:
    message = refused(capsys, "simulate", "--set", "friction.k_f=0.1")
    assert "'friction.k_f' = 0.1" in message and "friction.law = 'none'" in message
    message = refused(capsys, "simulate", "--set", "gravity.law=none", "--set", "gravity.r_grav=1e4")
    assert "'gravity.r_grav' = 10000" in message


def test_python_and_core_defaults_agree() -> None:
    """The inert check compares with the core's defaults: the Python scene's must be the same numbers."""
    core = ringsim._core.SceneConfig()
    scene = Scene()
    for group in ("sizes", "gravity", "impacts", "friction"):
        for key, value in getattr(scene, group).__dict__.items():
            assert getattr(getattr(core, group), key) == value, f"{group}.{key}"
    for key in ("a_km", "n_particles", "density", "tau", "seed", "frame", "steps_per_impact", "stepping"):
        assert getattr(core, key) == getattr(scene, key), key


# --------------------------------------------------------------------------------------------------------------------
# 4. Runs too short for their discarded start


def test_a_run_within_its_discarded_start_measures_no_accretion(tmp_path: Path) -> None:
    """0.6 orbits with the default discard of 10: accreted_2/_8 and methods 2-3 are NaN, 'not measured' and why, not
    0; T_acc (which does not depend on the discard) is still measured."""
    path = run(SMALL, tmp_path / "short.nc", RunSettings(orbits=0.6, checkpoint_every=0, n_min=10))
    with xr.open_dataset(path) as ds:
        for name in ("accreted_2", "accreted_8", "aggregate_time_fraction", "mean_H_q"):
            assert np.isnan(ds[name].values), name
            assert "not measured" in ds[name].attrs["long_name"], name
        assert "0.6 orbits end before" in ds["accreted_2"].attrs["long_name"]
        assert not np.isnan(ds["T_acc"].values)


def test_a_window_too_short_for_accretion_is_refused_where_accretion_is_compared(
    capsys: pytest.CaptureFixture[str], no_work: None
) -> None:
    message = refused(capsys, "validate-fast", "--orbits", "0.1", "--seeds", "2")
    assert "'orbits' = 0.1" in message and "discard = 5" in message and "must exceed discard" in message
    message = refused(capsys, "validate-fast", "--orbits", "6", "--seeds", "2", "--accretion-distances", "140000")
    assert "'orbits' = 6" in message and "discard = 5" in message and "orbits >= discard + 2" in message
    settings = RunSettings(orbits=11.0)
    with pytest.raises(ValueError, match=r"discard = 10 \(the default for tau = 0.25\)"):
        settings.require_accretion_window(Scene())


def test_a_survey_refuses_runs_too_short_for_accretion(tmp_path: Path) -> None:
    from ringsim.survey import plan as survey

    root = Path(__file__).resolve().parents[1] / "config"
    config = yaml.safe_load((root / "smoke.yaml").read_text(encoding="utf-8"))
    config["run"].update(orbits=2, discard=0.5)
    with pytest.raises(survey.ConfigError, match=r"config key 'experiments\.\w+.*\.run'.*orbits >= discard \+ 2"):
        survey.plan(survey.validate_config(config, root / "schema.yaml"))


# --------------------------------------------------------------------------------------------------------------------
# 5. One overlap rule for `ringsim run` and `ringsim simulate`


def test_simulate_stops_at_the_overlap_bound_as_run_does(capsys: pytest.CaptureFixture[str]) -> None:
    """ω0/Ω = 10 lets impacts overlap by ~0.35-0.7 of r_i + r_j within 0.1 orbit: both commands stop, exit 1."""
    code = cli.main(["simulate", "--set", "impacts.omega0_over_omega=10", "--orbits", "1"])
    err = capsys.readouterr().err
    assert code == 1 and "exceeds the bound 0.25" in err and "stopped at t = 0.1000 orbits" in err


# --------------------------------------------------------------------------------------------------------------------
# 6. Damaged files


def damaged_checkpoints(good: bytes) -> dict[str, bytes]:
    middle = len(good) // 2
    return {
        "truncated": good[:middle],
        "empty": b"",
        "corrupted": good[:middle] + bytes(b ^ 0xFF for b in good[middle : middle + 64]) + good[middle + 64 :],
        "text": b"step = 1200\n",
    }


@pytest.fixture(scope="module")
def good_checkpoint(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    """A real checkpoint of SMALL/QUICK (written by a run stopped after it)."""
    folder = tmp_path_factory.mktemp("ckpt")
    out = folder / "run.nc"
    proc = subprocess.run(
        [sys.executable, "-c", KILL_AT_RENAME, str(out), "1", "rename"], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    return checkpoint_path(out).read_bytes()


@pytest.mark.parametrize("kind", ["truncated", "empty", "corrupted", "text"])
def test_a_damaged_checkpoint_names_itself_and_what_to_do(tmp_path: Path, kind: str, good_checkpoint: bytes) -> None:
    out = tmp_path / "run.nc"
    ckpt = write(checkpoint_path(out), damaged_checkpoints(good_checkpoint)[kind])
    with pytest.raises(CheckpointError) as err:
        run(SMALL, out, QUICK, resume=True)
    message = str(err.value)
    assert f"checkpoint {ckpt} is damaged" in message and "--force" in message
    assert "allow_pickle" not in message
    assert len(message) < 300, message  # the reader's reason in one short line, not the file's bytes


def test_a_checkpoint_of_another_version_says_so(tmp_path: Path, good_checkpoint: bytes) -> None:
    """A checkpoint written by another ringsim version is refused naming both versions (its contact history and
    counters need not mean the same: 0.2.0 began counting impacts per approach), not as another scene's."""
    import io

    with np.load(io.BytesIO(good_checkpoint), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    identity = json.loads(str(arrays["identity"]))
    identity["version"] = "0.1.0"
    arrays["identity"] = np.asarray(json.dumps(identity, sort_keys=True))
    out = tmp_path / "run.nc"
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    ckpt = write(checkpoint_path(out), buffer.getvalue())
    with pytest.raises(CheckpointError) as err:
        run(SMALL, out, QUICK, resume=True)
    message = str(err.value)
    assert f"checkpoint {ckpt} was written by ringsim 0.1.0, this is {ringsim.__version__}" in message
    assert "--force" in message and "another scene" not in message


def test_a_damaged_checkpoint_through_the_command_line(tmp_path: Path, good_checkpoint: bytes) -> None:
    out = tmp_path / "run.nc"
    write(checkpoint_path(out), damaged_checkpoints(good_checkpoint)["truncated"])
    scene = write(tmp_path / "scene.yaml", yaml.safe_dump(SMALL.as_dict()))
    args = [sys.executable, "-m", "ringsim", "run", "--scene", str(scene), "--orbits", "0.6", "-o", str(out)]
    proc = subprocess.run([*args, "--resume"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "is damaged" in proc.stderr and "Traceback" not in proc.stderr


def test_run_files_that_are_not_whole_are_found_and_set_aside(tmp_path: Path) -> None:
    """damaged_netcdf reads only the superblock: a whole file passes, a truncated one, a file of zeros and an empty
    one do not; set_aside_damaged moves exactly those; open_run names the file of any that does not open."""
    runs = tmp_path / "results" / "runs" / "standard" / "a_km~140000"
    runs.mkdir(parents=True)
    whole = run(SMALL, runs / "seed~01.nc", QUICK)
    good = whole.read_bytes()
    write(runs / "seed~02.nc", good[: len(good) // 2])
    write(runs / "seed~03.nc", bytes(2048))
    write(runs / "seed~04.nc", b"")
    assert files.damaged_netcdf(whole) is None
    assert files.damaged_netcdf(runs / "seed~02.nc") == f"truncated: {len(good) // 2} of its {len(good)} bytes"
    assert files.damaged_netcdf(runs / "seed~03.nc") == "not a netCDF-4 (HDF5) file"
    assert files.damaged_netcdf(runs / "seed~04.nc") == "empty"
    with pytest.raises(ValueError, match=r"run file .*seed~02.nc does not open \(truncated"):
        files.open_run(runs / "seed~02.nc")
    moved = files.set_aside_damaged(tmp_path / "results" / "runs", tmp_path / "results" / "damaged" / "runs")
    assert [p.name for p, _, _ in moved] == ["seed~02.nc", "seed~03.nc", "seed~04.nc"]
    assert sorted(p.name for p in runs.iterdir()) == ["seed~01.nc"]
    assert (tmp_path / "results" / "damaged" / "runs" / "standard" / "a_km~140000" / "seed~02.nc").exists()


# --------------------------------------------------------------------------------------------------------------------
# 7. Tiny and unphysical values


TINY = {
    "a_km = 1e-300": ({"a_km": 1e-300}, "'a_km' = 1e-300", "60268 < a_km"),
    "a_km inside Saturn": ({"a_km": 50_000}, "'a_km' = 50000", "Saturn's equatorial radius"),
    "a_km beyond the local model": ({"a_km": 1e9}, "'a_km' = 1000000000", "a_km <= 10000000"),
    "tau = 1e-6": ({"tau": 1e-6}, "'tau' = 1e-06", "would need 1497.93 MiB (at most 1024 MiB)"),
    "density = 1e-300": ({"density": 1e-300}, "'density' = 1e-300", "1 <= density"),
    "radius = 1e-300": ({"sizes.radius": 1e-300}, "'sizes.radius' = 1e-300", "0.001 <= sizes.radius"),
}


@pytest.mark.parametrize("case", list(TINY))
def test_tiny_and_unphysical_values_are_refused(case: str, capsys: pytest.CaptureFixture[str], no_work: None) -> None:
    values, named, allowed = TINY[case]
    sets = [f"--set={k}={v!r}" for k, v in values.items()]
    message = refused(capsys, "simulate", *sets)
    assert named in message and allowed in message, message


# --------------------------------------------------------------------------------------------------------------------
# 8. Messages


def test_messages_name_the_parameter_the_value_and_what_is_allowed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_work: None
) -> None:
    cases = [
        (["--seed", str(2**64)], "'seed' = 18446744073709551616 is not allowed: must be an integer below 2^63"),
        (["--set", "a_km=nan"], "'a_km' = nan is not allowed: must be a finite number"),
        (["--set", "impacts.omega0_over_omega=2e6"], "<= 1000000"),
        (["--set", "n_particles=many"], "'n_particles' = 'many' is not allowed: must be an integer"),
        (["--scene", str(tmp_path)], f"scene file {tmp_path} is a folder"),
    ]
    binary = write(tmp_path / "binary.yaml", bytes(range(256)))
    cases.append((["--scene", str(binary)], f"scene file {binary} is not a text file"))
    empty = write(tmp_path / "empty.yaml", "# only a comment\n")
    cases.append((["--scene", str(empty)], f"scene file {empty} is empty"))
    twice = write(tmp_path / "twice.yaml", "a_km: 130000\ntau: 0.25\na_km: 150000\n")
    cases.append((["--scene", str(twice)], "key 'a_km' appears twice (first at line 1)"))
    listed = write(tmp_path / "list.yaml", "- 1\n- 2\n")
    cases.append((["--scene", str(listed)], f"scene file {listed}: scene group 'scene' must be a mapping"))
    for args, message in cases:
        text = refused(capsys, "simulate", *args)
        assert message in text, (args, text)
        assert "Traceback" not in text and "pybind11" not in text and "(self:" not in text
    assert "'a_km' = -5 is not allowed" in refused(capsys, "bench", "--a-km", "-5")


def test_numpy_scalars_are_numbers() -> None:
    """Parameters from numpy arrays (a sweep in a notebook) are accepted as the numbers they are, and written to
    files as plain numbers."""
    scene = Scene(seed=np.int64(3), n_particles=np.int32(60), tau=np.float32(0.25), gravity=Gravity(r_grav=11.0))
    assert scene.derived["L"] == Scene(seed=3, n_particles=60, gravity=Gravity(r_grav=11.0)).derived["L"]
    assert json.loads(json.dumps(scene.as_dict()))["seed"] == 3
    with pytest.raises(ValueError, match="'seed' = True is not allowed: must be an integer"):
        Scene(seed=True).validate()


# --------------------------------------------------------------------------------------------------------------------
# kill -9 between a checkpoint's write and its rename


KILL_AT_RENAME = textwrap.dedent(
    """
    import os, signal, sys
    from pathlib import Path
    from ringsim import Gravity, Scene
    from ringsim.run.runner import CHECKPOINT_SUFFIX, RunSettings, run

    out, nth, when = Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    replace, seen = os.replace, [0]

    def dying_replace(src, dst):
        if str(dst).endswith(CHECKPOINT_SUFFIX):
            seen[0] += 1
            if seen[0] == nth and when == "write":  # the temporary file written, not yet renamed
                os.kill(os.getpid(), signal.SIGKILL)
            replace(src, dst)
            if seen[0] == nth:
                os.kill(os.getpid(), signal.SIGKILL)
            return
        replace(src, dst)

    os.replace = dying_replace
    scene = Scene(n_particles=60, a_km=135_000, gravity=Gravity(r_grav=11.0), seed=3)
    run(scene, out, RunSettings(orbits=0.6, sample_every=0.1, snapshot_every=0.3, checkpoint_every=0.2, n_min=10,
                                discard=0.0))
    """
)


def test_killed_between_a_checkpoints_write_and_its_rename_resumes_bit_for_bit(tmp_path: Path) -> None:
    """SIGKILL after the second checkpoint's temporary file is written and before it replaces the first: the first
    checkpoint is intact, the resumed run removes the half-done temporary file and writes the same data as an
    uninterrupted run."""
    whole = run(SMALL, tmp_path / "whole.nc", QUICK)
    out = tmp_path / "killed.nc"
    proc = subprocess.run(
        [sys.executable, "-c", KILL_AT_RENAME, str(out), "2", "write"], capture_output=True, text=True
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    leftovers = list(tmp_path.glob(".killed.nc.checkpoint.npz.tmp-*"))
    assert len(leftovers) == 1 and zipfile.is_zipfile(leftovers[0])
    with np.load(checkpoint_path(out)) as first:
        assert int(first["sample_index"]) == 2  # the first checkpoint (0.2 orbits), whole
    run(SMALL, out, QUICK, resume=True)
    assert not list(tmp_path.glob(".killed.nc*tmp-*")) and not checkpoint_path(out).exists()
    with xr.open_dataset(whole) as a, xr.open_dataset(out) as b:
        assert set(a.data_vars) == set(b.data_vars)
        for name in a.data_vars:
            assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


def test_a_slurm_cluster_whose_status_command_cannot_see_the_jobs_is_named() -> None:
    """The workflow's onstart check (ringsim.survey.slurm), on `scontrol show config` as clusters print it."""
    from ringsim.survey import slurm

    none = {"AccountingStorageType": "accounting_storage/none", "MinJobAge": "300 sec"}
    dbd = {"AccountingStorageType": "accounting_storage/slurmdbd", "MinJobAge": "300 sec"}
    message = slurm.status_command_problem("sacct", none)
    assert message and "keeps no accounting" in message and "--slurm-status-command squeue" in message
    assert slurm.status_command_problem("squeue", none) is None
    assert slurm.status_command_problem("sacct", dbd) is None and slurm.status_command_problem("squeue", dbd) is None
    # squeue forgets a job after MinJobAge; below 3 first intervals the executor itself falls back to sacct
    short = {**none, "MinJobAge": "60 sec"}
    message = slurm.status_command_problem("squeue", short, init_seconds=40)
    assert message and "MinJobAge = 60 s" in message and ">= 120" in message
    assert slurm.status_command_problem("squeue", short, init_seconds=15) is None
    assert slurm.status_command_problem("sacct", {}) is None  # scontrol did not answer: sbatch will say why
