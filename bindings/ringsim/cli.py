"""Command line: ``ringsim simulate`` runs one scene and prints its derived quantities and cost;
``ringsim bench`` measures what each effect costs."""

from __future__ import annotations

import argparse
import dataclasses
import json
import platform
import sys
from collections.abc import Sequence
from typing import Any

from .scene import Scene


def cpu_model() -> str:
    """The CPU's model name (Linux), else what the platform module knows."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def parse_value(text: str) -> Any:
    """A --set value: JSON where it parses (numbers, true/false, null), else the plain string."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def apply_overrides(scene: Scene, assignments: Sequence[str]) -> Scene:
    """Applies ``key=value`` overrides, dotted for groups (``friction.k_f=0.1``); unknown keys: ValueError."""
    for assignment in assignments:
        key, sep, text = assignment.partition("=")
        if not sep:
            raise ValueError(f"--set {assignment!r} is not allowed: must be key=value, e.g. a_km=140000")
        *path, leaf = key.strip().split(".")
        target: Any = scene
        for part in path:
            if not dataclasses.is_dataclass(target) or part not in {f.name for f in dataclasses.fields(target)}:
                raise ValueError(f"unknown scene parameter {key!r}")
            target = getattr(target, part)
        if not dataclasses.is_dataclass(target) or leaf not in {f.name for f in dataclasses.fields(target)}:
            raise ValueError(f"unknown scene parameter {key!r}")
        if dataclasses.is_dataclass(getattr(target, leaf)):
            raise ValueError(f"scene parameter {key!r} is a group: set one of its fields, e.g. {key}.<field>=...")
        setattr(target, leaf, parse_value(text))  # types are checked when the scene reaches the core
    return scene


def simulate(args: argparse.Namespace) -> int:
    from .simulation import Simulation

    scene = apply_overrides(Scene.standard(), args.set)
    derived = scene.derived  # validates before any work
    print(
        f"ringsim simulate: a = {scene.a_km:g} km, N = {scene.n_particles}, seed {scene.seed}, {args.orbits:g} orbits"
    )
    units = {
        "Omega": "s^-1",
        "period": "s",
        "L": "m",
        "Sigma": "kg m^-2",
        "lambda_cr": "m",
        "v_esc": "m s^-1",
        "D_clump": "m",
        "omega0": "s^-1",
        "impact_duration": "s",
        "dt": "s",
        "c_init": "m s^-1",
    }
    for key, value in derived.items():
        print(f"  {key:18s} {value:.6g} {units.get(key, '')}")
    sim = Simulation(scene)
    sim.run(args.orbits)
    c = sim.counters
    per_orbit = c["wall_seconds"] / args.orbits if args.orbits > 0 else float("nan")
    print(f"  wall time          {c['wall_seconds']:.3f} s ({per_orbit:.3f} s per orbit, CPU: {cpu_model()})")
    per_particle = c["impacts"] / scene.n_particles / max(args.orbits, 1e-300)
    print(f"  impacts            {c['impacts']} ({per_particle:.2f} per particle per orbit)")
    print(f"  max overlap        {c['max_overlap']:.4f} of r_i + r_j")
    print(f"  steps              {c['steps']} (onset splits {c['onset_splits']})")
    pairs = f"contacts {c['contact_pair_evaluations']}, gravity {c['gravity_pair_evaluations']}"
    print(f"  pair evaluations   {pairs}")
    return 0


def bench(args: argparse.Namespace) -> int:
    from .bench import effect_costs, format_table

    results = effect_costs(a_km=args.a_km, orbits=args.orbits, repeats=args.repeats)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(results, f, indent=2)
    print(format_table(results))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="ringsim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("simulate", help="run the standard scene (with overrides) and print derived quantities and cost")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scene parameter, dotted for groups: a_km=140000, friction.k_f=0.1",
    )
    p.add_argument("--orbits", type=float, default=1.0, help="orbital periods to simulate (default 1)")
    p.set_defaults(run=simulate)
    b = sub.add_parser("bench", help="cost of each effect (gravity, friction/spins, restitution law, sizes)")
    b.add_argument("--a-km", type=float, default=130_000.0)
    b.add_argument("--orbits", type=float, default=0.2, help="orbits per timed run (default 0.2)")
    b.add_argument("--repeats", type=int, default=3, help="timed runs per variant; the median is reported")
    b.add_argument("--json", help="also write the results to this JSON file")
    b.set_defaults(run=bench)
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except ValueError as err:
        print(f"ringsim: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
