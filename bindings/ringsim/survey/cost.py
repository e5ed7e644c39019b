"""The planner's cost model: what a run costs before it runs, from which a survey is sized (its core-hours, the
cluster jobs' time limits) and the refinement's plans are priced."""

from __future__ import annotations

from ringsim.scene import Scene

# The planner's paper-mode cost model, single core: seconds per RK4 step, per particle-step (impacts) and per gravity
# pair and refresh. Calibrated on the 79 runs of the quick survey (2026-12-16, a 2 GHz Xeon core), whose measured
# times are 0.3-2.9 times the model's (median 1.0; the slowest are runs where everything clumps).
SECONDS_PER_STEP = 1.65e-4
SECONDS_PER_PARTICLE_STEP = 1.65e-7
SECONDS_PER_GRAVITY_PAIR = 5.6e-8


def model_seconds(scene: Scene, orbits: float) -> float:
    """Single-core seconds of `orbits` orbital periods of `scene` in paper mode by the planner's cost model: steps
    times (SECONDS_PER_STEP + N SECONDS_PER_PARTICLE_STEP) plus gravity refreshes times N(N-1)/2 pairs times
    SECONDS_PER_GRAVITY_PAIR. Its relative costs (N, ω0/Ω, ΔT, orbits) are what a survey estimate rests on; its
    absolute scale is one machine's, which :func:`ringsim.studies.effect_costs.survey_core_hours` replaces by a
    measured one."""
    derived = scene.derived
    n = scene.n_particles
    steps = derived["steps_per_orbit"] * orbits
    refreshes = steps / derived["steps_per_gravity"] if scene.gravity.law == "direct" else 0.0
    return float(
        steps * (SECONDS_PER_STEP + n * SECONDS_PER_PARTICLE_STEP)
        + refreshes * n * (n - 1) / 2 * SECONDS_PER_GRAVITY_PAIR
    )
