"""Two-body impacts in free space: the spring-dashpot impact model (eqs. 14-15, 19) against its closed form.

Every scene here is frame="inertial" with gravity off and two particles in a box made large by a small tau
(L = 250-900 m against a few metres of motion), so the pair never meets an image and, outside contact, moves
on straight lines. Touch and separation are therefore located exactly, by solving |R + V s| = r1 + r2 on the
free flight before and after contact, and the realised restitution, the contact duration and the peak
overlap are measured without any sampling error of the step: what remains is the RK4 error of the contact
itself (about 1e-4 at the default 50 steps per impact) and, in oblique impacts, the model's own geometric
effect (the normal turns during the contact), which the 1-D closed form ignores and which we compare with an
independent integration of the same 2-D model.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from two_body import V_IMPACT, dashpot_ode, free_scene, impact, oblique_ode, peak_overlap, sphere_masses

import ringsim
from ringsim import Simulation

OMEGA0_OVER_OMEGA = (100.0, 400.0, 3200.0)
CONSTANT_EPS = (0.1, 0.25, 0.5, 0.9)


# ---------------------------------------------------------------------------------------------------------
# 1. Realised eps_n for constant restitution.


@pytest.mark.parametrize("omega0_over_omega", OMEGA0_OVER_OMEGA)
@pytest.mark.parametrize("eps_n", CONSTANT_EPS)
def test_head_on_restitution_matches_target(eps_n: float, omega0_over_omega: float) -> None:
    """A head-on impact at 1e-3 m/s realises the target eps_n within 1 % at 50 steps per impact, for every
    stiffness (the damping is the exact inverse of the clipped dashpot, so only RK4 error remains)."""
    hit = impact(free_scene(omega0_over_omega, eps_n=eps_n))
    assert hit.sim.counters["impacts"] == 1
    # 1 % is the brief's bound; the RK4 error at 50 steps per impact is ~1e-4 (measured <= 9e-5).
    assert hit.eps == pytest.approx(eps_n, rel=1e-2)


def test_later_stages_examine_only_the_pairs_near_contact() -> None:
    """RK4's stages 2-4 examine only the listed pairs that the step's start found within reach + 3 times what
    the fastest particle closes in a step (Engine::near_subset): in paper mode a listed pair at rest 10 cm apart
    is examined once a step, at its start; the same pair approaching at 1e-3 m/s in all four stages once its gap
    is within that, and its impact then realises the target eps_n as the head-on test does."""
    scene = dataclasses.replace(free_scene(400.0, eps_n=0.5), stepping="paper")
    resting = Simulation(
        scene, positions=np.array([[0.0, 0.0, 0.0], [2.1, 0.0, 0.0]]), velocities=np.zeros((2, 3)), radii=[1.0, 1.0]
    )
    resting.advance(50)
    assert resting.counters["contact_pair_evaluations"] == 50
    hit = impact(scene)
    c = hit.sim.counters
    assert c["impacts"] == 1 and c["contact_pair_evaluations"] < 4 * c["steps"]
    assert hit.eps == pytest.approx(0.5, rel=1e-2)


@pytest.mark.parametrize("eps_n", (0.1, 0.5, 0.9))
def test_plain_rk4_misses_what_the_onset_split_and_catch_up_recover(eps_n: float) -> None:
    """integrator="rk4" takes a damped contact that begins inside a step as it comes: its dashpot force jumps on in
    the middle of RK4's stages, so the realised eps_n depends on where in the step the touch falls. Over eight
    touch phases at 50 steps per impact it misses by up to ~5e-3 (measured 5.3e-3 at eps_n = 0.1 and 0.5, 1.3e-3
    at 0.9, where the jump is smaller), with no onset split; "rk4_split" stays within 1e-4 (measured ≤ 9e-5) at
    every phase, one split per impact, and "rk4_onset" (the step taken whole, the contact's part of it caught up
    at its end) realises the split's eps_n to 1e-8 (measured ≤ 4e-9: what remains of either is the RK4 error of
    the contact's later steps), one catch-up and no split per impact. The bounds fail if the split or the catch-up
    stops working or the plain step changes."""
    worst, eps = {}, {}
    for integrator in ("rk4_split", "rk4_onset", "rk4"):
        scene = dataclasses.replace(free_scene(400.0, eps_n=eps_n), integrator=integrator)
        eps[integrator] = []
        for k in range(8):
            hit = impact(scene, lead_steps=3.01 + k / 8)
            assert hit.sim.counters["onset_splits"] == (1 if integrator == "rk4_split" else 0)
            assert hit.sim.counters["onset_catch_ups"] == (1 if integrator == "rk4_onset" else 0)
            eps[integrator].append(hit.eps)
        worst[integrator] = max(abs(e - eps_n) for e in eps[integrator])
    assert worst["rk4_split"] < 1.5e-4
    assert np.allclose(eps["rk4_onset"], eps["rk4_split"], rtol=0.0, atol=1e-8)
    assert 2e-3 * (1.0 - eps_n) < worst["rk4"] < 1.2e-2 * (1.0 - eps_n) + 1e-3


@pytest.mark.parametrize(("k_f", "eps_n"), [(0.1, 0.25), (0.5, 0.25), (0.5, 0.9)])
def test_catch_up_repeats_the_split_with_friction(k_f: float, eps_n: float) -> None:
    """With friction the tangential force k_f F_n starts with the normal one, so the catch-up integrates both
    and the spins. An oblique impact (impact parameter half the contact distance) at four touch phases ends with
    the velocities and spins of the split step to 1e-7 relative (measured ≤ 6e-9), where plain RK4 is off by up
    to 1.5e-3 (eps_n = 0.9) to 1.1e-2 (0.25) over the phases: so the bound can tell the catch-up from none."""

    def outcome(integrator: str, phase: float) -> tuple[np.ndarray, np.ndarray]:
        scene = dataclasses.replace(free_scene(400.0, eps_n=eps_n, k_f=k_f), integrator=integrator)
        hit = impact(scene, b=1.0, lead_steps=3.01 + phase)
        assert hit.sim.counters["onset_catch_ups"] == (1 if integrator == "rk4_onset" else 0)
        return hit.sim.velocities.copy(), hit.sim.spins.copy()

    plain_off = 0.0
    for phase in (0.0, 0.25, 0.5, 0.75):
        (v_split, w_split), (v_onset, w_onset), (v_plain, _) = (
            outcome(integrator, phase) for integrator in ("rk4_split", "rk4_onset", "rk4")
        )
        assert np.abs(w_split).max() > 0.0  # friction spun the spheres up
        assert np.abs(v_onset - v_split).max() < 1e-7 * np.abs(v_split).max()
        assert np.abs(w_onset - w_split).max() < 1e-7 * np.abs(w_split).max()
        plain_off = max(plain_off, np.abs(v_plain - v_split).max() / np.abs(v_split).max())
    assert plain_off > 1e-3


@pytest.mark.parametrize("omega0_over_omega", OMEGA0_OVER_OMEGA)
@pytest.mark.parametrize("eps_n", CONSTANT_EPS)
def test_oblique_restitution_matches_2d_model(eps_n: float, omega0_over_omega: float) -> None:
    """An oblique impact (impact parameter half the contact distance, 30 deg) realises the eps_n and the
    duration of an independent 2-D integration of the same central dashpot force, for every stiffness.

    In an oblique impact the normal c turns during contact by about v_t T_dur/(r1 + r2), so the realised
    eps departs from the 1-D design value by an amount of order xi/(r1 + r2) (27 % at eps 0.1 and
    omega0/Omega = 100, 1e-3 m/s): a property of the force model, not of the integration, which is what is
    checked here."""
    scene = free_scene(omega0_over_omega, eps_n=eps_n)
    hit = impact(scene, b=1.0)
    omega0 = scene.derived["omega0"]
    gamma = ringsim.damping_for_restitution(eps_n) * omega0
    eps_ode, dur_ode = oblique_ode(omega0, gamma, hit.reach, hit.c_in, hit.v_in)
    # RK4 at 50 steps/impact against a 1e-12 ODE solution: measured <= 1.3e-4 (eps) and 8e-5 (duration); 1e-3
    # keeps a margin and is far below the geometric effect itself where it matters (up to 0.27 here).
    assert hit.eps == pytest.approx(eps_ode, rel=1e-3)
    assert hit.duration == pytest.approx(dur_ode, rel=1e-3)


@pytest.mark.parametrize(
    ("omega0_over_omega", "eps_n"),
    [(3200.0, 0.25), (3200.0, 0.5), (3200.0, 0.9), (400.0, 0.9)],
)
def test_oblique_restitution_matches_target(omega0_over_omega: float, eps_n: float) -> None:
    """Where the overlap is small against r1 + r2 (stiff springs) or the damping weak, an oblique impact
    realises the target eps_n within 1 % too (the geometric effect measured above is <= 2e-3 in these
    cases)."""
    hit = impact(free_scene(omega0_over_omega, eps_n=eps_n), b=1.0)
    assert hit.c_in[1] == pytest.approx(0.5, rel=1e-9)  # really oblique: 30 deg off head-on
    assert hit.eps == pytest.approx(eps_n, rel=1e-2)


# ---------------------------------------------------------------------------------------------------------
# 2. The Bridges et al. law (19).

BRIDGES_SPEEDS = (3e-5, 2e-4, 1e-3, 5e-3, 5e-2)  # m/s: below v_c, the power law, and on the 0.25 floor


def bridges_formula(v: float, v_c: float = 7.7e-5, exponent: float = -0.234, floor: float = 0.25) -> float:
    return 1.0 if v <= v_c else max((v / v_c) ** exponent, floor)


@pytest.mark.parametrize("omega0_over_omega", (400.0, 3200.0))
@pytest.mark.parametrize("speed", BRIDGES_SPEEDS)
def test_bridges_law_realised(speed: float, omega0_over_omega: float) -> None:
    """Head-on impacts over three decades of speed realise eps = bridges_eps(v) within 1 %: elastic below
    v_c, the power law above, the 0.25 floor above v_c 4^(1/0.234) = 0.029 m/s."""
    target = ringsim.bridges_eps(speed)
    assert target == pytest.approx(bridges_formula(speed), rel=1e-14)  # the binding is eq. (19)
    if speed < 7.7e-5:
        assert target == 1.0
    if speed > 7.7e-5 * 4.0 ** (1.0 / 0.234):
        assert target == 0.25
    hit = impact(free_scene(omega0_over_omega, restitution="bridges"), speed=speed)
    # eps is fixed at the onset from the normal speed there, which equals the approach speed (the contact is
    # committed 1e-7 dt after the located touch); the rest is RK4 error (~1e-4).
    assert hit.eps == pytest.approx(target, rel=1e-2)


@pytest.mark.parametrize("speed", BRIDGES_SPEEDS)
def test_catch_up_fixes_bridges_damping_at_the_touch(speed: float) -> None:
    """Under the Bridges law the catch-up fixes γ from the normal speed at the located touch, as the split does,
    and logs that speed as the impact's (not the slower one at the next step's start, after the contact has run
    for part of a step). Above v_c the realised eps_n equals the split's to 1e-8. Below it the onset is elastic:
    the split takes that step whole, and the plain step's error at the touch cancels that at the separation by
    time symmetry (eps_n error 2e-7), whereas the catch-up's onset is exact and leaves the separation's (5.3e-5
    measured here): within the 1e-4 of RK4 either way. The logged speed is the approach speed to float
    precision (it is kept as a float in the contact list)."""
    hits = {
        integrator: impact(
            dataclasses.replace(free_scene(400.0, restitution="bridges"), integrator=integrator),
            speed=speed,
            lead_steps=3.6,
        )
        for integrator in ("rk4_split", "rk4_onset")
    }
    assert hits["rk4_onset"].sim.counters["onset_catch_ups"] == 1
    if speed > 7.7e-5:
        assert hits["rk4_onset"].eps == pytest.approx(hits["rk4_split"].eps, rel=0.0, abs=1e-8)
    else:
        assert hits["rk4_onset"].eps == pytest.approx(1.0, rel=0.0, abs=1e-4)
    logged = hits["rk4_onset"].sim.drain_impacts().speed
    assert logged.shape == (1,)
    assert logged[0] == pytest.approx(speed, rel=1e-6)


def test_a_caught_up_onset_survives_a_checkpoint() -> None:
    """The step that catches an onset up leaves its pair pending, with γ and the touch speed in the contact list,
    for the next step's commit. A checkpoint taken right then and restored into a fresh simulation finishes the
    impact bit for bit as the uninterrupted run, and logs the same speed (a restore that lost the speed would log
    the slower one of the next step's start)."""
    scene = free_scene(400.0, restitution="bridges")
    taken: list[tuple[int, dict]] = []

    def at_catch_up(sim: Simulation) -> None:
        c = sim.counters
        if not taken and c["onset_catch_ups"] == 1 and c["contacts"] == 0:
            taken.append((sim.step, sim.checkpoint()))

    whole = impact(scene, speed=5e-3, lead_steps=3.3, on_step=at_catch_up)
    step, checkpoint = taken[0]
    resumed = Simulation(scene)
    resumed.restore(checkpoint)
    resumed.advance(whole.sim.step - step)
    assert np.array_equal(resumed.positions, whole.sim.positions)
    assert np.array_equal(resumed.velocities, whole.sim.velocities)
    logged_whole, logged_resumed = whole.sim.drain_impacts(), resumed.drain_impacts()
    for a, b in zip(logged_whole, logged_resumed, strict=True):
        assert np.array_equal(a, b)
    assert logged_whole.speed[0] == pytest.approx(5e-3, rel=1e-6)


def test_bridges_law_spans_the_range() -> None:
    """The speeds used above sample all three branches of eq. (19) (so the test above is not all on one)."""
    eps = [ringsim.bridges_eps(v) for v in BRIDGES_SPEEDS]
    assert eps[0] == 1.0 and eps[-1] == 0.25
    assert all(0.25 < e < 1.0 for e in eps[1:-1])
    assert np.all(np.diff(eps) < 0)


# ---------------------------------------------------------------------------------------------------------
# 3. Impact duration.


@pytest.mark.parametrize("omega0_over_omega", OMEGA0_OVER_OMEGA)
@pytest.mark.parametrize("eps_n", CONSTANT_EPS)
def test_impact_duration(eps_n: float, omega0_over_omega: float) -> None:
    """The contact lasts the model's design duration clipped_dashpot(g)[1]/omega0 (from 1.38 pi/omega0 at
    eps 0.1 to pi/omega0 for eps -> 1), and about pi/omega0 at eps 0.9 (eq. 15)."""
    scene = free_scene(omega0_over_omega, eps_n=eps_n)
    omega0 = scene.derived["omega0"]
    hit = impact(scene)
    design = ringsim.clipped_dashpot(ringsim.damping_for_restitution(eps_n))[1] / omega0
    # The brief's bound is 5 %; touch and separation come from the free flight, so the measured error is the
    # RK4 one (<= 3e-5) and 1e-3 is asserted.
    assert hit.duration == pytest.approx(design, rel=1e-3)
    if eps_n == 0.9:
        assert hit.duration == pytest.approx(math.pi / omega0, rel=0.05)
        assert scene.derived["impact_duration"] == pytest.approx(math.pi / omega0, rel=1e-12)


# ---------------------------------------------------------------------------------------------------------
# 4. The closed form against an independent integration.

# Under-, critically and over-damped; 1 +- 5e-8 probe the core's special case of |g - 1| < 1e-7.
DAMPING_RATIOS = (0.02, 0.2, 0.6, 0.999, 1.0 - 5e-8, 1.0, 1.0 + 5e-8, 1.001, 1.5, 4.0)


@pytest.mark.parametrize("g", DAMPING_RATIOS)
def test_clipped_dashpot_against_ode(g: float) -> None:
    """clipped_dashpot(g) (eps and duration of the clipped free impact) agrees with a DOP853 integration of
    xi'' = -max(0, xi + 2 g xi') through the clipping, to 1e-8 (the ODE is solved at rtol 1e-13 and agrees
    with the closed form to <= 1e-12 away from g = 1, so 1e-8 is the brief's bound with a wide margin)."""
    eps, duration = ringsim.clipped_dashpot(g)
    eps_ode, dur_ode = dashpot_ode(g)
    assert eps == pytest.approx(eps_ode, rel=1e-8)
    assert duration == pytest.approx(dur_ode, rel=1e-8)


@pytest.mark.parametrize("eps", (0.02, 0.1, 0.25, 0.5, 1.0 / math.e**2, 0.9, 0.999))
def test_damping_for_restitution_inverts(eps: float) -> None:
    """damping_for_restitution(eps) is the damping whose clipped impact gives eps: to 1e-10 in the closed form
    (restitution.hpp promises ~1e-14) and to 1e-8 in the independent integration. eps = e^-2 is the critically
    damped case."""
    g = ringsim.damping_for_restitution(eps)
    assert ringsim.clipped_dashpot(g)[0] == pytest.approx(eps, rel=1e-10)
    assert dashpot_ode(g)[0] == pytest.approx(eps, rel=1e-8)


def test_clipped_dashpot_limits() -> None:
    """Closed-form limits: no damping is elastic with duration pi; critical damping (g = 1, xi = t e^-t) has
    its force zero at t* = 2 where xi = 2 e^-2 and xi' = -e^-2, so eps = e^-2 and duration 2 + xi/eps = 4."""
    assert ringsim.clipped_dashpot(0.0) == pytest.approx((1.0, math.pi), rel=1e-15)
    assert ringsim.damping_for_restitution(1.0) == 0.0
    eps, duration = ringsim.clipped_dashpot(1.0)
    assert eps == pytest.approx(math.exp(-2.0), rel=1e-14)
    assert duration == pytest.approx(4.0, rel=1e-14)


# ---------------------------------------------------------------------------------------------------------
# 5. Unequal particles: momentum and overlap.


@pytest.mark.parametrize("b_over_reach", (0.0, 0.4))
def test_unequal_momentum_and_peak_overlap(b_over_reach: float) -> None:
    """Radii 0.5 m and 5 m (mass ratio 1000) at 1e-3 m/s, Bridges law: total linear momentum is conserved to
    1e-12 of the momentum each particle carries (mu v) at every step, and the peak overlap is the clipped
    dashpot's analytic maximum xi_max(g) v_n/omega0 within 1 % (never deeper than it by more than 0.1 %)."""
    radii = (0.5, 5.0)
    scene = free_scene(400.0, restitution="bridges", tau=1e-3)
    omega0 = scene.derived["omega0"]
    m = sphere_masses(radii)
    assert m[1] / m[0] == pytest.approx(1000.0, rel=1e-12)
    mu = m[0] * m[1] / m.sum()
    reach = sum(radii)
    p_scale = mu * V_IMPACT  # momentum exchanged is (1 + eps) mu v_n: the scale of what could go wrong
    drift, overlaps, start = [], [], []

    def watch(sim: Simulation) -> None:
        p, u = sim.positions, sim.velocities
        if not start:
            start.append((sim.masses[:, None] * u).sum(axis=0))  # ~0 up to the rounding of the velocities
        p0 = start[0]
        drift.append(np.abs((sim.masses[:, None] * u).sum(axis=0) - p0).max() / p_scale)
        overlaps.append(reach - float(np.linalg.norm(p[0] - p[1])))

    hit = impact(scene, radii=radii, b=b_over_reach * reach, on_step=watch)
    assert hit.sim.counters["impacts"] == 1
    assert np.allclose(hit.sim.masses, m, rtol=1e-14)
    # Forces are applied as +F/m_i and -F/m_j, so m_i a_i + m_j a_j cancels to rounding of each ~1e-16 term;
    # ~100 steps of it stay far below 1e-12.
    assert max(drift) < 1e-12
    vn = hit.vn_in
    g = ringsim.damping_for_restitution(ringsim.bridges_eps(vn))
    xi_max = peak_overlap(g) * vn / omega0
    measured = max(max(overlaps), hit.sim.counters["max_overlap"] * reach)
    # Sampling the peak at 50 steps per pi/omega0 lowers it by at most ~(pi/50)^2/2 = 0.2 %; the oblique case
    # adds a geometric effect of order xi/(r1 + r2) = 4e-3. 1 % covers both; deeper than 0.1 % is an error.
    assert measured == pytest.approx(xi_max, rel=1e-2)
    assert measured <= xi_max * (1.0 + 1e-3)


def test_peak_overlap_formula_against_ode() -> None:
    """The analytic peak overlap used above agrees with the numerical maximum of the ODE solution."""
    for g in (0.1, 0.5, 1.0, 2.0):
        sol = solve_ivp(
            lambda _t, y, g=g: [y[1], -(y[0] + 2.0 * g * y[1])],
            (0.0, 3.0),
            [0.0, 1.0],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            dense_output=True,
        )
        t = np.linspace(0.0, 3.0, 300001)
        assert sol.sol(t)[0].max() == pytest.approx(peak_overlap(g), rel=1e-9)


# ---------------------------------------------------------------------------------------------------------
# 6. No attraction at the end of the contact.


@pytest.mark.parametrize(("radii", "b"), [((1.0, 1.0), 0.0), ((0.5, 5.0), 2.0)])
def test_no_attractive_normal_force(radii: tuple[float, float], b: float) -> None:
    """Throughout an eps = 0.1 impact the normal relative acceleration from the contact (probed at each step
    during contact) equals max(0, omega0^2 xi - 2 gamma v_n): never negative, although the unclipped dashpot
    would pull the pair together in the last part of the contact (checked to occur, so the test can fail)."""
    eps_n = 0.1
    scene = free_scene(400.0, eps_n=eps_n, tau=1e-3)
    omega0 = scene.derived["omega0"]
    gamma = ringsim.damping_for_restitution(eps_n) * omega0
    reach = sum(radii)
    scale = omega0 * V_IMPACT  # m/s^2, the size of the contact's relative acceleration
    rows = []

    def watch(sim: Simulation) -> None:
        p, u = sim.positions, sim.velocities
        r, v = p[0] - p[1], u[0] - u[1]
        d = float(np.linalg.norm(r))
        if d >= reach:
            return
        c = r / d
        acc, _ = sim.probe_acceleration(frame=False, gravity=False)
        rows.append((float((acc[0] - acc[1]) @ c), omega0**2 * (reach - d) - 2.0 * gamma * float(v @ c)))

    impact(scene, radii=radii, b=b, on_step=watch)
    a_n, raw = np.array(rows).T
    assert len(a_n) > 40  # the whole contact was watched (50-70 steps)
    assert a_n.min() >= -1e-14 * scale  # never attractive, up to rounding
    clipped = raw < 0.0
    assert clipped.sum() >= 5  # an unclipped dashpot would attract here: the check above has teeth
    assert np.all(np.abs(a_n[clipped]) <= 1e-14 * scale)  # clipped: exactly no force
    # Elsewhere the probe is the model's F/M = omega0^2 xi - 2 gamma v_n (relative acceleration = F/M).
    np.testing.assert_allclose(a_n[~clipped], raw[~clipped], rtol=1e-9, atol=1e-12 * scale)
