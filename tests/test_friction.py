"""Surface friction and particle spins (eqs. 16-18): conservation laws, the spin kick of a sliding impact,
the k_f = 0 limit and the settling of sliding between two spheres pressed together.

All scenes are frame="inertial" (no tidal/Coriolis terms, spins not precessing) with the pair's centre of
mass at rest at the origin of a box of side 80-250 m, so positions never wrap and the orbital angular
momentum sum m R x V about the origin is a plain conserved quantity. The sliding velocity at the contact is
computed here from positions, velocities and spins as eq. (17), with the contact point where the core puts it
(it splits the centre distance d in the ratio of the radii: lever arms a_i = r_i d/(r_i + r_j), which equal
r_i up to the overlap ~1e-3): v_coll = v - (a_i w_i + a_j w_j) x c with c the unit vector from j to i, and
v_t = v_coll - (v_coll . c) c.

Sign of the spin kick, from first principles: the friction force on i is -f c_t (against the sliding of i
relative to j), applied at the contact point, which lies at -a_i c from the centre of i (towards j). The
torque on i is (-a_i c) x (-f c_t) = a_i f (c x c_t), so I_i dw_i/dt = a_i f c x c_t with
I_i = (2/5) m_i r_i^2, i.e. dw_i/dt = (5/2) f/(m_i r_i) (c x c_t) (a_i -> r_i). On j the force +f c_t acts
at +a_j c: torque a_j f (c x c_t), the same direction. (The paper's eq. 18 writes this with F_t = -k_f F_n.)
Check: the spins then change v_coll by -(5/2) f (1/m_i + 1/m_j) c_t, which slows the sliding, as friction
must. The arms add up to d, so the torques balance the moment of the friction forces exactly.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from two_body import V_IMPACT, free_scene, pair_state, run_through_impact, sphere_masses

import ringsim
from ringsim import Friction, Gravity, Scene, Simulation


def friction_scene(
    k_f: float | None,
    omega0_over_omega: float = 400.0,
    eps_n: float = 0.5,
    tau: float = 1e-4,
    gravity: Gravity | None = None,
) -> Scene:
    """Two particles in free space with constant eps_n; friction off when k_f is None."""
    return free_scene(omega0_over_omega, eps_n=eps_n, tau=tau, k_f=k_f, gravity=gravity)


def pair(
    scene: Scene,
    radii: tuple[float, float],
    r_rel: np.ndarray,
    v_rel: np.ndarray,
    spins: np.ndarray | None = None,
) -> Simulation:
    """A pair with relative position/velocity (i minus j), centre of mass at rest at the origin."""
    pos, vel, _ = pair_state(radii, r_rel, v_rel)
    return Simulation(scene, positions=pos, velocities=vel, radii=np.asarray(radii, dtype=float), spins=spins)


def oblique_pair(
    scene: Scene, radii: tuple[float, float], v_n: float, v_t: float, spins: np.ndarray | None = None
) -> Simulation:
    """Relative velocity (-v_n, v_t, 0), touching at c = +x three and a half steps after the start."""
    reach = float(sum(radii))
    v_rel = np.array([-v_n, v_t, 0.0])
    r_rel = np.array([reach, 0.0, 0.0]) - v_rel * (3.5 * scene.derived["dt"])
    return pair(scene, radii, r_rel, v_rel, spins)


def sliding(sim: Simulation) -> tuple[np.ndarray, np.ndarray, float]:
    """(v_t of eq. 17, c, centre distance) for particles 0 (i) and 1 (j), inertial frame."""
    p, u, w, r = sim.positions, sim.velocities, sim.spins, sim.radii
    dr = p[0] - p[1]
    d = float(np.linalg.norm(dr))
    c = dr / d
    arms = r * d / r.sum()  # the contact point splits d in the ratio of the radii (core/contacts.hpp)
    v_coll = (u[0] - u[1]) - np.cross(arms[0] * w[0] + arms[1] * w[1], c)
    return v_coll - (v_coll @ c) * c, c, d


def momenta(sim: Simulation) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(linear momentum, orbital angular momentum sum m R x V about the origin, spin sum (2/5) m r^2 w)."""
    m, r = sim.masses, sim.radii
    p, u, w = sim.positions, sim.velocities, sim.spins
    return (
        (m[:, None] * u).sum(axis=0),
        (m[:, None] * np.cross(p, u)).sum(axis=0),
        ((0.4 * m * r * r)[:, None] * w).sum(axis=0),
    )


# ---------------------------------------------------------------------------------------------------------
# 1. Conservation in an oblique impact with friction.


def oblique_impact_errors(k_f: float, steps_per_impact: float = 50.0) -> tuple[float, float, float]:
    """An oblique impact (radii 1 m and 2 m, 45 deg, 1e-3 m/s) with friction: the largest drifts of total linear
    momentum (relative to mu v) and of total angular momentum (orbital about the origin plus spin, relative to the
    initial |L_orbital| = mu v b), and the spin angular momentum gained (same scale).

    mu v is what each particle carries and the impact exchanges; mu v b is what friction redistributes (the
    spins receive (r_i + r_j) k_f J_n ~ 0.1-0.3 of it), so a defect in the exchange shows at full weight."""
    radii = (1.0, 2.0)
    scene = dataclasses.replace(friction_scene(k_f), steps_per_impact=steps_per_impact)
    v = V_IMPACT
    sim = oblique_pair(scene, radii, v / math.sqrt(2.0), v / math.sqrt(2.0))
    m = sim.masses
    mu = m[0] * m[1] / m.sum()
    half_box = 0.5 * sim.derived["L"]
    p0, l_orb0, l_spin0 = momenta(sim)
    l_total0 = l_orb0 + l_spin0
    l_scale = float(np.linalg.norm(l_orb0))
    assert l_scale == pytest.approx(mu * v * sum(radii) / math.sqrt(2.0), rel=1e-9)  # mu v b, b = d sin 45
    assert np.all(l_spin0 == 0.0)
    p_err, l_err = [], []
    last = [sim.positions.copy()]

    def watch(s: Simulation) -> None:
        p, l_orb, l_spin = momenta(s)
        p_err.append(float(np.abs(p - p0).max()) / (mu * v))
        l_err.append(float(np.linalg.norm(l_orb + l_spin - l_total0)) / l_scale)
        # Positions never wrap: the centre of mass is at rest at the origin, 1-3 m from it, box >= 80 m.
        pos = s.positions
        assert np.abs(pos[:, :2]).max() < 0.1 * half_box
        assert np.abs(pos - last[0]).max() < 1e-2
        last[0] = pos.copy()

    run_through_impact(sim, watch)
    _, _, l_spin = momenta(sim)
    return max(p_err), max(l_err), float(np.linalg.norm(l_spin)) / l_scale


def test_oblique_impact_conserves_momentum_and_angular_momentum() -> None:
    """With k_f = 0.1 at the standard step, total linear and angular momentum (orbital + spin) are conserved to
    1e-10 relative while friction moves a large part of the orbital angular momentum into the spins.

    Forces enter as -+f c_t / m and cancel in m a to rounding; the torques balance the moment of the friction
    forces exactly because the lever arms add up to the centre distance; what remains is RK4's error on the
    quadratic invariant R x V."""
    p_err, l_err, l_spin = oblique_impact_errors(0.1)
    assert l_spin > 0.05  # friction did move angular momentum into the spins
    assert p_err <= 1e-10
    assert l_err <= 1e-10


def test_sticking_impact_angular_momentum_error_is_integration_error() -> None:
    """With k_f = 0.5 the sliding stops during the contact and the capped friction force turns viscous with a
    rate 1/(5 dt): RK4 then misses the quadratic invariant R x V by ~4e-9 per impact at 50 steps. That this is
    integration error and not a physical leak is shown by its order: halving the step cuts it 6-10 times
    (third order, since the stopping rate scales with 1/dt), and at 200 steps per impact it is within 1e-10."""
    errors = {spi: oblique_impact_errors(0.5, spi) for spi in (50.0, 100.0, 200.0)}
    assert all(p_err <= 1e-10 for p_err, _, _ in errors.values())
    assert all(l_spin > 0.05 for _, _, l_spin in errors.values())
    l50, l100, l200 = (errors[spi][1] for spi in (50.0, 100.0, 200.0))
    assert l50 <= 1e-8
    assert 6.0 <= l50 / l100 <= 10.0
    assert l200 <= 1e-10


# ---------------------------------------------------------------------------------------------------------
# 2. The spin kick of eq. (18).


@pytest.mark.parametrize("omega0_over_omega", (400.0, 3200.0))
def test_spin_change_while_sliding(omega0_over_omega: float) -> None:
    """In an impact that slides throughout (k_f = 0.01, tangential speed half the normal one, radii 1 m and
    2 m) each spin changes by (5/2) k_f J_n/(m r) along c x c_t (+z here), with J_n = M (1 + eps) v_n, to 1 %.

    With c = +x at the touch and i sliding towards +y relative to j, c_t = +y and c x c_t = +z (see the module
    docstring for the sign). J_n = M (1 + eps) v_n is the 1-D normal impulse; the turning of c during the
    oblique contact changes it by a relative ~(v_t/v_n)^2 xi/(r_i + r_j): 2.6e-3 at omega0/Omega = 400,
    3e-4 at 3200, hence the 1 % bound."""
    k_f, eps_n, v_n, v_t = 0.01, 0.5, V_IMPACT, 0.5 * V_IMPACT
    radii = (1.0, 2.0)
    scene = friction_scene(k_f, omega0_over_omega, eps_n=eps_n)
    sim = oblique_pair(scene, radii, v_n, v_t)
    m, r = sim.masses, sim.radii
    big_m = m[0] * m[1] / m.sum()
    reach = float(r.sum())
    slide = []

    def watch(s: Simulation) -> None:
        vt, c, d = sliding(s)
        if d < reach:
            slide.append(float(vt @ np.cross([0.0, 0.0, 1.0], c)))  # sliding speed along the initial sense

    run_through_impact(sim, watch)
    # Sliding never stops: the Coulomb force alone slows it by (7/2) k_f (1 + eps) v_n = 0.105 v_t.
    assert min(slide) > 0.8 * v_t
    assert len(slide) > 40
    j_n = big_m * (1.0 + eps_n) * v_n
    kick = 2.5 * k_f * j_n / (m * r)
    w = sim.spins
    np.testing.assert_array_equal(w[:, :2], 0.0)  # a planar impact spins about z only
    np.testing.assert_allclose(w[:, 2], kick, rtol=1e-2)
    assert np.all(w[:, 2] > 0.0)  # along +c x c_t


# ---------------------------------------------------------------------------------------------------------
# 3. Friction on with k_f = 0 is friction off.


def test_zero_friction_is_no_friction_impact() -> None:
    """An oblique impact between spinning particles is step for step bit-identical with friction enabled at
    k_f = 0 and with friction off, and the spins do not change in either."""
    radii = (1.0, 2.0)
    spins = np.array([[0.0, 0.0, 3e-4], [1e-4, -2e-4, 5e-5]])
    sims = [oblique_pair(friction_scene(k), radii, V_IMPACT, 0.7 * V_IMPACT, spins=spins) for k in (None, 0.0)]
    for _ in range(120):  # ~3.5 steps of approach, ~55 of contact, the rest apart
        for s in sims:
            s.advance(1)
        np.testing.assert_array_equal(sims[0].positions, sims[1].positions)
        np.testing.assert_array_equal(sims[0].velocities, sims[1].velocities)
    for s in sims:
        assert s.counters["impacts"] == 1
        np.testing.assert_array_equal(s.spins, spins)
    _, _, d = sliding(sims[0])
    assert d > sum(radii)  # the impact happened and ended within the 120 steps


def test_zero_friction_is_no_friction_ring() -> None:
    """A self-gravitating shearing-box run (200 particles, 0.25 orbits, dozens of impacts) gives bit-identical
    positions and velocities with friction enabled at k_f = 0 and with friction off; spins stay zero."""
    runs = []
    for friction in (Friction(), Friction(law="coulomb", k_f=0.0)):
        scene = Scene(n_particles=200, a_km=140_000.0, gravity=Gravity(r_grav=20.0), friction=friction)
        sim = Simulation(scene)
        sim.run(0.25)
        runs.append(sim)
    off, on = runs
    assert off.counters["impacts"] == on.counters["impacts"] > 20
    np.testing.assert_array_equal(off.positions, on.positions)
    np.testing.assert_array_equal(off.velocities, on.velocities)
    np.testing.assert_array_equal(on.spins, 0.0)


# ---------------------------------------------------------------------------------------------------------
# 4. Sliding between two spheres pressed together settles without chatter.


def test_sliding_settles_without_chatter() -> None:
    """Two 1 m spheres held together by their self-gravity, sliding at 0.2 of the binary's circular speed,
    k_f = 0.5: the sliding speed at the contact falls linearly at (7/2) k_f F_n/M, reaches 1e-3 of its start
    at the predicted time (within 1 %), never reverses, then stays at ~0 without flipping sign from step to
    step; the pair stays in contact, and total angular momentum (orbital + spin) is conserved to 2e-9 (the error
    of the gravity expansion, see below)."""
    r, k_f, eps_n = 1.0, 0.5, 0.5
    radii = (r, r)
    reach = 2.0 * r
    m = sphere_masses(radii)
    big_m = m[0] * m[1] / m.sum()
    # Gravity refreshed every step (dt_orbits below one step), so the linear force expansion adds as little
    # error as it can to the angular momentum (at dt_orbits = 0.001 its O(dT^2) tangential error is ~1e-5 here).
    probe = friction_scene(k_f, eps_n=eps_n, tau=1e-3)
    d0 = probe.derived
    dt_max = math.pi / d0["omega0"] / 50.0
    gravity = Gravity(law="direct", r_grav=10.0, dt_orbits=0.5 * dt_max / d0["period"])
    scene = friction_scene(k_f, eps_n=eps_n, tau=1e-3, gravity=gravity)
    der = scene.derived
    assert der["steps_per_gravity"] == 1
    assert der["D_clump"] < 10.0 < 0.5 * der["L"]  # eq. (11)
    dt = der["dt"]
    a_grav = ringsim.G * m.sum() / reach**2  # relative acceleration of the touching centres
    v_circ = math.sqrt(ringsim.G * m.sum() / reach)
    v0 = 0.2 * v_circ  # bound: the contact stays pressed (F_n/M = a_grav - v^2/d > 0)

    # Start just touching (overlap is refused), relative velocity tangential, spins zero.
    sim = pair(scene, radii, np.array([reach * (1.0 + 1e-12), 0.0, 0.0]), np.array([0.0, v0, 0.0]))
    _, l_orb0, l_spin0 = momenta(sim)
    l_total0 = l_orb0 + l_spin0
    l_scale = float(np.linalg.norm(l_orb0))  # all of it is orbital at the start: mu d v0
    assert l_scale == pytest.approx(big_m * reach * v0, rel=1e-9)

    # Prediction. While sliding, f = k_f F_n and the sliding speed falls at (7/2) f/M; the centres' tangential
    # speed falls at f/M, from v0 to (5/7) v0, so the mean centripetal term is <v^2>/d = 0.7415 v0^2/d.
    fn_per_m = a_grav - (1.0 - 2.0 / 7.0 + (2.0 / 7.0) ** 2 / 3.0) * v0**2 / reach
    decel = 3.5 * k_f * fn_per_m
    tau_stop = 5.0 * dt  # below v = (7/2) k_f (F_n/M) tau_stop the friction is viscous: exponential decay
    u_visc = decel * tau_stop / v0
    t_pred = (1.0 - u_visc) * v0 / decel + tau_stop * math.log(u_visc / 1e-3)
    n_steps = int(1.3 * t_pred / dt) + 100

    u, dist, l_err = [], [], []
    for _ in range(n_steps):
        sim.advance(1)
        vt, c, d = sliding(sim)
        u.append(float(vt @ np.cross([0.0, 0.0, 1.0], c)) / v0)  # along the initial sliding sense
        dist.append(d)
        _, l_orb, l_spin = momenta(sim)
        l_err.append(float(np.linalg.norm(l_orb + l_spin - l_total0)) / l_scale)
    u_a = np.array(u)
    assert np.abs(sim.positions).max() < 0.1 * der["L"]  # never near the box edge: no wrap

    assert max(dist) < reach  # in contact throughout (after the first step)
    k_stop = int(np.argmax(np.abs(u_a) < 1e-3))
    assert abs(u_a[k_stop]) < 1e-3
    # The stop (measured 1.4e-4 from the prediction): 1 % covers the variation of F_n (the centripetal term,
    # ~4 % of a_grav, enters through its mean) and the damped normal oscillation at the start (its mean force
    # is M a_grav by impulse balance), and is far below the 2/7 that a wrong sliding response 7/2 f/M gives.
    assert (k_stop + 1) * dt == pytest.approx(t_pred, rel=0.01)
    # Never reverses: a Coulomb force without regularisation would overshoot by (7/2) k_f F_n/M dt ~ 2.5e-3 v0
    # each step; 1e-6 is far below that and above the residual ~1e-9 driven by the decaying normal motion.
    assert u_a.min() > -1e-6
    # Settled: 50 steps (10 tau_stop) after the stop the residual is < 1e-6 v0 and, where above 1e-7 v0, keeps
    # its sign from step to step (no chatter).
    tail = u_a[k_stop + 50 :]
    assert len(tail) > 50
    assert np.abs(tail).max() < 1e-6
    big = np.abs(tail) > 1e-7
    flips = np.sign(tail[1:]) != np.sign(tail[:-1])
    assert not np.any(flips & big[1:] & big[:-1])
    # The spins took up angular momentum (without friction they would stay zero).
    _, _, l_spin = momenta(sim)
    assert float(np.linalg.norm(l_spin)) > 0.1 * l_scale
    # The pair is held by self-gravity, refreshed every step with the linear expansion F + dF/dt (t - t0): the
    # expanded force is not exactly central within a step, so angular momentum drifts at second order in the
    # step (measured 1.07e-9, 2.7e-10 and 6.7e-11 at 50, 100 and 200 steps per impact); friction itself
    # conserves it exactly (test_oblique_impact_conserves_momentum_and_angular_momentum).
    assert max(l_err) <= 2e-9
