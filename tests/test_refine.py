"""The distance refinement's planner (ringsim.survey.refine) on synthetic outcomes, no simulations: monotone transitions
give the fixed grid's accretion distances from a fraction of its runs; non-monotone ones have every bracket where
an outcome changes refined; the plan's rounds are bounded before any run; bad grids are refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ringsim.diagnostics.analysis import accretion_distances
from ringsim.survey.refine import Refinement, brackets, next_distances, plan_rounds, run_counts, transition_model

SEEDS = 20
STANDARD = Refinement(tuple(range(120_000, 160_001, 8000)), 1000)


def fixed_grid_distances(refinement: Refinement, outcome) -> tuple[float, float]:
    """Begins and continuous from every distance of the fixed grid at the resolution."""
    grid = refinement.fixed_grid()
    return accretion_distances(grid, _accreted(grid, outcome))


def adaptive_distances(refinement: Refinement, outcome) -> tuple[tuple[float, float], list[int]]:
    rounds = plan_rounds(refinement, outcome)
    ran = sorted({a for r in rounds for a in r})
    return accretion_distances(ran, _accreted(ran, outcome)), ran


def _accreted(distances, outcome) -> np.ndarray:
    """(A, SEEDS) of 1/0: the first k seeds accrete."""
    rows = []
    for a in distances:
        k, n = outcome(a)
        rows.append([1.0] * k + [0.0] * (n - k))
    return np.array(rows)


@pytest.mark.parametrize(
    ("begins", "continuous"),
    [(137_000, 146_000), (120_000, 121_000), (127_000, 140_000), (136_500, 159_000), (152_000, 152_000)],
)
def test_monotone_transitions_give_the_fixed_grids_distances(begins: int, continuous: int) -> None:
    outcome = transition_model(begins, continuous, SEEDS)
    expected = fixed_grid_distances(STANDARD, outcome)
    (got, ran) = adaptive_distances(STANDARD, outcome)
    assert got == expected
    assert len(ran) < len(STANDARD.fixed_grid())
    assert all((a - 120_000) % 1000 == 0 and 120_000 <= a <= 160_000 for a in ran)


def test_random_monotone_transitions_over_many_draws() -> None:
    """Any monotone seed count (random steps, random transition widths) gives the fixed grid's answer."""
    rng = np.random.default_rng(5)
    refinement = Refinement((100_000, 116_000, 132_000, 148_000, 164_000), 1000)
    for _ in range(200):
        grid = refinement.fixed_grid()
        start, width = rng.integers(0, len(grid)), rng.integers(0, 15)
        counts = np.clip(np.cumsum(rng.integers(0, 4, len(grid)) * (np.arange(len(grid)) >= start)), 0, SEEDS)
        counts[min(len(grid) - 1, start + width) :] = SEEDS
        table = dict(zip(grid, counts.tolist(), strict=True))

        def outcome(a: int, table: dict[int, int] = table) -> tuple[int, int]:
            return table[a], SEEDS

        assert adaptive_distances(refinement, outcome)[0] == fixed_grid_distances(refinement, outcome)


def test_every_bracket_where_an_outcome_changes_is_refined() -> None:
    """A non-monotone layer: an accreting seed at 128-130 000 km inside a region where none accretes, and failing
    seeds at 150-153 000 km beyond the first distance where every seed accretes (each seen at a coarse distance).
    Every change of "some seed accretes" and of "every seed accretes" is located at the resolution, so the earliest
    accretion and the late failures are both found, as the fixed grid finds them."""

    def outcome(a: int) -> tuple[int, int]:
        if 128_000 <= a <= 130_000:
            return 1, SEEDS
        if a < 138_000:
            return 0, SEEDS
        if a < 146_000 or 150_000 <= a <= 153_000:
            return 10, SEEDS
        return SEEDS, SEEDS

    (got, ran) = adaptive_distances(STANDARD, outcome)
    assert got == fixed_grid_distances(STANDARD, outcome) == (128_000.0, 154_000.0)
    seen = {a: outcome(a) for a in ran}
    assert brackets(seen, STANDARD) == []  # every change bracketed to 1000 km
    assert {127_000, 128_000, 137_000, 138_000, 153_000, 154_000} <= set(ran)


def test_a_change_between_two_coarse_distances_with_equal_outcomes_is_not_seen() -> None:
    """The limit said in ringsim.survey.refine: an excursion that starts and ends between two neighbouring coarse
    distances is invisible to the plan (as to any grid of that spacing); the fixed grid at the resolution sees it."""

    def outcome(a: int) -> tuple[int, int]:
        if 130_000 <= a <= 132_000:  # between the coarse 128 000 and 136 000, both without accretion
            return 1, SEEDS
        return (0, SEEDS) if a < 144_000 else (SEEDS, SEEDS)

    (got, _) = adaptive_distances(STANDARD, outcome)
    assert got == (144_000.0, 144_000.0)
    assert fixed_grid_distances(STANDARD, outcome)[0] == 130_000.0


def test_rounds_are_bounded_by_the_widest_coarse_gap() -> None:
    assert STANDARD.rounds == 3  # 8000 -> 4000 -> 2000 -> 1000
    assert Refinement((120_000, 130_000, 150_000), 1000).rounds == 5  # the 20 000 km gap
    assert Refinement((120_000, 121_000), 1000).rounds == 0
    for outcome in (transition_model(137_000, 146_000, SEEDS), transition_model(121_000, 159_000, SEEDS)):
        rounds = plan_rounds(STANDARD, outcome)
        assert len(rounds) == STANDARD.rounds + 1
        seen = {a: outcome(a) for r in rounds for a in r}
        assert next_distances(seen, STANDARD) == []  # done within the bound


def test_midpoints_lie_on_the_resolution_grid_inside_the_bracket() -> None:
    r = Refinement((120_000, 128_000), 1000)
    assert r.midpoint(120_000, 128_000) == 124_000
    assert r.midpoint(124_000, 127_000) == 125_000  # 125 500 -> the lower grid distance
    assert r.midpoint(126_000, 128_000) == 127_000


@pytest.mark.parametrize(
    ("coarse", "resolution", "message"),
    [
        ((120_000,), 1000, "at least two increasing distances"),
        ((130_000, 120_000), 1000, "at least two increasing distances"),
        ((120_000, 128_500), 1000, "not on the 1000 km grid from 120000 km"),
        ((120_000, 128_000), 0, "resolution = 0"),
    ],
)
def test_bad_grids_are_refused(coarse: tuple[int, ...], resolution: int, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        Refinement(coarse, resolution)


def test_run_counts_of_the_standard_row() -> None:
    """The paper's standard row (137 000 / 146 000 km) against the paper survey's fixed grid, 120-150 000 km every
    1000 km: 6 coarse distances and 3 per bracket, 12 in all, instead of 31."""
    counts = run_counts(STANDARD, list(range(120_000, 150_001, 1000)), 137_000, 146_000, SEEDS)
    assert counts["fixed_runs"] == 31 * SEEDS
    assert counts["adaptive_distances"] == 12 and counts["adaptive_runs"] == 240
    assert math.isclose(counts["ratio"], 620 / 240)


def test_row_plans_of_config_table2() -> None:
    """`ringsim refine-plan`'s table: every Table 2 row of config/table2.yaml against config/paper.yaml's fixed
    grids, on the paper's distances; rows whose scene is the standard case's share its runs."""
    import csv
    from pathlib import Path

    from ringsim.survey import plan as survey
    from ringsim.survey.refine import row_plans

    root = Path(__file__).resolve().parents[1]
    schema = root / "config" / "schema.yaml"
    refined = survey.load(root / "config" / "table2.yaml", schema)
    fixed = survey.load(root / "config" / "paper.yaml", schema)
    with open(root / "reports" / "reference" / "table2.csv", encoding="utf-8", newline="") as f:
        reference = list(csv.DictReader(f))
    rows = {r["row"]: r for r in row_plans(refined, fixed, reference)}
    assert len(rows) == len(reference) + 1  # the standard row and every row of the paper's Table 2
    assert rows["standard"]["fixed_runs"] == 620 and rows["standard"]["adaptive_runs"] == 240
    assert rows["sizes power_law"]["fixed_runs"] == 36 * SEEDS  # 115 000-150 000 km in config/paper.yaml
    shared = {name for name, r in rows.items() if r["shares_runs_of"] == "standard"}
    assert shared == {"restitution bridges", "friction 0", "optical_depth 0.25"}
    # The dense and sparse rows run the paper's boxes (N = 100 at tau = 0.05 for 1000 orbits, N = 2500 at 0.75): their
    # cost against the standard run's, from the cost model's terms per RK4 step (the same steps at every tau)
    from ringsim import Scene
    from ringsim.survey import cost

    refresh = Scene.standard().derived["steps_per_gravity"]

    def per_step(n: int) -> float:
        pairs = n * (n - 1) / 2 * cost.SECONDS_PER_GRAVITY_PAIR / refresh
        return cost.SECONDS_PER_STEP + n * cost.SECONDS_PER_PARTICLE_STEP + pairs

    assert rows["optical_depth 0.05"]["cost_scale"] == pytest.approx(1000 / 50 * per_step(100) / per_step(500))
    assert rows["optical_depth 0.75"]["cost_scale"] == pytest.approx(per_step(2500) / per_step(500))


def test_fixed_grid_cost_estimate_from_measured_runs() -> None:
    """Each fixed distance costs its seeds at the nearest measured distance's mean: 130 000 km (two 50-orbit runs of
    40 and 60 s) and 150 000 km (one run stopped at 12.5 orbits after 50 s: 200 s extrapolated to 50 orbits, or a
    measured full-length accreting run's 900 s); a grid of 125, 130, 140, 145 and 150 000 km with 20 seeds."""
    from ringsim.diagnostics.onsets import fixed_grid_core_hours

    runs = [
        {"a_km": 130_000, "wall_seconds": 40.0, "orbits": 50.0, "stopped_early": 0},
        {"a_km": 130_000, "wall_seconds": 60.0, "orbits": 50.0, "stopped_early": 0},
        {"a_km": 150_000, "wall_seconds": 50.0, "orbits": 12.5, "stopped_early": 1},
    ]
    grid = [125_000, 130_000, 140_000, 145_000, 150_000]  # 140 000: equidistant, the nearer lower one
    assert fixed_grid_core_hours(runs, grid, 20, 50.0) == pytest.approx(20 * (50 * 3 + 200 * 2) / 3600, rel=1e-12)
    with_full = fixed_grid_core_hours(runs, grid, 20, 50.0, accreting_run_seconds=900.0)
    assert with_full == pytest.approx(20 * (50 * 3 + 900 * 2) / 3600, rel=1e-12)


def test_onset_tables_round_trip_and_refuse_damage(tmp_path) -> None:
    """An onset table read back equals what was written (inf kept); a damaged one is refused naming the file and
    the row; `ringsim onsets` prints the distances and the fraction per distance."""
    import subprocess
    import sys

    from ringsim.diagnostics import onsets

    runs = [
        {"experiment": "standard", "value": "all", "a_km": a, "seed": s, "accreted": int(a >= 140_000),
         "T_acc": 12.5 if a >= 140_000 else math.inf, "N_acc": 30.0 if a >= 140_000 else math.inf,
         "orbits": 14.0 if a >= 140_000 else 50.0, "stopped_early": int(a >= 140_000), "wall_seconds": 40.0}
        for a in (130_000, 140_000) for s in (1, 2)
    ]  # fmt: skip
    path = tmp_path / "standard.csv"
    onsets.write_csv(onsets.OnsetTable(runs, {"survey": "test", "status": "complete"}), path)
    back = onsets.read_csv(path)
    assert back.runs == runs and back.provenance == {"survey": "test", "status": "complete"}
    assert back.core_hours == pytest.approx(160 / 3600)
    d = onsets.distances(back.runs, 200, 0.68, 1)
    assert (d["begins"], d["continuous"]) == (140_000.0, 140_000.0)
    assert [f["fraction"] for f in onsets.fractions(back.runs, 0.68)] == [0.0, 1.0]
    out = subprocess.run(
        [sys.executable, "-m", "ringsim", "onsets", str(path)], capture_output=True, text=True, check=False
    )
    assert out.returncode == 0 and "begins       140,000 km" in out.stdout and "  140000     2       2" in out.stdout
    damaged = tmp_path / "damaged.csv"
    damaged.write_text(path.read_text(encoding="utf-8").replace(",12.5,", ",soon,", 1), encoding="utf-8")
    with pytest.raises(ValueError, match=r"damaged.csv: data row 3 is not a valid onset row"):
        onsets.read_csv(damaged)
    bad = subprocess.run(
        [sys.executable, "-m", "ringsim", "onsets", str(damaged)], capture_output=True, text=True, check=False
    )
    assert bad.returncode == 2 and "damaged.csv: data row 3" in bad.stderr and "Traceback" not in bad.stderr
