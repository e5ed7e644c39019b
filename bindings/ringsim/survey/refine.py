"""Distances refined where the accretion outcome changes: Table 2's transitions at the paper's 1000 km for a
fraction of a fixed grid's runs.

A configuration asks for ``a_km: {coarse: <grid>, resolution: 1000}``. The coarse grid runs first; then, round by
round, every bracket of two neighbouring distances already run that is wider than the resolution and across which
the outcome changes gets its midpoint (on the resolution grid anchored at the first coarse distance), until every
such bracket is at the resolution. Two outcomes decide Table 2
(:func:`ringsim.diagnostics.analysis.accretion_distances`):
whether *some* seed accretes ("accretion begins": the smallest distance where one does) and whether *every* seed
accretes ("continuous accretion": from where every seed does at every larger distance). A bracket is refined where
either changes.

Monotonicity is not assumed. A chaotic layer can give a distance with an accreting seed inside one where none
does, or a failing seed beyond the first all-accreting distance; every bracket where either outcome changes is
refined, not only the first, so each change seen on the grid is located at the resolution. A change that starts
and ends between two neighbouring distances run with the same outcomes (coarse, or refined) is not seen, as on any
grid of that spacing: on real runs at the quick survey's fidelity a distance with 9 of 10 seeds between two where all
10 accrete put the fixed grid's continuous accretion 2000 km beyond the refinement's (docs/table2.md). On outcomes
that change once each (monotone in the distance), begins and continuous equal those of the fixed grid at the
resolution over the coarse range, from the seeds both ran. Each round halves every refined
bracket, so the rounds are at most ceil(log2(widest coarse gap / resolution)), known before any run: the workflow
has one checkpoint rule per round (workflow/rules/refine.smk).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

Outcomes = Mapping[int, tuple[int, int]]  # a_km -> (seeds that accrete, seeds run)


@dataclass(frozen=True)
class Refinement:
    """A coarse grid (km, increasing) and the bracket width (km) at which refinement stops."""

    coarse: tuple[int, ...]
    resolution: int

    def __post_init__(self) -> None:
        if len(self.coarse) < 2 or any(b <= a for a, b in zip(self.coarse, self.coarse[1:], strict=False)):
            raise ValueError(f"coarse = {list(self.coarse)}: needs at least two increasing distances")
        if self.resolution < 1:
            raise ValueError(f"resolution = {self.resolution}: must be at least 1 km")
        off = [a for a in self.coarse if (a - self.coarse[0]) % self.resolution]
        if off:
            raise ValueError(
                f"coarse = {list(self.coarse)}: {off} not on the {self.resolution} km grid from {self.coarse[0]} km "
                "(every coarse distance must be the first plus a multiple of the resolution)"
            )

    @property
    def rounds(self) -> int:
        """Refinement rounds after the coarse pass: enough to bring the widest coarse gap to the resolution."""
        widest = max(b - a for a, b in zip(self.coarse, self.coarse[1:], strict=False))
        return max(0, math.ceil(math.log2(widest / self.resolution))) if widest > self.resolution else 0

    def fixed_grid(self) -> list[int]:
        """The fixed grid at the resolution over the coarse range."""
        return list(range(self.coarse[0], self.coarse[-1] + 1, self.resolution))

    def midpoint(self, lo: int, hi: int) -> int:
        """The grid distance nearest the middle of (lo, hi), the lower on a tie; strictly inside for hi - lo >
        resolution."""
        steps = (hi - lo) // self.resolution
        return lo + (steps // 2) * self.resolution


def some_and_every(accreting: int, seeds: int) -> tuple[bool, bool]:
    """The two outcomes of a distance that Table 2 reads: some seed accretes, every seed accretes."""
    return accreting > 0, seeds > 0 and accreting == seeds


def brackets(outcomes: Outcomes, refinement: Refinement) -> list[tuple[int, int]]:
    """Neighbouring distances run, wider than the resolution, across which either outcome changes."""
    a = sorted(outcomes)
    out = []
    for lo, hi in zip(a, a[1:], strict=False):
        if hi - lo > refinement.resolution and some_and_every(*outcomes[lo]) != some_and_every(*outcomes[hi]):
            out.append((lo, hi))
    return out


def next_distances(outcomes: Outcomes, refinement: Refinement) -> list[int]:
    """The distances the next round adds: the midpoint of every bracket to refine (none when the refinement is
    done)."""
    return [refinement.midpoint(lo, hi) for lo, hi in brackets(outcomes, refinement)]


def plan_rounds(refinement: Refinement, outcome: Callable[[int], tuple[int, int]]) -> list[list[int]]:
    """The distances of every round, the coarse grid first, when distance a gives outcome(a) = (accreting, seeds):
    what the workflow runs, without simulations (tests, run-count estimates)."""
    seen: dict[int, tuple[int, int]] = {a: outcome(a) for a in refinement.coarse}
    rounds = [list(refinement.coarse)]
    for _ in range(refinement.rounds):
        added = next_distances(seen, refinement)
        rounds.append(added)
        seen.update({a: outcome(a) for a in added})
    return rounds


def transition_model(begins: float, continuous: float, seeds: int) -> Callable[[int], tuple[int, int]]:
    """Outcomes with one change each: no seed accretes inside `begins`, every seed from `continuous` on, and in
    between a count rising linearly from 1 to seeds - 1 (a Table 2 row's published distances as a model of what
    a refinement meets)."""

    def outcome(a_km: int) -> tuple[int, int]:
        if a_km < begins:
            return 0, seeds
        if a_km >= continuous:
            return seeds, seeds
        frac = (a_km - begins) / max(continuous - begins, 1.0)
        return min(seeds - 1, max(1, 1 + round(frac * (seeds - 2)))), seeds

    return outcome


def run_counts(
    refinement: Refinement, fixed: Sequence[int], begins: float, continuous: float, seeds: int
) -> dict[str, float]:
    """Runs of the adaptive plan on :func:`transition_model` outcomes against those of a fixed grid."""
    distances = sorted(
        {a for round_ in plan_rounds(refinement, transition_model(begins, continuous, seeds)) for a in round_}
    )
    adaptive = len(distances) * seeds
    return {
        "fixed_distances": len(fixed),
        "fixed_runs": len(fixed) * seeds,
        "adaptive_distances": len(distances),
        "adaptive_runs": adaptive,
        "ratio": len(fixed) * seeds / adaptive,
    }


def row_plans(
    refined: Any, fixed: Any, reference: Sequence[Mapping[str, str]], measured: Any = None
) -> list[dict[str, Any]]:
    """For each refined value of survey `refined` that the paper's Table 2 has (`reference`: rows of
    reports/reference/table2.csv), the runs of its adaptive plan on :func:`transition_model` outcomes at the paper's
    distances against those of the same value's fixed grid in survey `fixed` (config/paper.yaml), and, given
    `measured` (an onset table of the standard row, ringsim.diagnostics.onsets), core-hours: its mean core-seconds
    per run
    scaled to the row by the planner's cost model (N, ω0/Ω, ΔT, orbits; ringsim.survey.cost.model_seconds). A row with
    the scene of an earlier one (the standard case in each experiment) names it in "shares_runs_of": it costs
    nothing more."""
    from ringsim.survey.cost import model_seconds

    standard = refined.point_run("standard", "all", 130_000, 1)
    per_run = None
    if measured is not None and measured.runs:
        per_run = sum(r["wall_seconds"] for r in measured.runs) / len(measured.runs)
    rows = []
    seen: dict[str, str] = {}  # template prefix -> the row that runs it
    for exp in refined.experiments.values():
        for value in exp.refined():
            key = ("restitution", "bridges") if exp.name == "standard" else (exp.name, value.label)
            paper = next((r for r in reference if (r["experiment"], r["value"]) == key), None)
            if paper is None or value.refine is None:
                continue
            fixed_exp = fixed.experiments.get(exp.name)
            fixed_value = fixed_exp.value(value.label) if fixed_exp is not None else None
            grid = list(fixed_value.a_km) if fixed_value is not None else value.refine.fixed_grid()
            counts = run_counts(value.refine, grid, float(paper["begins_km"]), float(paper["continuous_km"]), exp.seeds)
            run = refined.point_run(exp.name, value.label, value.a_km[0], 1)
            scale = model_seconds(run.scene, run.settings.orbits) / model_seconds(
                standard.scene, standard.settings.orbits
            )
            name = exp.name if value.label == "all" else f"{exp.name} {value.label}"
            prefix = refined.template_of[(exp.name, value.label)]
            shared = seen.setdefault(prefix, name) != name
            row: dict[str, Any] = {
                "row": name,
                "shares_runs_of": seen[prefix] if shared else "",
                "begins_km": float(paper["begins_km"]),
                "continuous_km": float(paper["continuous_km"]),
                **counts,
                "cost_scale": scale,
            }
            if per_run is not None:
                row["core_hours"] = counts["adaptive_runs"] * per_run * scale / 3600.0
            rows.append(row)
    return rows
