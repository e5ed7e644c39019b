"""`ringsim bench`: the accuracy-versus-cost study (--study accuracy) at its smoke size through the command line,
its JSON and table, the physics its errors must show, its refusal of bad values, the shipped configurations'
study sizes, and the effect table's stepping row. The whole file runs in well under a minute."""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp

from ringsim import Scene, cli
from ringsim.provenance import cpu_model
from ringsim.studies import effect_costs as bench
from ringsim.studies.accuracy import FreeFlight, restitution_errors
from ringsim.survey import cost
from ringsim.survey import plan as survey

ROOT = Path(__file__).resolve().parents[1]
SMOKE_YAML = ROOT / "config" / "smoke.yaml"
SCHEMA = ROOT / "config" / "schema.yaml"


def run_cli(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main(["bench", *args])
        except SystemExit as exc:  # argparse refusals
            rc = int(exc.code or 0)
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], str]:
    """The smoke-size study with the smoke survey's core-hours, run once through the command line (~5 s)."""
    path = tmp_path_factory.mktemp("bench") / "accuracy.json"
    rc, out, err = run_cli("--study", "accuracy", "--size", "smoke", "--survey", str(SMOKE_YAML), "--json", str(path))
    assert rc == 0, err
    return json.loads(path.read_text(encoding="utf-8")), out


def rows_of(results: dict[str, Any], knob: str) -> list[dict[str, Any]]:
    return [r for r in results["rows"] if r["knob"] == knob]


# --------------------------------------------------------------------------------------------------------------------
# The JSON and the table


def test_json_has_every_knob_value_and_column(study: tuple[dict[str, Any], str]) -> None:
    results, _ = study
    assert results["study"] == "accuracy" and results["size"] == "smoke" and results["mode"] == "paper"
    assert results["cpu"] == cpu_model()
    assert results["columns"] == list(bench.COLUMNS)
    assert [k["knob"] for k in results["knobs"]] == list(bench.KNOB_NAMES)
    for knob in bench.KNOBS:
        rows = rows_of(results, knob.name)
        assert [r["value"] for r in rows] == list(knob.values), knob.name
        assert sum(r["default"] for r in rows) == 1 and sum(r["most_accurate"] for r in rows) == 1, knob.name
        for row in rows:
            if "not_measured" in row:
                # only a scheme still being built into the core may be refused, and the row says why
                assert (knob.name, row["value"]) in {("stepping", "fast"), ("precision", "mixed")}, row
                assert row["not_measured"] and all(e is None for e in row["errors"].values())
                continue
            for column in bench.COLUMNS:
                head, _, sub = column.partition(".")
                assert head in row and (not sub or sub in row[head]), (knob.name, column)
            assert row["s_per_orbit"] > 0 and row["pair_evaluations_per_orbit"] > 0
            assert len(row["s_per_orbit_samples"]) == results["settings"]["repeats"] >= 3
    # The contact integrator: RK4 split at damped onsets (the most accurate), the catch-up (the default) and plain
    # RK4; the last two take no split, so they evaluate fewer contact pairs per orbit
    split, onset, plain = rows_of(results, "integrator")
    assert (split["value"], onset["value"], plain["value"]) == ("rk4_split", "rk4_onset", "rk4")
    assert split["most_accurate"] and onset["default"]
    assert plain["pair_evaluations_per_orbit"] <= split["pair_evaluations_per_orbit"]
    assert onset["pair_evaluations_per_orbit"] <= split["pair_evaluations_per_orbit"]
    # Every default row is the baseline itself: ratio exactly 1 and the same measured cost.
    defaults = [r for r in results["rows"] if r["default"]]
    assert len(defaults) == len(bench.KNOBS)
    assert {r["s_per_orbit"] for r in defaults} == {results["default_s_per_orbit"]}
    assert all(r["ratio"] == 1.0 for r in defaults)


def test_errors_are_finite_and_zero_only_where_that_is_the_definition(study: tuple[dict[str, Any], str]) -> None:
    results, _ = study
    skipped = {(n["what"], k) for n in results["not_measured"] for k in n["knobs"]}
    for knob in bench.KNOBS:
        for row in rows_of(results, knob.name):
            if "not_measured" in row:
                continue
            for measure, error in row["errors"].items():
                if measure not in knob.measures:
                    assert error is None, (knob.name, measure)
                    assert (measure, knob.name) in skipped, (measure, knob.name)  # and the JSON says why
                    continue
                assert isinstance(error, float) and math.isfinite(error) and error >= 0.0, (knob.name, measure)
                if row["most_accurate"] and measure in bench.RELATIVE_TO_REFERENCE:
                    assert error == 0.0  # measured against this very setting
                elif measure not in bench.RELATIVE_TO_REFERENCE:
                    assert error > 0.0  # against an exact answer: even the most accurate setting misses it
    assert any(n["what"] == "accretion outcome" for n in results["not_measured"])


def test_table_is_printed_with_the_cpu(study: tuple[dict[str, Any], str]) -> None:
    results, out = study
    assert results["cpu"] in out
    for head in ("s/orbit", "ratio", "pairs/orbit", "eps_n err", "eps_n chg", "|dE/E|/orb", "spin err", "c_tot dev"):
        assert head in out
    for knob in bench.KNOBS:
        assert knob.label in out
    assert "rk4_split" in out
    assert "not measured" in out and "accretion outcome" in out
    assert "estimated core-hours" in out


def test_survey_core_hours_rescale_the_planner_model(study: tuple[dict[str, Any], str]) -> None:
    """core-hours(mode) = Σ model_seconds(run) × measured s/orbit / model_seconds(standard scene, 1 orbit) / 3600."""
    results, _ = study
    est = results["survey_estimate"]
    plan = survey.load(SMOKE_YAML, SCHEMA)
    reference = Scene.standard(a_km=results["a_km"], stepping="paper")
    assert est["runs"] == len(plan.runs)
    assert est["model_core_hours"] == pytest.approx(sum(r.estimate()["seconds"] for r in plan.runs.values()) / 3600)
    assert est["model_s_per_orbit_reference"] == pytest.approx(cost.model_seconds(reference, 1.0))
    measured = est["measured_s_per_orbit"]
    assert measured["paper"] == results["default_s_per_orbit"]
    (fast,) = [r for r in rows_of(results, "stepping") if r["value"] == "fast"]
    if "not_measured" in fast:
        assert "fast" not in measured
    else:
        assert measured["fast"] == fast["s_per_orbit"]
    for mode, hours in est["core_hours"].items():
        assert hours == pytest.approx(
            plan.model_seconds() * measured[mode] / cost.model_seconds(reference, 1.0) / 3600.0, rel=1e-12
        )


# --------------------------------------------------------------------------------------------------------------------
# Physics the errors must show


def test_eps_error_falls_as_the_springs_stiffen(study: tuple[dict[str, Any], str]) -> None:
    """The realised ε_n of a Hill-frame impact departs from the law's value by the tidal and Coriolis impulse over
    the contact, ∝ its duration π/ω0: from ω0/Ω = 100 to 3200 the error must fall at every step, by more than 10
    in all (measured ~40, i.e. ∝ (ω0/Ω)^-1 down to the RK4 floor)."""
    results, _ = study
    errors = [r["errors"]["eps_n"] for r in rows_of(results, "omega0_over_omega")]
    assert all(a > b for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[0] > 10.0 * errors[-1], errors


def test_eps_change_is_the_contact_integrations_own_error(study: tuple[dict[str, Any], str]) -> None:
    """Against the most accurate value's ε_n over the same impacts, the Hill-frame effect cancels and the integration
    error shows. From 25 steps per impact on it falls at least as the square of the step (at least 4 times per
    doubling; 3 allows for where the touch falls in a step: measured 4.3 and 5.2); at 10 steps, the fewest a scene
    takes, it stays below half the soft-sphere model's own departure from the law at the default (measured 3.5e-4
    against 1.2e-3). The catch-up gives the split's ε_n (measured 2e-9 apart), plain RK4 does not (8.8e-5)."""
    results, _ = study
    change = {r["value"]: r["errors"]["eps_n_change"] for r in rows_of(results, "steps_per_impact")}
    assert change[200.0] == 0.0
    assert change[25.0] > 3.0 * change[50.0] > 9.0 * change[100.0] > 0.0, change
    (default,) = [r for r in rows_of(results, "steps_per_impact") if r["default"]]
    assert change[10.0] < 0.5 * default["errors"]["eps_n"], (change, default["errors"])
    split, onset, plain = (r["errors"]["eps_n_change"] for r in rows_of(results, "integrator"))
    assert split == 0.0 and onset < 0.01 * plain, (onset, plain)


def test_eps_error_of_the_hill_frame_is_physics_not_rk4() -> None:
    """The same impacts in free space (frame "inertial", no tidal or Coriolis terms) leave only the RK4 and onset
    error, ~1e-4 at 50 steps per impact (measured 3e-5), far below the Hill frame's error at ω0/Ω = 100."""
    soft = Scene.standard(stepping="paper").with_values({"impacts.omega0_over_omega": 100.0})
    hill = restitution_errors(soft, (2e-4, 1e-3, 5e-3))["max_error"]
    free = restitution_errors(soft.with_values({"frame": "inertial"}), (2e-4, 1e-3, 5e-3))["max_error"]
    assert free < 1e-4 < 3e-3 < hill, (free, hill)


def test_energy_error_grows_with_dt_and_the_constant_force(study: tuple[dict[str, Any], str]) -> None:
    """Appendix A: the energy error of the contact-free cluster grows with ΔT (∝ ΔT² for the linear expansion), and
    the constant force's is far larger than the linear one's at the same ΔT (measured ~1000 times)."""
    results, _ = study
    by_dt = [r["errors"]["energy"] for r in rows_of(results, "dt_orbits")]
    assert all(a < b for a, b in zip(by_dt, by_dt[1:], strict=False)), by_dt
    constant, linear = (r["errors"]["energy"] for r in rows_of(results, "expansion"))
    assert constant > 100.0 * linear


def test_free_flight_is_hills_equations() -> None:
    """The exact free flight that locates touch and separation matches an accurate integration of Hill's equations
    (forward and backward in time)."""
    omega = 1.3e-4
    flight = FreeFlight(omega, True)
    r, v = np.array([1.5, -0.3, 0.2]), np.array([1e-3, 2e-4, -5e-4])

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        x, _, z, vx, vy, vz = y
        return [vx, vy, vz, 2 * omega * vy + 3 * omega**2 * x, -2 * omega * vx, -(omega**2) * z]

    for s in (500.0, -800.0, 20_000.0):
        sol = solve_ivp(rhs, (0.0, s), np.r_[r, v], rtol=1e-12, atol=1e-15)
        pos, vel = flight.at(r, v, s)
        np.testing.assert_allclose(pos, sol.y[:3, -1], rtol=0, atol=1e-10)
        np.testing.assert_allclose(vel, sol.y[3:, -1], rtol=0, atol=1e-14)


# --------------------------------------------------------------------------------------------------------------------
# Refusals, configurations, the effect table


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--study", "accuracy", "--knobs", "omega0,bogus"], "unknown knob 'omega0'"),
        (["--study", "accuracy", "--orbits", "-1"], "orbits = -1.0 is not allowed"),
        (["--study", "accuracy", "--repeats", "0"], "repeats = 0 is not allowed"),
        (["--study", "accuracy", "--speeds", "fast"], "--speeds 'fast' is not allowed"),
        (["--study", "accuracy", "--speeds", "1e-3,-2e-3"], "speeds = (0.001, -0.002) is not allowed"),
        (["--study", "accuracy", "--aggregate-orbits", "0"], "aggregate_orbits = 0.0 is not allowed"),
        (["--study", "accuracy", "--schema", "x.yaml"], "--schema needs --survey"),
        (["--study", "accuracy", "--survey", "no/such.yaml"], "cannot read the survey configuration"),
        (["--knobs", "stepping"], "--knobs belong to --study accuracy"),
        (["--study", "nonsense"], "invalid choice: 'nonsense'"),
        (["--study", "accuracy", "--size", "huge"], "invalid choice: 'huge'"),
    ],
)
def test_bad_values_are_refused_with_a_clear_message(args: list[str], message: str) -> None:
    rc, out, err = run_cli(*args)
    assert rc == 2, (out, err)
    assert message in err, err
    assert "Traceback" not in err and out == ""  # refused before any work


@pytest.mark.parametrize(("name", "size"), [("config.yaml", "quick"), ("paper.yaml", "full"), ("smoke.yaml", "smoke")])
def test_shipped_configurations_run_the_named_study_size(name: str, size: str) -> None:
    """Each survey's bench.accuracy settings are those of its size in ringsim.studies.effect_costs.SIZES, and the
    schema's defaults
    are the quick size's, so a size means the same numbers on the command line and in the workflow."""
    config = yaml.safe_load((ROOT / "config" / name).read_text(encoding="utf-8"))["bench"]["accuracy"]
    expected = bench.SIZES[size]
    assert config["size"] == size
    for key in ("orbits", "repeats", "samples", "energy_orbits", "aggregate_orbits"):
        assert config[key] == getattr(expected, key), (name, key)
    assert tuple(config["speeds"]) == expected.speeds
    schema = yaml.safe_load(SCHEMA.read_text(encoding="utf-8"))["properties"]["bench"]["properties"]["accuracy"]
    defaults = {key: sub["default"] for key, sub in schema["properties"].items()}
    quick = bench.SIZES["quick"]
    assert defaults == {
        "size": "quick",
        "orbits": quick.orbits,
        "repeats": quick.repeats,
        "samples": quick.samples,
        "speeds": list(quick.speeds),
        "energy_orbits": quick.energy_orbits,
        "aggregate_orbits": quick.aggregate_orbits,
    }


def test_effect_table_has_the_stepping_row() -> None:
    results = bench.effect_costs(orbits=0.002, repeats=1)
    row = results["variants"]["stepping fast instead of paper"]
    assert row["relative_to"] == "standard"
    assert "error" in row or (row["s_per_orbit"] > 0 and row["ratio"] > 0)
    assert "stepping fast instead of paper" in bench.format_table(results)


def test_speed_study_warms_the_aggregating_scene_until_it_aggregates() -> None:
    """The speed study's 145 000 km state: fast mode for at least the minimum, then orbit by orbit until an orbit
    finds the asked busy fraction or the maximum has passed (thresholds that always and never hold, on a small
    layer); a maximum below the minimum is refused before any work."""
    from ringsim.studies.speed import SpeedSettings, prepared_aggregated

    scene = Scene.standard(n_particles=60, gravity={"r_grav": 12.0})
    state, done, fraction = prepared_aggregated(scene, 0.004, 0.01, busy=0.0)
    assert done == 0.004 and 0.0 <= fraction <= 1.0 and state[0].shape == (60, 3)
    _, done, fraction = prepared_aggregated(scene, 0.004, 0.01, busy=1.01)
    assert done == pytest.approx(0.01) and fraction < 1.01
    with pytest.raises(ValueError, match="'max_warm_orbits_145' = 5.0 is not allowed"):
        SpeedSettings(max_warm_orbits_145=5.0).validate()


def test_speed_study_times_the_gravity_sums_alone_once_per_refresh() -> None:
    """The speed study's floor: gravity refreshes per orbit are one per ΔT (1000 at the paper's ΔT = 0.001
    orbit, 200 at 0.005), and timing the sums alone leaves the given state as it was."""
    from ringsim.simulation import Simulation
    from ringsim.studies.speed import gravity_alone, refreshes_per_orbit

    assert refreshes_per_orbit(Scene.standard()) == pytest.approx(1000.0)
    assert refreshes_per_orbit(Scene.standard().with_values({"gravity.dt_orbits": 0.005})) == pytest.approx(200.0)
    scene = Scene.standard().with_values({"n_particles": 60, "gravity.r_grav": 12.0})
    sim = Simulation(scene)
    sim.advance(5)
    state = (sim.positions.copy(), sim.velocities.copy(), sim.spins.copy())
    kept = tuple(a.copy() for a in state)
    timed = gravity_alone(scene, state, batches=3)
    assert 0.0 < timed["thread_seconds"] < 0.01 and 0.0 < timed["wall_seconds"] < 0.01
    # the pairs one refresh examines: every pair within R_grav, and no more than all the pairs
    sim = Simulation(scene)
    sim.set_state(*state)
    separations = np.linalg.norm(state[0][:, None, :] - state[0][None, :, :], axis=-1)
    assert np.count_nonzero(np.triu(separations < 12.0, 1)) <= timed["pairs"] <= 60 * 59 // 2
    for a, b in zip(state, kept, strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="batches must be >= 1"):
        sim.time_gravity(batches=0)
