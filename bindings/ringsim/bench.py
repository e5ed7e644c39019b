"""What each effect costs: the standard scene timed with one effect switched at a time.

Timings are medians of repeated runs in one process, reported with their ratio to the reference
variant of the same run, so a shared or throttled machine shifts all numbers alike.
"""

from __future__ import annotations

import dataclasses
import statistics
import time
from typing import Any

from .provenance import cpu_model
from .scene import Friction, Gravity, Impacts, Scene, Sizes
from .simulation import Simulation


def variants(a_km: float) -> dict[str, Scene]:
    """Pairs that differ in one effect; 'standard' is the paper's standard case (gravity on, Bridges law)."""
    base = Scene.standard(a_km=a_km)
    no_gravity = dataclasses.replace(base, gravity=Gravity(enabled=False))
    return {
        "standard": base,
        "gravity off": no_gravity,
        "gravity constant expansion": dataclasses.replace(base, gravity=Gravity(expansion="constant")),
        "friction on, k_f = 0": dataclasses.replace(base, friction=Friction(enabled=True, k_f=0.0)),
        "friction on, k_f = 0.1": dataclasses.replace(base, friction=Friction(enabled=True, k_f=0.1)),
        "constant eps_n = 0.5": dataclasses.replace(base, impacts=Impacts(restitution="constant", eps_n=0.5)),
        "gravity off, friction on k_f = 0": dataclasses.replace(no_gravity, friction=Friction(enabled=True)),
        "gravity off, size distribution q = 3": dataclasses.replace(
            no_gravity, sizes=Sizes(law="power_law", r_min=0.5, r_max=5.0, q=3.0)
        ),
    }


def time_run(scene: Scene, orbits: float) -> dict[str, float]:
    sim = Simulation(scene)
    start = time.perf_counter()
    sim.run(orbits)
    wall = time.perf_counter() - start
    c = sim.counters
    return {
        "s_per_orbit": wall / orbits,
        "impacts": c["impacts"],
        "contact_pairs": c["contact_pair_evaluations"],
        "gravity_pairs": c["gravity_pair_evaluations"],
    }


def effect_costs(a_km: float = 130_000.0, orbits: float = 0.2, repeats: int = 3) -> dict[str, Any]:
    """Median seconds per orbit of each variant (paper mode), interleaved over repeats."""
    scenes = variants(a_km)
    samples: dict[str, list[dict[str, float]]] = {name: [] for name in scenes}
    for _ in range(repeats):
        for name, scene in scenes.items():
            samples[name].append(time_run(scene, orbits))
    rows = {
        name: {**runs[0], "s_per_orbit": statistics.median(r["s_per_orbit"] for r in runs)}
        for name, runs in samples.items()
    }
    reference = {name: ("gravity off" if name.startswith("gravity off,") else "standard") for name in rows}
    for name, row in rows.items():
        row["ratio"] = row["s_per_orbit"] / rows[reference[name]]["s_per_orbit"]
        row["relative_to"] = reference[name]
    return {
        "cpu": cpu_model(),
        "a_km": a_km,
        "orbits_per_run": orbits,
        "repeats": repeats,
        "mode": "paper",
        "variants": rows,
    }


def format_table(results: dict[str, Any]) -> str:
    lines = [
        f"effect costs, paper mode, a = {results['a_km']:g} km, median of {results['repeats']} runs of "
        f"{results['orbits_per_run']:g} orbits, CPU: {results['cpu']}",
        f"{'variant':40s} {'s/orbit':>9s} {'ratio':>7s}  relative to",
    ]
    for name, row in results["variants"].items():
        lines.append(f"{name:40s} {row['s_per_orbit']:9.3f} {row['ratio']:7.3f}  {row['relative_to']}")
    return "\n".join(lines)
