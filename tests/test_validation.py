"""The validation benchmark of fast mode against paper mode (ringsim.studies.fast_validation): its statistics and
its kept
run summaries, on runs far too short to say anything of the physics (that is the benchmark's own job)."""

from __future__ import annotations

import dataclasses
import json

import pytest

from ringsim import Scene
from ringsim.run.runner import RunSettings
from ringsim.studies import fast_validation as validation

SETTINGS = RunSettings(orbits=0.3, discard=0.1, sample_every=0.05, snapshot_every=0.3, checkpoint_every=0)


def tiny_scene() -> Scene:
    return Scene.standard().with_values({"n_particles": 60, "gravity.r_grav": 11.0})


def test_welch_matches_hand_computation():
    """Welch's t-test of two samples with known means and variances: difference 1, standard error
    sqrt(1/3 + 1/3) (sample variances 1 each over 3 values), t = 1.2247 with 4 degrees of freedom, p = 0.288."""
    out = validation.welch([1.0, 2.0, 3.0], [2.0, 3.0, 4.0])
    assert out["difference"] == pytest.approx(1.0)
    assert out["standard_error"] == pytest.approx((2.0 / 3.0) ** 0.5)
    assert out["p_value"] == pytest.approx(0.2879, abs=1e-4)
    assert validation.welch([1.0, 1.0], [1.0, 1.0])["p_value"] == 1.0


def test_fisher_matches_hand_computation():
    """Fisher's exact test on accreting seeds: 5 of 5 against 0 of 5 has the two-sided p = 2/252 (the two most
    extreme of the C(10, 5) = 252 tables with these margins); 5 against 4 of 5 is no evidence (p = 1)."""
    assert validation.fisher(5, 0, 5) == pytest.approx(2 / 252)
    assert validation.fisher(5, 4, 5) == pytest.approx(1.0)
    assert validation.fisher(3, 3, 5) == 1.0


def test_deep_onset_comparison():
    """Deep onsets: 0 against 0 is no evidence (p = 1); 7 against 7 neither (p = P(X >= 7 | 14, 1/2) = 0.605);
    6 in fast mode against none in paper mode is (p = 2^-6)."""
    assert validation.more_often(0, 0) == 1.0
    assert validation.more_often(7, 7) == pytest.approx(0.6047, abs=1e-4)
    assert validation.more_often(6, 0) == pytest.approx(2.0**-6)


def test_kept_summaries_are_reused_and_keyed_by_settings(tmp_path, monkeypatch):
    """With a work directory each run's summary is written once; a second call reads them all (no run), and
    other settings make other files instead of reusing these."""
    result = validation.compare(tiny_scene(), [130_000.0], [0, 1], SETTINGS, work_dir=tmp_path)
    kept = sorted(tmp_path.glob("*.json"))
    assert len(kept) == 4  # 2 modes x 2 seeds
    assert {json.loads(p.read_text())["c_total"] > 0 for p in kept} == {True}
    assert set(result["distances"]["130000"]["observables"]) == set(validation.OBSERVABLES)

    def no_runs(*args, **kwargs):
        raise AssertionError("a kept run was run again")

    monkeypatch.setattr(validation, "_summaries", no_runs)
    again = validation.compare(tiny_scene(), [130_000.0], [0, 1], SETTINGS, work_dir=tmp_path)
    assert again["runs"] == result["runs"]
    with pytest.raises(AssertionError, match="run again"):
        other = RunSettings(orbits=0.4, discard=0.1, sample_every=0.05, snapshot_every=0.4, checkpoint_every=0)
        validation.compare(tiny_scene(), [130_000.0], [0, 1], other, work_dir=tmp_path)


def test_runs_in_parallel_give_the_same_result(tmp_path):
    """--jobs 2: the same summaries in the same order as one run at a time (each run its own seeded simulation), the
    same verdict; the seconds per run are the only difference."""

    def without_time(result):
        return {
            key: {mode: [{k: v for k, v in r.items() if k != "wall_seconds"} for r in rs] for mode, rs in by.items()}
            for key, by in result["runs"].items()
        }

    serial = validation.compare(tiny_scene(), [130_000.0], [0, 1], SETTINGS, work_dir=tmp_path / "serial")
    parallel = validation.compare(tiny_scene(), [130_000.0], [0, 1], SETTINGS, work_dir=tmp_path / "parallel", jobs=2)
    assert without_time(parallel) == without_time(serial) and parallel["equal"] == serial["equal"]
    assert len(list((tmp_path / "parallel").glob("*.json"))) == 4
    assert "2 runs at once" in validation.format_table(parallel)
    with pytest.raises(ValueError, match="jobs = 0 is not allowed"):
        validation.compare(tiny_scene(), [130_000.0], [0, 1], SETTINGS, work_dir=tmp_path / "none", jobs=0)


def test_refuses_bad_settings_before_running(tmp_path):
    with pytest.raises(ValueError, match="seeds"):
        validation.compare(tiny_scene(), [130_000.0], [0], SETTINGS, work_dir=tmp_path)
    with pytest.raises(ValueError, match="alpha"):
        validation.compare(tiny_scene(), [130_000.0], [0, 1], SETTINGS, alpha=1.5, work_dir=tmp_path)
    assert not list(tmp_path.iterdir())


def test_fast_overrides_reach_only_the_fast_runs(tmp_path):
    """--fast-set: the fast-mode runs take the overrides, paper mode's stay the reference. With and without them the
    paper runs are the same kept files and the fast runs are other ones; an unknown key is refused before any run."""
    with pytest.raises(ValueError, match="integrater"):
        validation.compare(
            tiny_scene(), [130_000.0], [0, 1], SETTINGS, work_dir=tmp_path, fast_overrides={"integrater": 1}
        )
    assert not list(tmp_path.iterdir())
    cheap = validation.compare(
        tiny_scene(), [130_000.0], [0, 1], SETTINGS, work_dir=tmp_path, fast_overrides={"integrator": "rk4"}
    )
    assert cheap["fast_overrides"] == {"integrator": "rk4"}
    assert "fast (integrator=rk4) against paper mode" in validation.format_table(cheap)
    plain = validation.compare(tiny_scene(), [130_000.0], [0, 1], SETTINGS, work_dir=tmp_path)
    kept = [p.name for p in tmp_path.glob("*.json")]
    assert sum(name.startswith("paper-") for name in kept) == 2 and sum(name.startswith("fast-") for name in kept) == 4
    assert cheap["runs"]["130000"]["paper"] == plain["runs"]["130000"]["paper"]


def test_audited_fast_runs_report_missed_contacts_and_any_fails_the_verdict(tmp_path, monkeypatch):
    """With RunSettings.audit the fast runs carry the audit's counters (none missed in these short runs) and the
    table prints them; a fast run with a missed contact makes the verdict NO whatever the statistics say."""
    audited = dataclasses.replace(SETTINGS, audit=True)
    result = validation.compare(tiny_scene(), [130_000.0], [0, 1], audited, work_dir=tmp_path)
    row = result["distances"]["130000"]
    assert row["missed_contacts"] == 0
    assert all("missed_contacts" in r for r in result["runs"]["130000"]["fast"])
    assert "audit of fast mode: missed contacts 0" in validation.format_table(result)

    def identical(scene: Scene, settings: RunSettings, work_dir: object) -> dict[str, float]:
        summary = {name: 1.0 + scene.seed for name in validation.OBSERVABLES}
        missed = 1.0 if scene.stepping == "fast" and scene.seed == 1 else 0.0
        return {**summary, "accreted": False, "wall_seconds": 1.0, "let_go_touches": missed, "missed_contacts": missed}

    monkeypatch.setattr(validation, "_summaries", identical)
    failed = validation.compare(tiny_scene(), [130_000.0], [0, 1], audited, work_dir=tmp_path / "stub")
    assert all(o["p_value"] == 1.0 for o in failed["distances"]["130000"]["observables"].values())
    assert failed["distances"]["130000"]["missed_contacts"] == 1
    assert failed["equal"] is False
