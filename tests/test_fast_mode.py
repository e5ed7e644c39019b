"""Fast mode (core/engine.hpp, fast_step) against paper mode and against closed forms.

Fast mode moves particles that cannot touch anything during a gravity interval in one exact step of Hill's
equations under gravity's linear expansion and sub-steps only the busy ones by paper mode's RK4. So:
- a free particle follows the analytic epicycle (and the closed form with a constant or linear forcing);
- over a short horizon (0.01 orbit) every trajectory equals paper mode's to rounding: RK4 at ~4e4 steps per
  orbit is exact to ~1e-16 per step for free motion, and the busy group runs paper mode's arithmetic;
- no contact is met late: counters["deep_onsets"] (onsets deeper than two steps of approach) stays zero;
- mixed-precision gravity is within 1e-4 of double precision.
The statistical equality over seeds and orbits is the validation benchmark (ringsim.studies.fast_validation).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_hill_and_boundaries import hill_solution, periodic

from ringsim import Friction, Gravity, Impacts, Scene, Simulation, Sizes

HORIZON = 0.01  # orbits


def _both(scene: Scene, orbits: float) -> tuple[Simulation, Simulation]:
    paper = Simulation(scene.with_values({"stepping": "paper"}))
    fast = Simulation(scene.with_values({"stepping": "fast"}))
    paper.run(orbits)
    fast.run(orbits)
    return paper, fast


SCENES = {
    "standard 130000 km": Scene.standard(),
    "aggregating 150000 km": Scene.standard(a_km=150_000.0),
    "friction k_f = 0.5": Scene.standard(friction=Friction(law="coulomb", k_f=0.5)),
    "size distribution": Scene.standard(
        sizes=Sizes(law="power_law", r_min=0.5, r_max=2.0, q=3.0), n_particles=300, gravity=Gravity(r_grav=25.0)
    ),
    "constant eps, no gravity": Scene.standard(
        gravity=Gravity(law="none"), impacts=Impacts(restitution="constant", eps_n=0.5)
    ),
    "constant expansion": Scene.standard(gravity=Gravity(expansion="constant")),
    "plain RK4 contacts": Scene.standard(integrator="rk4"),
    "split onsets": Scene.standard(integrator="rk4_split"),
}


@pytest.mark.parametrize("name", SCENES)
def test_short_horizon_equals_paper_mode(name):
    scene = SCENES[name].with_values({"c_init": 5e-3})  # hot: many impacts within the horizon
    paper, fast = _both(scene, HORIZON)
    L = paper.derived["L"]
    assert paper.counters["impacts"] >= 10  # the horizon holds impacts, so busy groups are exercised
    assert fast.counters["impacts"] == paper.counters["impacts"]
    assert np.max(np.abs(fast.positions - paper.positions)) / L <= 1e-8
    assert np.max(np.abs(fast.velocities - paper.velocities)) / np.max(np.abs(paper.velocities)) <= 1e-8
    if scene.friction.law == "coulomb":
        assert np.max(np.abs(fast.spins - paper.spins)) <= 1e-8 * np.max(np.abs(paper.spins))
    c = fast.counters
    assert c["deep_onsets"] == 0 and paper.counters["deep_onsets"] == 0
    assert c["free_particle_steps"] > 0 and c["busy_particle_steps"] > 0


def test_free_particles_follow_the_epicycle():
    """Two far-apart particles without gravity: every fast step is the exact solution of eqs. (7)-(9)."""
    scene = Scene(n_particles=2, tau=1e-4, gravity=Gravity(law="none"), stepping="fast")
    sim = Simulation(scene)
    omega = sim.derived["Omega"]
    pos = np.array([[3.0, 0.0, 0.5], [-40.0, 20.0, -0.2]])
    vel = np.array([[1e-3, -1.5 * omega * 3.0 + 2e-4, -3e-4], [-5e-4, 1.5 * omega * 40.0, 1e-4]])
    sim.set_state(pos, vel, np.zeros((2, 3)))
    sim.run(1.0)
    c = sim.counters
    assert c["busy_particle_steps"] == 0 and c["free_particle_steps"] == 2 * c["fast_steps"]
    L = sim.derived["L"]
    for i in range(2):
        expected_p, expected_v = hill_solution(np.r_[pos[i], vel[i]], omega, np.array([sim.time]))
        expected_p[0, 1] = periodic(expected_p[0, 1], L)  # y is periodic; x stays inside the box
        assert np.allclose(sim.positions[i], expected_p[0], rtol=0, atol=1e-9)
        assert np.allclose(sim.velocities[i], expected_v[0], rtol=0, atol=1e-12)


def test_free_motion_under_linear_gravity_matches_rk4():
    """A dilute gravitating layer (few impacts): fast steps under the linear expansion match paper mode's RK4
    over 10 gravity intervals, including the jerk term."""
    scene = Scene.standard(tau=0.02, n_particles=100, gravity=Gravity(r_grav=60.0, dt_orbits=0.002))
    paper, fast = _both(scene, 0.02)
    assert fast.counters["free_particle_steps"] >= 0.9 * 100 * fast.counters["fast_steps"]
    assert np.max(np.abs(fast.positions - paper.positions)) <= 1e-9 * paper.derived["L"]
    assert np.max(np.abs(fast.velocities - paper.velocities)) <= 1e-9 * np.max(np.abs(paper.velocities))


def _pair_scene_and_state(gap: float, approach: float) -> tuple[Scene, np.ndarray, np.ndarray]:
    """Two 1 m particles side by side in x at centre distance 2 m + gap, both on the shear flow, the outer one
    moving towards the inner one at `approach` (m/s); no gravity, so the Hill terms alone curve their paths."""
    scene = Scene(n_particles=2, tau=1e-4, gravity=Gravity(law="none"), stepping="fast")
    omega = Simulation(scene).derived["Omega"]
    x = 2.0 + gap
    pos = np.array([[0.0, 0.0, 0.0], [x, 0.0, 0.0]])
    vel = np.array([[0.0, 0.0, 0.0], [-approach, -1.5 * omega * x, 0.0]])
    return scene, pos, vel


def test_the_gap_test_follows_the_straight_path():
    """The shear carries neighbours past each other: a pair side by side at an 8 mm gap, whose relative speed
    (1.5 Ω d, 4.0e-4 m/s) times the gravity interval (47.8 s) is 1.9 cm, cannot touch within it and is not
    sub-stepped (the bound |V0| H made both busy for the whole interval, 80 particle-steps); the same pair also
    approaching at 4e-4 m/s closes 1.9 cm of a 1.5 cm gap and is sub-stepped, its onset met as in paper mode."""
    scene, pos, vel = _pair_scene_and_state(gap=0.008, approach=0.0)
    passing = Simulation(scene)
    passing.set_state(pos, vel, np.zeros((2, 3)))
    steps = passing.derived["steps_per_gravity"]
    passing.advance(steps)
    c = passing.counters
    assert c["busy_particle_steps"] == 0 and c["free_particle_steps"] == 2 * c["fast_steps"] > 0

    scene, pos, vel = _pair_scene_and_state(gap=0.015, approach=4e-4)
    runs = {}
    for mode in ("fast", "paper"):
        sim = Simulation(scene.with_values({"stepping": mode}))
        sim.set_state(pos, vel, np.zeros((2, 3)))
        sim.advance(steps)
        runs[mode] = sim
    fast, paper = runs["fast"], runs["paper"]
    assert fast.counters["busy_particle_steps"] > 0
    assert fast.counters["impacts"] == paper.counters["impacts"] == 1
    assert fast.counters["deep_onsets"] == 0
    assert np.max(np.abs(fast.positions - paper.positions)) <= 1e-12 * fast.derived["L"]


def cradle(stepping: str) -> Simulation:
    """Newton's cradle: particle 0 at 1 mm/s towards the touching row 1-2-3, and 4 waiting 0.1 mm beyond 3."""
    from two_body import free_scene

    scene = dataclasses.replace(free_scene(400.0, eps_n=0.9), n_particles=5, stepping=stepping)
    x = [-2.001, 0.0, 2.0 + 1e-9, 4.0 + 2e-9, 6.0 + 2e-9 + 1e-4]  # m
    pos = np.array([[xx, 0.0, 0.0] for xx in x])
    vel = np.zeros((5, 3))
    vel[0, 0] = 1e-3
    return Simulation(scene, positions=pos, velocities=vel, radii=[1.0] * 5)


def test_a_contact_passed_down_a_chain_is_caught_and_the_step_redone():
    """In the cradle the gap test passes the contacts' velocity changes on one link only, so it lets the pair
    (3, 4) go; the momentum reaches 3 within the fast step and the pair overlaps at its end, which redoes the step
    with it in the busy group (fast_redos). The run then equals paper mode's: the same impacts, counted once, and
    the same trajectories to rounding (measured 3e-14 m)."""
    runs = {}
    for mode in ("fast", "paper"):
        sim = cradle(mode)
        sim.advance(400)
        runs[mode] = sim
    fast, paper = runs["fast"], runs["paper"]
    assert fast.counters["fast_redos"] >= 1
    assert fast.counters["impacts"] == paper.counters["impacts"] == 4
    assert fast.counters["deep_onsets"] == 0
    assert np.max(np.abs(fast.positions - paper.positions)) <= 1e-12
    assert np.max(np.abs(fast.velocities - paper.velocities)) <= 1e-9 * 1e-3


def test_the_audit_sees_what_the_end_check_catches_and_changes_nothing():
    """The cradle above, audited: the audit meets the pair (3, 4) let go in the attempt that was then redone
    (let_go_touches 1, as fast_redos), none in the steps kept (missed_contacts 0), and the run is bit for bit
    the one without the audit."""
    runs = []
    for audit in (False, True):
        sim = cradle("fast")
        sim.audit = audit
        sim.advance(400)
        runs.append(sim)
    plain, audited = runs
    assert plain.counters["let_go_touches"] == 0  # nothing is audited unless asked
    assert audited.counters["let_go_touches"] == audited.counters["fast_redos"] == 1
    assert audited.counters["missed_contacts"] == 0
    assert np.array_equal(plain.positions, audited.positions) and np.array_equal(plain.velocities, audited.velocities)


@pytest.mark.parametrize(("side", "offset"), [(60.0, 0.0), (60.0, 17.3), (60.0, -29.9), (9.0, 3.1)])
def test_the_audits_cell_grid_finds_every_overlap(side: float, offset: float) -> None:
    """The audit's search for overlapping pairs the neighbour list lacks (a cell grid, as a rebuild with no skin)
    against brute force over all pairs through the sheared images (test_hard_stability.nearest_image): the same
    pairs, for a shifted +L image and with one cell a row (side 9 m < 3 reaches)."""
    from test_hard_stability import nearest_image

    from ringsim import _core

    rng = np.random.default_rng(7)
    n = 500 if side > 10 else 12
    pos = np.c_[rng.uniform(-0.5 * side, 0.5 * side, (n, 2)), rng.normal(0.0, 1.0, n)]
    radii = rng.uniform(0.5, 2.0, n)
    iu, ju = np.triu_indices(n, 1)
    sep, _, _ = nearest_image(pos, None, iu, ju, side, offset, 0.0)
    touching = np.einsum("ij,ij->i", sep, sep) < (radii[iu] + radii[ju]) ** 2
    i, j = _core.overlapping_pairs(pos, radii, side, offset)
    assert len(i) >= 5  # the test has overlaps to find
    assert sorted(zip(i.tolist(), j.tolist(), strict=True)) == sorted(
        zip(iu[touching].tolist(), ju[touching].tolist(), strict=True)
    )


def test_no_contact_is_met_late_over_a_run():
    """An orbit of the standard scene, audited: no pair the gap test let go overlaps after any RK4 step of a fast
    step it kept (missed_contacts), and every onset is no deeper than paper mode's first-step overlap."""
    sim = Simulation(Scene.standard(stepping="fast"))
    sim.audit = True
    sim.run(1.0)
    c = sim.counters
    assert c["impacts"] > 5000
    assert c["missed_contacts"] == 0
    assert c["deep_onsets"] == 0
    # fast mode sub-steps a small part of the layer: the work it saves, counted rather than timed
    assert c["busy_particle_steps"] < 0.25 * 500 * c["steps"]


def test_paper_mode_counts_no_deep_onsets_but_placed_overlaps():
    """The deep-onset counter itself: zero in paper mode, one for a pair placed overlapping."""
    sim = Simulation(Scene(n_particles=2, frame="inertial", tau=1e-4, gravity=Gravity(law="none")))
    sim.set_state(np.array([[0.0, 0.0, 0.0], [1.99, 0.0, 0.0]]), np.zeros((2, 3)), np.zeros((2, 3)))
    sim.advance(1)
    assert sim.counters["deep_onsets"] == 1


def test_fast_mode_resumes_bit_for_bit():
    scene = Scene.standard(stepping="fast", c_init=3e-3)
    whole = Simulation(scene)
    whole.run(0.004)
    part = Simulation(scene)
    part.run(0.002)
    saved = part.checkpoint()
    resumed = Simulation(scene)
    resumed.restore(saved)
    resumed.run(0.002)
    whole_state = (whole.positions, whole.velocities)
    assert np.array_equal(resumed.positions, whole_state[0]) and np.array_equal(resumed.velocities, whole_state[1])


def test_dense_layer_in_fast_mode():
    """The dense layer of test_hard_stability (τ = 0.75, most particles busy): no contact met late, the deepest
    overlap that of a free impact at the fastest onset speed (many-body squeezes or late onsets would exceed it),
    and runs paused at the same steps repeat bit for bit (one of them audited: none missed)."""
    from test_hard_stability import DENSE, free_impact_peak_overlap

    scene = DENSE.with_values({"stepping": "fast"})
    a, b = Simulation(scene), Simulation(scene)
    a.audit = True
    a.run(0.5)
    for _ in range(5):
        b.run(0.1)
    c = a.counters
    assert c["impacts"] > 500 and c["deep_onsets"] == 0 and c["missed_contacts"] == 0
    # dense: a real test of the busy group (measured 0.160 of the particle-steps busy; 0.295 with the gap test
    # that bounded the straight path by |V0| H too)
    assert c["busy_particle_steps"] > 0.12 * 200 * c["steps"]
    peak = free_impact_peak_overlap(c["max_onset_speed"], scene.derived["omega0"]) / 2.0
    assert 0.85 * peak <= c["max_overlap"] <= 1.1 * peak
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.velocities, b.velocities)


def test_an_aggregate_holding_every_particle_takes_paper_steps():
    """Where the gap test finds most particles busy (≥ 60 %: here one pre-assembled aggregate of all 80),
    fast mode takes the next gravity intervals as paper mode's steps, 8 of them, then twice as many after each span
    that ends with the aggregate still there: over 0.075 orbit (3000 steps, 40 a gravity interval) fast steps at
    intervals 0, 8, 24 and 56 alone, every particle-step busy, and the trajectories of paper mode to rounding
    (measured 1.8e-15 m). A checkpoint taken within a span resumes bit for bit, the next span's length included
    (restored at 8 instead of 64, the run would take a fifth fast step at interval 64)."""
    from test_hard_aggregates import L_ROT, N_ROT, RG_ROT, aggregate_scene, aggregate_sim

    scene = aggregate_scene(N_ROT, L_ROT, RG_ROT, dt_orbits=0.001)
    fast = aggregate_sim(scene.with_values({"stepping": "fast"}))
    paper = aggregate_sim(scene.with_values({"stepping": "paper"}))
    steps = round(0.075 * fast.derived["steps_per_orbit"])
    assert steps == 3000 and fast.derived["steps_per_gravity"] == 40
    fast.advance(1030)
    saved = fast.checkpoint()
    assert saved["paper_until"] == (24 + 32) * 40 and saved["paper_span"] == 64
    fast.advance(steps - 1030)
    paper.advance(steps)
    resumed = aggregate_sim(scene.with_values({"stepping": "fast"}))
    resumed.restore(saved)
    resumed.advance(steps - 1030)
    assert np.array_equal(resumed.positions, fast.positions) and np.array_equal(resumed.velocities, fast.velocities)
    c = fast.counters
    assert resumed.counters["fast_steps"] == c["fast_steps"] == 4 and c["free_particle_steps"] == 0
    assert c["busy_particle_steps"] == N_ROT * steps
    assert c["impacts"] == paper.counters["impacts"] > 100
    assert np.max(np.abs(fast.positions - paper.positions)) <= 1e-12 * L_ROT
    # a synchronous aggregate rests in the rotating frame: velocities against the box's shear velocity scale
    assert np.max(np.abs(fast.velocities - paper.velocities)) <= 1e-12 * fast.derived["Omega"] * L_ROT
    saved["paper_span"] = 4
    with pytest.raises(ValueError, match="paper_span = 4 is not allowed: must be 8 to 128"):
        resumed.restore(saved)
    assert np.array_equal(resumed.positions, fast.positions)  # refused before anything was restored


@pytest.mark.parametrize(("omega0_over_omega", "fast_steps"), [(100, 2), (400, 2 * 20)])
def test_the_busy_limit_for_paper_steps_follows_the_fast_step_length(omega0_over_omega, fast_steps):
    """An aggregate of 80 beside 70 free particles keeps 53 % of them busy: above the busy limit of 10-step fast
    steps (ω0/Ω = 100: 0.3 + 0.015 · 10 = 0.45), so 20 gravity intervals take fast steps at intervals 0 and 8 alone
    (paper spans of 8, then 16), and below that of 20-step ones (ω0/Ω = 400: 0.6), two fast steps every interval."""
    from test_hard_aggregates import L_ROT, N_ROT, RADIUS, RG_ROT, aggregate_scene, aggregate_sim

    free = 70
    scene = aggregate_scene(N_ROT + free, L_ROT, RG_ROT, dt_orbits=0.001, friction=False).with_values(
        {"impacts.omega0_over_omega": omega0_over_omega, "stepping": "fast"}
    )
    clump = aggregate_sim(aggregate_scene(N_ROT, L_ROT, RG_ROT, dt_orbits=0.001, friction=False))
    omega = scene.derived["Omega"]
    # the free particles on a grid 7 m apart outside the aggregate's 10 m, at rest in the shear flow
    grid = [
        (x, y) for x in np.arange(-28.0, 29.0, 7.0) for y in np.arange(-28.0, 29.0, 7.0) if max(abs(x), abs(y)) > 10
    ]
    spots = np.array([(x, y, 0.0) for x, y in grid[:free]])
    assert len(spots) == free
    positions = np.vstack([clump.positions, spots])
    velocities = np.vstack(
        [clump.velocities, np.column_stack([0 * spots[:, 0], -1.5 * omega * spots[:, 0], 0 * spots[:, 0]])]
    )
    sim = Simulation(scene, positions=positions, velocities=velocities, radii=np.full(N_ROT + free, RADIUS))
    intervals = 20
    sim.advance(intervals * sim.derived["steps_per_gravity"])
    c = sim.counters
    assert sim.derived["steps_per_gravity"] == {100: 10, 400: 40}[omega0_over_omega]
    assert c["fast_steps"] == fast_steps
    busy = c["busy_particle_steps"] / c["steps"] / (N_ROT + free)
    assert 0.45 < busy < 0.6 if omega0_over_omega == 400 else busy > 0.95


def test_absurd_speed_stops_naming_the_particle():
    """1e308 m/s: fast mode moves the particle exactly by ~1e308 m, beyond any meaningful image; the run stops at
    that step naming it (paper mode's RK4 overflows instead: test_hard_stability)."""
    positions = np.array([[0.0, -16.0 + 8.0 * k, 0.0] for k in range(5)])
    v = np.zeros((5, 3))
    v[3, 0] = 1e308
    sim = Simulation(
        Scene(n_particles=5, tau=0.01, gravity=Gravity(law="none")),
        positions=positions,
        velocities=v,
        radii=np.ones(5),
    )
    with pytest.raises(RuntimeError, match=r"non-finite by t = [0-9.]+ orbits \(step 1\): particle 3;"):
        sim.run(0.1)
    assert np.isfinite(np.delete(sim.positions, 3, axis=0)).all()


def test_same_seed_same_result():
    a, b = (Simulation(Scene.standard(stepping="fast", seed=3)) for _ in range(2))
    a.run(0.005)
    b.run(0.005)
    assert np.array_equal(a.positions, b.positions)


@pytest.mark.parametrize("a_km", [130_000.0, 150_000.0])
def test_mixed_precision_gravity_error_is_bounded(a_km):
    """Single-precision pair terms: relative force (and jerk) error below 1e-4, norm-wise over the layer and for
    each particle against the layer's rms force."""
    evolved = Simulation(Scene.standard(a_km=a_km))
    evolved.run(0.002)
    double, mixed = (Simulation(Scene.standard(a_km=a_km, gravity=Gravity(precision=p))) for p in ("double", "mixed"))
    for sim in (double, mixed):  # the same state at the same time (the same shear offset)
        sim.set_state(evolved.positions, evolved.velocities, evolved.spins)
    for k in (0, 1):  # acceleration, jerk
        ref, got = double.gravity_field()[k], mixed.gravity_field()[k]
        rms = np.sqrt(np.mean(np.sum(ref**2, axis=1)))
        assert np.linalg.norm(got - ref) / np.linalg.norm(ref) < 1e-4
        assert np.max(np.linalg.norm(got - ref, axis=1)) / rms < 1e-4


def test_unknown_stepping_and_precision_are_refused():
    with pytest.raises(ValueError, match="stepping"):
        Scene.standard(stepping="quick").validate()
    with pytest.raises(ValueError, match="gravity.precision"):
        Scene.standard(gravity=Gravity(precision="half")).validate()
