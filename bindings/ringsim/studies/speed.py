"""Fast mode's speed against paper mode on the scenes of its targets (``ringsim bench --study speed``).

Each scene is first brought to the state it is timed in by fast mode (the standard layer at 130 000 km after its
hot start has cooled, the layer at 145 000 km once aggregates have formed: after 12 orbits, or as many more up to
40 as it takes for an orbit to find half the particle-steps busy), then paper mode, fast mode, fast mode
with mixed-precision gravity, both modes with steps split at damped onsets (integrator "rk4_split", the most
accurate, which the default "rk4_onset" repeats at the cost of whole steps) and both modes at 10 RK4 steps per
impact (the paper's: 50) advance copies of that state, interleaved over the repeats so that a shared
machine slows all alike; the table gives medians and ratios to paper
mode from the same repeats. Seconds per 50-orbit run are the measured seconds per orbit times 50. Peak memory is
that of a separate ``ringsim run`` process (its sampling and output included).

Beside the modes, the self-gravity sums alone (force and jerk, in double and in mixed precision) are timed on the
same state, interleaved with them: every scheme that keeps the scene's ΔT and R_grav pays them once per ΔT, so
their seconds per orbit are this machine's floor under any mode's cost, and paper mode's time over them bounds
the speed-up any stepping scheme can reach over paper mode here.
"""

from __future__ import annotations

import dataclasses
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ringsim import _core
from ringsim.provenance import cpu_model, software
from ringsim.scene import Gravity, Scene
from ringsim.simulation import Simulation

MODES: dict[str, dict[str, Any]] = {
    "paper": {"stepping": "paper"},
    "fast": {"stepping": "fast"},
    "fast, mixed-precision gravity": {"stepping": "fast", "gravity.precision": "mixed"},
    # the most accurate contact integrator, the default before rk4_onset: steps split at damped onsets
    "paper, split onsets": {"stepping": "paper", "integrator": "rk4_split"},
    "fast, split onsets": {"stepping": "fast", "integrator": "rk4_split"},
    # the cheaper contact integration: the fewest RK4 steps per impact a scene takes, 10 (the paper's 50), whose
    # ε_n the accuracy study compares (steps_per_impact) and validate-fast's --fast-set tests statistically
    "paper, 10 steps per impact": {"stepping": "paper", "steps_per_impact": 10.0},
    "fast, 10 steps per impact": {"stepping": "fast", "steps_per_impact": 10.0},
}


@dataclasses.dataclass
class SpeedSettings:
    """Sizes of the study; orbits in orbital periods."""

    warm_orbits_130: float = 3.0  # fast mode, to cool the hot start
    # fast mode, at least these orbits and then orbit by orbit until aggregates hold most particles (an orbit's
    # busy fraction ≥ aggregated_busy, which paper steps give) or max_warm_orbits_145 have passed
    warm_orbits_145: float = 12.0
    max_warm_orbits_145: float = 40.0
    aggregated_busy: float = 0.5
    timed_orbits: float = 0.05
    timed_orbits_large: float = 0.01  # N = 5000
    repeats: int = 3
    memory_orbits: float = 0.2

    def validate(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not (value > 0 if f.name != "repeats" else isinstance(value, int) and value >= 1):
                raise ValueError(f"speed setting '{f.name}' = {value!r} is not allowed: must be > 0 (repeats >= 1)")
        if self.max_warm_orbits_145 < self.warm_orbits_145:
            raise ValueError(
                f"speed setting 'max_warm_orbits_145' = {self.max_warm_orbits_145!r} is not allowed: "
                f"must be >= warm_orbits_145 = {self.warm_orbits_145!r}"
            )


def scenes() -> dict[str, Scene]:
    """The target scenes (standard unless stated)."""
    return {
        "a = 130 000 km": Scene.standard(a_km=130_000.0),
        "a = 145 000 km": Scene.standard(a_km=145_000.0),
        "N = 500": Scene.standard(),
        "N = 5000, L = 250 m, R_grav = 70 m": Scene.standard(n_particles=5000, gravity=Gravity(r_grav=70.0)),
    }


def _prepared(scene: Scene, orbits: float) -> tuple[Any, Any, Any]:
    sim = Simulation(scene.with_values({"stepping": "fast"}))
    sim.run(orbits)
    return sim.positions.copy(), sim.velocities.copy(), sim.spins.copy()


def prepared_aggregated(
    scene: Scene, min_orbits: float, max_orbits: float, busy: float
) -> tuple[tuple[Any, Any, Any], float, float]:
    """The state of fast mode after at least min_orbits, then orbit by orbit until an orbit's busy fraction (its
    particle-steps sub-stepped) reaches `busy` or max_orbits have passed; with the orbits run and that fraction."""
    sim = Simulation(scene.with_values({"stepping": "fast"}))
    done, step = 0.0, min_orbits
    while True:
        before = sim.counters
        sim.run(step)
        done += step
        c = sim.counters
        fraction = (c["busy_particle_steps"] - before["busy_particle_steps"]) / (
            (c["steps"] - before["steps"]) * scene.n_particles
        )
        if fraction >= busy or done >= max_orbits:
            return (sim.positions.copy(), sim.velocities.copy(), sim.spins.copy()), done, fraction
        step = min(1.0, max_orbits - done)


def _timed(scene: Scene, state: tuple[Any, Any, Any], orbits: float) -> dict[str, float]:
    sim = Simulation(scene)
    sim.set_state(*state)
    start = time.perf_counter()
    sim.run(orbits)
    wall = time.perf_counter() - start
    c = sim.counters
    per_orbit = {k: c[k] / orbits for k in ("contact_pair_evaluations", "gravity_pair_evaluations", "impacts")}
    busy = c["busy_particle_steps"] / (c["steps"] * len(state[0]))  # fraction of particle-steps sub-stepped
    pairs_per_refresh = c["gravity_pair_evaluations"] / max(c["gravity_refreshes"], 1)
    return {
        "s_per_orbit": wall / orbits,
        **per_orbit,
        "busy_fraction": busy,
        "gravity_pairs_per_refresh": pairs_per_refresh,
    }


def gravity_alone(scene: Scene, state: tuple[Any, Any, Any], batches: int = 15) -> dict[str, float]:
    """One refresh of the self-gravity sums alone (force and jerk, eq. A.5) on `state`, timed in C++ as
    ../shared/limit's grav_bench times its kernels: `thread_seconds`, the minimum over batches of at least 3 ms of
    this thread's CPU time, beside `wall_seconds`, the median wall time; and the `pairs` it examines."""
    sim = Simulation(scene)
    sim.set_state(*state)
    return sim.time_gravity(batches=batches, min_seconds=0.003)


def refreshes_per_orbit(scene: Scene) -> float:
    """Gravity refreshes per orbital period: one every ΔT."""
    derived = Simulation(scene).derived
    return derived["steps_per_orbit"] / derived["steps_per_gravity"]


GRAVITY_PRECISIONS = ("double", "mixed")


# A child that runs `ringsim run` and reports its own peak resident memory (kB on Linux) on its last line.
_MEASURED_RUN = (
    "import resource, sys\n"
    "from ringsim.cli import main\n"
    "rc = main(sys.argv[1:])\n"
    "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    "sys.exit(rc)\n"
)


def peak_memory_mb(scene_overrides: Sequence[str], orbits: float) -> float:
    """Peak resident memory (MB) of one ``ringsim run`` process of the standard scene with the overrides."""
    with tempfile.TemporaryDirectory(prefix="ringsim-speed-") as tmp:
        command = [sys.executable, "-c", _MEASURED_RUN, "run", "--orbits", str(orbits), "--checkpoint-every", "0"]
        command += ["--sample-every", str(orbits / 2), "--snapshot-every", str(orbits), "-o", str(Path(tmp) / "m.nc")]
        for item in scene_overrides:
            command += ["--set", item]
        env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
        done = subprocess.run(command, check=True, capture_output=True, text=True, env=env)
    return float(done.stdout.strip().splitlines()[-1]) / 1024.0


def speed_study(settings: SpeedSettings | None = None, memory: bool = True) -> dict[str, Any]:
    settings = settings or SpeedSettings()
    settings.validate()
    rows: dict[str, Any] = {}
    for name, scene in scenes().items():
        large = scene.n_particles > 1000
        orbits = settings.timed_orbits_large if large else settings.timed_orbits
        if name == "a = 145 000 km":
            state, warm_orbits, _ = prepared_aggregated(
                scene, settings.warm_orbits_145, settings.max_warm_orbits_145, settings.aggregated_busy
            )
        else:  # 130 000 km cooled; the N scenes a few steps past the initial conditions
            warm_orbits = settings.warm_orbits_130 if name == "a = 130 000 km" else 0.002
            state = _prepared(scene, warm_orbits)
        samples: dict[str, list[dict[str, float]]] = {mode: [] for mode in MODES}
        gravity_samples: dict[str, list[dict[str, float]]] = {precision: [] for precision in GRAVITY_PRECISIONS}
        for _ in range(settings.repeats):
            for mode, values in MODES.items():
                samples[mode].append(_timed(scene.with_values(values), state, orbits))
            for precision in GRAVITY_PRECISIONS:
                gravity_samples[precision].append(
                    gravity_alone(scene.with_values({"gravity.precision": precision}), state)
                )
        row: dict[str, Any] = {"timed_orbits": orbits, "warm_orbits": warm_orbits, "modes": {}}
        for mode, runs in samples.items():
            median = statistics.median(r["s_per_orbit"] for r in runs)
            pairs = zip(samples["paper"], runs, strict=True)  # ratios within one repeat share the machine's state
            ratio = statistics.median(p["s_per_orbit"] / r["s_per_orbit"] for p, r in pairs)
            row["modes"][mode] = {**runs[0], "s_per_orbit": median, "s_per_50_orbits": 50.0 * median, "speedup": ratio}
        refreshes = refreshes_per_orbit(scene)
        paper = row["modes"]["paper"]["s_per_orbit"]
        row["gravity_alone"] = {}
        for precision, timings in gravity_samples.items():
            wall = statistics.median(t["wall_seconds"] for t in timings)
            cpu = min(t["thread_seconds"] for t in timings)  # as the reference kernels are timed
            examined = timings[0]["pairs"]
            per_orbit = wall * refreshes
            row["gravity_alone"][precision] = {
                "s_per_orbit": per_orbit,
                "s_per_50_orbits": 50.0 * per_orbit,
                "ns_per_pair": 1e9 * wall / examined,
                "ns_per_pair_cpu": 1e9 * cpu / examined,
                "pairs_per_refresh": examined,
                "paper_over": paper / per_orbit,  # the most any scheme at this ΔT and R_grav can gain over paper
            }
        rows[name] = row
    small, big = rows["N = 500"]["modes"], rows["N = 5000, L = 250 m, R_grav = 70 m"]["modes"]
    scaling = {mode: big[mode]["s_per_orbit"] / small[mode]["s_per_orbit"] for mode in MODES}
    result: dict[str, Any] = {
        "cpu": cpu_model(),
        "software": software(),
        "gravity_instruction_set": _core.gravity_instruction_set(),
        "settings": dataclasses.asdict(settings),
        "scenes": rows,
        "n5000_over_n500": scaling,
    }
    if memory:
        result["peak_memory_mb"] = {
            "N = 500": peak_memory_mb(["stepping=fast"], settings.memory_orbits),
            "N = 5000": peak_memory_mb(
                ["stepping=fast", "n_particles=5000", "gravity.r_grav=70"], settings.memory_orbits
            ),
        }
    return result


def format_speed_table(result: dict[str, Any]) -> str:
    lines = [
        f"fast against paper mode, medians of {result['settings']['repeats']} interleaved repeats; "
        f"CPU: {result['cpu']} (gravity loop: {result['gravity_instruction_set']})",
        f"{'scene':36s} {'mode':30s} {'s/orbit':>8s} {'s/50 orb':>9s} {'speedup':>8s} {'busy':>6s}",
    ]
    for name, row in result["scenes"].items():
        for mode, m in row["modes"].items():
            lines.append(
                f"{name:36s} {mode:30s} {m['s_per_orbit']:8.3f} {m['s_per_50_orbits']:9.1f} {m['speedup']:8.2f} "
                f"{m['busy_fraction']:6.3f}"
            )
    for name, row in result["scenes"].items():
        lines.append(
            f"{name}: gravity sums alone (the floor of any mode at this dT and R_grav) "
            + ", ".join(
                f"{precision} {g['s_per_orbit']:.3f} s/orbit = {g['s_per_50_orbits']:.1f} s/50 orb, "
                f"{g['ns_per_pair_cpu']:.2f} ns per examined pair in thread CPU time (minimum over batches; "
                f"wall median {g['ns_per_pair']:.2f}), paper mode {g['paper_over']:.2f}x that"
                for precision, g in row["gravity_alone"].items()
            )
        )
    lines.append(
        "timed after: " + ", ".join(f"{name} {row['warm_orbits']:g} orbits" for name, row in result["scenes"].items())
    )
    lines.append(
        "N = 5000 over N = 500 per orbit: "
        + ", ".join(f"{mode} {ratio:.1f}x" for mode, ratio in result["n5000_over_n500"].items())
    )
    if "peak_memory_mb" in result:
        lines.append(
            "peak memory of one `ringsim run`: "
            + ", ".join(f"{k} {v:.0f} MB" for k, v in result["peak_memory_mb"].items())
        )
    return "\n".join(lines)
