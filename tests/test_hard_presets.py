"""The hard-case presets of config/scenes/ run as a user runs them (`ringsim run`, one file per run): a short
version of each in the default suite and the paper-length run (50 orbits, 1000 for τ ≤ 0.1) behind `--long`.

What a naive code does with these scenes: stiff springs with a step sized for soft ones blow up; strong
dissipation with an unclipped dashpot glues particles together; a mass ratio of 1000 lets the small particles,
which move fastest, sink deep into the large ones; a dense layer overloads an all-pairs contact search and piles
up overlaps. What the checks prove, for every preset: the run completes and its file is written; no contact ever
overlaps deeper than the free two-body impact at the fastest onset speed seen in the run allows (with 10 % for
multi-body compression), so nothing sinks in or is caught late; the layer's velocity dispersion stays bounded
(no numerical heating runaway)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from two_body import peak_overlap

import ringsim
from ringsim import Scene
from ringsim.run.runner import RunSettings, run

SCENES = Path(__file__).resolve().parent.parent / "config" / "scenes"
PRESETS = ("stiff_springs", "strong_dissipation", "mass_ratio_1000", "dense_packing")
SHORT_ORBITS = {"stiff_springs": 0.1, "strong_dissipation": 0.5, "mass_ratio_1000": 0.5, "dense_packing": 0.5}


def preset(name: str) -> Scene:
    return Scene.from_dict(yaml.safe_load((SCENES / f"{name}.yaml").read_text(encoding="utf-8")) or {})


def restitution_at(scene: Scene, speed: float) -> float:
    law = scene.impacts
    if law.restitution == "constant":
        return law.eps_n
    return ringsim.bridges_eps(speed, law.v_c, law.exponent, law.floor)


def check_preset_run(name: str, orbits: float, out: Path) -> dict[str, float]:
    """Runs the preset to a file and checks it; returns the measured figures."""
    scene = preset(name)
    sample = min(0.1, orbits / 5)
    settings = RunSettings(orbits=orbits, sample_every=sample, snapshot_every=max(2.0, sample), checkpoint_every=5.0)
    ds = xr.open_dataset(run(scene, out, settings))
    assert np.isfinite(ds["x"]).all() and np.isfinite(ds["vx"]).all()
    assert ds.attrs["counter_impacts"] > 0
    # Deepest overlap against the free impact at the fastest onset: ξ_max = peak(g) v/ω0 for the pair's law,
    # as a fraction of r_i + r_j, which is at least twice the smallest radius.
    speed = ds.attrs["counter_max_onset_speed"]
    g = ringsim.damping_for_restitution(restitution_at(scene, speed))
    allowed = peak_overlap(g) * speed / ds.attrs["derived_omega0"] / (2.0 * float(ds["radius"].min()))
    deepest = ds.attrs["counter_max_overlap"]
    assert 0 < deepest <= 1.1 * allowed
    # Bounded heating: the dispersion at the end is within a factor 5 of its largest value over the first tenth
    # of the run (a runaway grows without bound; wakes and collapse change it by factors of 2-3).
    c = ds["c_total"].values
    early = c[: max(2, len(c) // 10)].max()
    assert c[-1] <= 5.0 * early
    assert c.max() <= 10.0 * early
    return {"deepest": deepest, "allowed": allowed, "c_end_over_early": float(c[-1] / early)}


@pytest.mark.parametrize("name", PRESETS)
def test_preset_runs_short(name: str, tmp_path: Path) -> None:
    """A short run of each preset: the file is written and the overlap and heating checks hold."""
    check_preset_run(name, SHORT_ORBITS[name], tmp_path / f"{name}.nc")


@pytest.mark.long
@pytest.mark.parametrize("name", PRESETS)
def test_preset_runs_paper_length(name: str, tmp_path: Path) -> None:
    """The paper-length run of each preset (50 orbits; the stiff springs take 8× the steps of the standard scene,
    about 20 minutes here)."""
    check_preset_run(name, 1000.0 if preset(name).tau <= 0.1 else 50.0, tmp_path / f"{name}.nc")
