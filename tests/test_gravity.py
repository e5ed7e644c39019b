"""Self-gravity of the shearing box: force and jerk against an independent NumPy reference, the jerk
against finite differences of the force, the energy integral (A.1) under the constant and linear force
expansions of Appendix A (including the paper's eq. (A.7) heating rate), and gravity switched off.

Conventions (see core/gravity.hpp, core/box.hpp): pairs interact through the nearest image, first in x
(the image at x + L is shifted by -s(t) in y and -1.5 Omega L in vy), then in y; pairs with r >= r_grav do
not interact; inside the contact distance R = r_i + r_j the force is linear, G m_i m_j r / R^3.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import pytest

import ringsim
from ringsim import Gravity, Scene, Simulation, Sizes

G = ringsim.G


# ----------------------------------------------------------------------------------------------------
# Independent NumPy reference
# ----------------------------------------------------------------------------------------------------


def shear_offset(t: float, omega: float, L: float) -> float:
    """y offset s(t) of the +L image, reduced to [-L/2, L/2)."""
    return float((1.5 * omega * L * t + 0.5 * L) % L - 0.5 * L)


def reference_gravity(pos, vel, radii, masses, L, omega, t, r_grav, image_velocity=True):
    """Acceleration and jerk of self-gravity by direct O(N^2) summation over all ordered pairs.

    Returns (acc, jerk, info) where info holds the boolean pair masks used (interacting, inside the
    contact distance, through an x image) so that tests can state their preconditions. image_velocity=False
    drops the vy shift of the x images (a deliberately wrong variant, to show the tests would notice)."""
    s = shear_offset(t, omega, L)
    shear_velocity = 1.5 * omega * L
    dx = pos[:, None, 0] - pos[None, :, 0]
    dy = pos[:, None, 1] - pos[None, :, 1]
    dz = pos[:, None, 2] - pos[None, :, 2]
    dvx = vel[:, None, 0] - vel[None, :, 0]
    dvy = vel[:, None, 1] - vel[None, :, 1]
    dvz = vel[:, None, 2] - vel[None, :, 2]
    # nearest image: first in x (with the shear shift of y and vy), then y to the nearest period
    n = (dx > 0.5 * L).astype(float) - (dx < -0.5 * L).astype(float)
    dx = dx - n * L
    dy = dy + n * s
    if image_velocity:
        dvy = dvy + n * shear_velocity
    dy = dy - L * np.round(dy / L)
    r2 = dx * dx + dy * dy + dz * dz
    reach = radii[:, None] + radii[None, :]
    inside = r2 < reach * reach
    interacting = (r2 < r_grav * r_grav) & ~np.eye(len(radii), dtype=bool)
    with np.errstate(divide="ignore"):
        inv_r3 = np.where(inside, 1.0 / reach**3, r2**-1.5)
    w = np.where(interacting, G * masses[None, :] * inv_r3, 0.0)  # a_i = -sum_j w_ij R_ij
    acc = -np.stack([(w * dx).sum(1), (w * dy).sum(1), (w * dz).sum(1)], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        radial = np.where(inside, 0.0, 3.0 * (dx * dvx + dy * dvy + dz * dvz) / r2)
    radial = np.where(interacting, radial, 0.0)
    jerk = -np.stack(
        [
            (w * (dvx - radial * dx)).sum(1),
            (w * (dvy - radial * dy)).sum(1),
            (w * (dvz - radial * dz)).sum(1),
        ],
        axis=1,
    )
    info = {"interacting": interacting, "inside": inside & interacting, "crossing": (n != 0) & interacting}
    return acc, jerk, info


def rel_error(got, want):
    """Largest per-component deviation relative to the rms (over particles) of |want|."""
    rms = np.sqrt(np.mean(np.sum(want**2, axis=1)))
    return float(np.max(np.abs(got - want)) / rms)


# ----------------------------------------------------------------------------------------------------
# Random many-particle states at a time with a large shear offset
# ----------------------------------------------------------------------------------------------------

SIZE_CASES = {
    "identical": dict(sizes=Sizes(law="identical", radius=1.0), tau=0.25),
    "power_law": dict(sizes=Sizes(law="power_law", r_min=0.5, r_max=5.0, q=3.0), tau=0.1),
}
N_RANDOM = 300
STEPS_BEFORE = 1500  # ~0.035 orbits: s(t)/L = 1.5 Omega dt STEPS_BEFORE ~ 0.35 at the standard dt


def scene_for(case: str, **gravity_overrides) -> Scene:
    """Standard scene with r_grav in the middle of the window of eq. (11) for the drawn radii."""
    kw = SIZE_CASES[case]
    probe = Scene(n_particles=N_RANDOM, seed=3, gravity=Gravity(law="none"), **kw)
    d = probe.derived
    lo, hi = d["D_clump"], min(0.5 * d["L"], d["L"] - d["D_clump"])
    assert lo < hi
    gravity: dict[str, Any] = dict(r_grav=0.5 * (lo + hi)) if gravity_overrides.get("law", "direct") == "direct" else {}
    gravity.update(gravity_overrides)
    return Scene(n_particles=N_RANDOM, seed=3, gravity=Gravity(**gravity), **kw)


@functools.cache
def random_state(case: str, side_over_r_grav: float | None = None, precision: str = "double"):
    """(sim, pos, vel): a simulation advanced to a time with |s(t)| ~ 0.35 L, its state then replaced by a
    random one: uniform in x, y over the box (so that many pairs interact through the shifted x images),
    Gaussian in z, velocities random about the shear flow, and particles 0 and 1 overlapping. R_grav: the
    middle of eq. (11)'s window, or L / side_over_r_grav."""
    scene = scene_for(case, precision=precision)
    if side_over_r_grav is not None:
        scene = scene_for(case, r_grav=scene.derived["L"] / side_over_r_grav, precision=precision)
    sim = Simulation(scene)
    sim.advance(STEPS_BEFORE)
    d = sim.derived
    L, omega = d["L"], d["Omega"]
    rng = np.random.default_rng(12345)
    n, radii = N_RANDOM, sim.radii
    pos = np.empty((n, 3))
    pos[:, :2] = rng.uniform(-0.5 * L, 0.5 * L, size=(n, 2))
    pos[:, 2] = rng.normal(0.0, 2.0 * radii.mean(), size=n)
    pos[1] = pos[0] + np.array([0.3, -0.2, 0.1]) * (radii[0] + radii[1])  # centre distance 0.37 R
    pos[:, :2] = np.clip(pos[:, :2], -0.5 * L, 0.5 * L * (1 - 1e-9))
    vel = rng.normal(0.0, d["c_init"], size=(n, 3))
    vel[:, 1] += -1.5 * omega * pos[:, 0]
    sim.set_state(pos, vel)
    np.testing.assert_array_equal(sim.positions, pos)  # nothing was wrapped
    return sim, pos.copy(), vel.copy()


# ----------------------------------------------------------------------------------------------------
# 1. Force and jerk against the NumPy reference
# ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("case", sorted(SIZE_CASES))
def test_force_and_jerk_match_numpy_reference(case):
    """C++ self-gravity (force and jerk, eq. A.5) equals an independent direct summation over nearest
    shearing-box images, with the r_grav cut-off and the linear rule inside overlapping spheres, for 300
    random particles (identical or power-law sizes) at a time with a large shear offset."""
    sim, pos, vel = random_state(case)
    d = sim.derived
    L, omega, t, r_grav = d["L"], d["Omega"], sim.time, sim.scene.gravity.r_grav
    s = shear_offset(t, omega, L)
    assert abs(s) > 0.25 * L  # the y shift of the images matters
    acc, jerk = sim.gravity_field()
    ref_acc, ref_jerk, info = reference_gravity(pos, vel, sim.radii, sim.masses, L, omega, t, r_grav)

    # preconditions: the state exercises every branch of the pair rule
    assert info["inside"][0, 1]  # the planted overlap
    assert info["crossing"].sum() > 1000  # many interacting pairs through an x image
    assert (~info["interacting"] & ~np.eye(N_RANDOM, dtype=bool)).any()  # the cut-off removes pairs

    # Both sum the same pair terms in double precision, in different orders; each term carries ~1e-16
    # relative rounding and the sum of |terms| of any particle is < 6 times the rms net acceleration here,
    # so they agree to ~1e-15 of the rms (measured 1.5e-15 for the force, 2.5e-15 for the jerk); 1e-12
    # leaves room for other compilers, while any wrong pair rule (image, cut-off, inside) shows at >1e-3.
    err_acc, err_jerk = rel_error(acc, ref_acc), rel_error(jerk, ref_jerk)
    assert err_acc <= 1e-12, err_acc
    assert err_jerk <= 1e-12, err_jerk

    # The comparison is sensitive to the image rule: dropping the shear offset s(t) of the x images, or
    # their velocity shift 1.5 Omega L, changes the answer by far more than the tolerance.
    no_shift_acc, _, _ = reference_gravity(pos, vel, sim.radii, sim.masses, L, omega, 0.0, r_grav)
    assert rel_error(acc, no_shift_acc) > 1e-3
    _, jerk_no_dvy, _ = reference_gravity(pos, vel, sim.radii, sim.masses, L, omega, t, r_grav, image_velocity=False)
    assert rel_error(jerk, jerk_no_dvy) > 1e-3

    # the probe's gravity term is the same field
    probe, _ = sim.probe_acceleration(frame=False, gravity=True, contacts=False)
    np.testing.assert_allclose(probe, acc, rtol=0, atol=1e-14 * np.abs(acc).max())


# Relative error allowed against the double-precision reference. Double: as in
# test_force_and_jerk_match_numpy_reference. Mixed (pair terms in single precision, positions relative to the box
# centre): measured 3.6e-6 (force) and 9e-6 (jerk) on these states; the bound is the 1e-4, ten times below
# what one pair missed or counted twice gives.
PAIR_ORDER_TOLERANCE = {"double": 1e-12, "mixed": 1e-4}


@pytest.mark.parametrize("precision", sorted(PAIR_ORDER_TOLERANCE))
@pytest.mark.parametrize("side_over_r_grav", [2.05, 2.9, 3.1, 4.0, 4.95])
def test_both_pair_orders_match_numpy_reference(side_over_r_grav, precision):
    """The pair loop's two orders (core/gravity.hpp: one strip by x where L < 3 R_grav, narrow strips by y
    elsewhere, whose runs follow R_grav's circle through the sheared x images) give the direct summation's
    force and jerk, from R_grav = L / 2.05 to the bottom of eq. (11)'s window (power-law sizes, N = 300), in double
    precision and in mixed, whose runs are padded to whole vectors (core/gravity_kernel.hpp)."""
    sim, pos, vel = random_state("power_law", side_over_r_grav, precision)
    d = sim.derived
    L, omega, t, r_grav = d["L"], d["Omega"], sim.time, sim.scene.gravity.r_grav
    assert abs(shear_offset(t, omega, L)) > 0.25 * L
    acc, jerk = sim.gravity_field()
    ref_acc, ref_jerk, info = reference_gravity(pos, vel, sim.radii, sim.masses, L, omega, t, r_grav)
    assert info["crossing"].sum() > 200  # pairs through an x image
    # the weakest single pair term here (two 0.5 m particles at R_grav) is ~1e-3 of the rms force, so one pair
    # missed or counted twice fails by far in either precision
    tolerance = PAIR_ORDER_TOLERANCE[precision]
    assert rel_error(acc, ref_acc) <= tolerance
    assert rel_error(jerk, ref_jerk) <= tolerance


@pytest.mark.parametrize("side_over_r_grav", [2.5, 3.5])
def test_field_of_a_running_simulation_equals_a_fresh_ones(side_over_r_grav):
    """Each refresh re-sorts the last refresh's row order by insertion (core/gravity.cpp) rather than from
    scratch: after 0.07 orbits of motion, wraps and changed places, the field a running simulation computes is
    bit for bit the one a new simulation computes from the same state (the rows' order is unique), in both
    pair orders (one strip by x, strips by y)."""
    scene = scene_for("identical")
    scene = scene_for("identical", r_grav=scene.derived["L"] / side_over_r_grav)
    running = Simulation(scene)
    first_order = np.lexsort((running.positions[:, 1], running.positions[:, 0]))
    running.advance(2 * STEPS_BEFORE)
    later_order = np.lexsort((running.positions[:, 1], running.positions[:, 0]))
    assert (first_order != later_order).sum() > 10  # particles did change places in x
    fresh = Simulation(scene)
    fresh.restore(running.checkpoint())  # the state and its time (the images' shear offset)
    for got, want in zip(running.gravity_field(), fresh.gravity_field(), strict=True):
        np.testing.assert_array_equal(got, want)


# ----------------------------------------------------------------------------------------------------
# 2. Jerk against finite differences of the force
# ----------------------------------------------------------------------------------------------------

H_FD = 0.01  # s; see test_jerk_is_time_derivative_of_reference_force for the error budget


@pytest.mark.parametrize("case", sorted(SIZE_CASES))
def test_jerk_is_time_derivative_of_reference_force(case):
    """The jerk (NumPy reference and C++) equals the central difference of the reference force along the
    straight-line motion R + V h at time t + h, so that the shear offset s(t) of the images moves too:
    this checks the velocity shift 1.5 Omega L of the images in the jerk of pairs across the x boundary."""
    sim, pos, vel = random_state(case)
    d = sim.derived
    L, omega, t, r_grav = d["L"], d["Omega"], sim.time, sim.scene.gravity.r_grav
    args = (sim.radii, sim.masses, L, omega)
    ref_acc, ref_jerk, info0 = reference_gravity(pos, vel, *args, t, r_grav)
    a_plus, _, info_p = reference_gravity(pos + H_FD * vel, vel, *args, t + H_FD, r_grav)
    a_minus, _, info_m = reference_gravity(pos - H_FD * vel, vel, *args, t - H_FD, r_grav)
    # precondition: no pair crosses the cut-off or the contact distance within +-h (the force would jump
    # or kink there and no finite difference could follow it)
    for key in ("interacting", "inside"):
        assert np.array_equal(info0[key], info_p[key]) and np.array_equal(info0[key], info_m[key])
    fd = (a_plus - a_minus) / (2 * H_FD)
    # Error budget of the central difference, relative to the rms jerk: truncation (h/tau)^2/6 with tau >~
    # 100 s the shortest time scale of a pair (r ~ 1 m, relative speed ~ 0.01 m/s across the boundary):
    # <~ 2e-9; rounding eps |a| / (h |jerk|) <~ 1e-16 * tau_max / h with tau_max ~ 1e4 s: ~ 1e-10.
    # 1e-6 (as asked) is thus a loose bound; a wrong term in the jerk gives O(1).
    err_ref, err_cpp = rel_error(ref_jerk, fd), rel_error(sim.gravity_field()[1], fd)
    assert err_ref <= 1e-6, err_ref
    assert err_cpp <= 1e-6, err_cpp


@pytest.mark.parametrize("case", sorted(SIZE_CASES))
def test_jerk_is_time_derivative_of_cpp_force(case):
    """C++ alone: for a cluster in the middle of the box (no pair reaches across the boundary), the C++
    jerk equals the central difference of the C++ force at positions R +- V h set at the same time."""
    sim = Simulation(scene_for(case))  # its own simulation: set_state below must not touch the shared one
    d = sim.derived
    L, omega, t, r_grav = d["L"], d["Omega"], sim.time, sim.scene.gravity.r_grav
    rng = np.random.default_rng(777)
    n = N_RANDOM
    pos = np.empty((n, 3))
    pos[:, :2] = rng.uniform(-0.24 * L, 0.24 * L, size=(n, 2))  # every |dx|, |dy| < L/2: no images
    pos[:, 2] = rng.normal(0.0, 2.0 * sim.radii.mean(), size=n)
    vel = rng.normal(0.0, d["c_init"], size=(n, 3))
    vel[:, 1] += -1.5 * omega * pos[:, 0]
    _, _, info = reference_gravity(pos, vel, sim.radii, sim.masses, L, omega, t, r_grav)
    assert not info["crossing"].any() and info["inside"].any() and info["interacting"].sum() > 1000
    fields = []
    for sign in (+1, -1, 0):
        sim.set_state(pos + sign * H_FD * vel, vel)
        fields.append(sim.gravity_field())
    fd = (fields[0][0] - fields[1][0]) / (2 * H_FD)
    # same budget as above (the time is fixed here, but no pair uses an image, so s(t) plays no part)
    err = rel_error(fields[2][1], fd)
    assert err <= 1e-6, err


# ----------------------------------------------------------------------------------------------------
# 3. Energy integral (A.1) with the gravity expansions of Appendix A
# ----------------------------------------------------------------------------------------------------

A_KM = 450_000.0  # far out, so that a 5 m body has a Hill radius of 29 m at density 900
DENSITY = 900.0
R_BIG, R_MOON = 5.0, 0.5
OMEGA = float(np.sqrt(ringsim.SATURN_GM / (A_KM * 1e3) ** 3))


def hill_radius(mass: float) -> float:
    return A_KM * 1e3 * (mass / (3.0 * ringsim.SATURN_GM / G)) ** (1.0 / 3.0)


def cluster(kind: str, sizes_in_hill: tuple[float, ...]):
    """Big body (radius 5 m) plus small moons (0.5 m) with the centre of mass at rest at the origin.

    kind "epicycle": moon k on the free retrograde epicycle x = A cos(phi), y = -2 A sin(phi) about the
    big body (guiding centre x = 0), amplitude A = sizes_in_hill[k] r_Hill.
    kind "circular": moon k on a near-circular retrograde orbit of radius d = sizes_in_hill[k] r_Hill,
    angular speed in the rotating frame w = Omega + sqrt(w_K^2 - Omega^2/2) (Kepler + Coriolis + the
    azimuthal mean of the tide)."""
    n = 1 + len(sizes_in_hill)
    radii = np.array([R_BIG] + [R_MOON] * (n - 1))
    masses = DENSITY * 4.0 / 3.0 * np.pi * radii**3
    r_hill = hill_radius(masses[0])
    pos, vel = np.zeros((n, 3)), np.zeros((n, 3))
    phases = 0.3 + 2 * np.pi * np.arange(n - 1) / (n - 1)
    for k, (size, phi) in enumerate(zip(sizes_in_hill, phases, strict=True), start=1):
        a = size * r_hill
        if kind == "epicycle":
            pos[k] = [a * np.cos(phi), -2 * a * np.sin(phi), 0.0]
            vel[k] = [-a * OMEGA * np.sin(phi), -2 * a * OMEGA * np.cos(phi), 0.0]
        else:
            w = OMEGA + np.sqrt(G * (masses[0] + masses[k]) / a**3 - 0.5 * OMEGA**2)
            pos[k] = [a * np.cos(phi), a * np.sin(phi), 0.0]
            vel[k] = [w * a * np.sin(phi), -w * a * np.cos(phi), 0.0]
    pos -= (masses[:, None] * pos).sum(0) / masses.sum()
    vel -= (masses[:, None] * vel).sum(0) / masses.sum()
    return pos, vel, radii, masses, r_hill


def energy_terms(pos, vel, masses):
    """(kinetic, tidal, pair potential) terms of (A.1) for an isolated cluster (all pairs), J."""
    kinetic = 0.5 * np.sum(masses * np.sum(vel**2, axis=1))
    tidal = np.sum(masses * (-1.5 * OMEGA**2 * pos[:, 0] ** 2 + 0.5 * OMEGA**2 * pos[:, 2] ** 2))
    iu = np.triu_indices(len(masses), 1)
    r = np.linalg.norm(pos[:, None] - pos[None, :], axis=2)[iu]
    potential = -np.sum(G * np.outer(masses, masses)[iu] / r)
    return kinetic, tidal, potential


@functools.cache
def energy_run(kind: str, sizes: tuple[float, ...], dt_orbits: float, expansion: str, orbits: float, samples: int):
    """Runs a cluster in frame "hill" and samples the energy integral, the geometry and sum_i m_i V_i.jerk_i.

    r_grav covers every pair with a margin and the box is so large that nobody gets near its boundary."""
    pos, vel, radii, masses, r_hill = cluster(kind, sizes)
    reach = (4.0 if kind == "epicycle" else 2.0) * max(sizes) * r_hill  # largest pair separation expected
    r_grav = 1.5 * reach
    L = 2.2 * r_grav
    tau = np.pi * np.sum(radii**2) / L**2
    scene = Scene(
        a_km=A_KM,
        n_particles=len(radii),
        density=DENSITY,
        tau=tau,
        frame="hill",
        gravity=Gravity(r_grav=r_grav, dt_orbits=dt_orbits, expansion=expansion),
    )
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii)
    np.testing.assert_allclose(sim.masses, masses, rtol=1e-14)
    d = sim.derived
    steps = int(round(orbits * d["period"] / d["dt"]))
    chunk = steps // samples
    assert chunk * samples == steps

    iu = np.triu_indices(len(radii), 1)

    def sample():
        p, v = sim.positions, sim.velocities
        sep = np.linalg.norm(p[:, None] - p[None, :], axis=2)[iu]
        gap = sep - (radii[:, None] + radii[None, :])[iu]
        _, jerk = sim.gravity_field()
        power = float(np.sum(masses[:, None] * v * jerk))  # sum_i m_i V_i . dF_i/dt / m_i
        speed = float(np.linalg.norm(v, axis=1).max())
        return sim.time, sim.energy(), power, sep.max(), gap.min(), np.abs(p[:, :2]).max(), speed

    rows = [sample()]
    terms0 = energy_terms(sim.positions, sim.velocities, masses)
    for _ in range(samples):
        sim.advance(chunk)
        rows.append(sample())
    t, energy, power, sep, gap, extent, speed = (np.array(c) for c in zip(*rows, strict=True))
    return dict(
        t=t,
        energy=energy,
        power=power,
        max_sep=sep.max(),
        min_gap=gap.min(),
        max_extent=extent.max(),
        max_speed=speed.max(),
        sample_dt=t[1] - t[0],
        terms0=terms0,
        r_grav=r_grav,
        L=L,
        r_hill=r_hill,
        impacts=sim.counters["impacts"],
        gravity_interval=dt_orbits * d["period"],
        binding=np.sum(G * masses[0] * masses[1:] / np.linalg.norm(pos[1:] - pos[0], axis=1)),
        # largest initial angular speed of a moon about the big body, rotating frame
        w_max=np.max(
            np.abs(np.cross(pos[1:] - pos[0], vel[1:] - vel[0])[:, 2]) / np.sum((pos[1:] - pos[0]) ** 2, axis=1)
        ),
    )


def check_clean(run):
    """No impact, every pair inside r_grav, nobody near the box boundary at or between samples."""
    assert run["impacts"] == 0
    assert run["min_gap"] > 0.0
    assert run["max_sep"] < run["r_grav"]
    assert run["max_extent"] + run["max_speed"] * run["sample_dt"] < 0.5 * run["L"]


# Epicycle cluster: moons on retrograde epicycles of amplitude 3.5, 4.5 and 5.5 r_Hill about the big
# body, i.e. the distant-retrograde-orbit family that passes within ~3.5 r_Hill of it twice per orbit.
EPICYCLES = (3.5, 4.5, 5.5)
DT_ORBITS = (0.004, 0.002, 0.001)


def epicycle_error(expansion: str, dt_orbits: float) -> float:
    """max_t |E(t) - E(0)| over 10 orbits, relative to |kinetic| + |tidal| + |potential| at t = 0."""
    run = energy_run("epicycle", EPICYCLES, dt_orbits, expansion, 10.0, 200)
    check_clean(run)
    scale = sum(abs(x) for x in run["terms0"])
    return float(np.abs(run["energy"] - run["energy"][0]).max() / scale)


def test_linear_expansion_conserves_energy_integral():
    """With the linear expansion F + dF/dt (t - t0) at dt_orbits = 0.001, the energy integral (A.1) of a
    gravitating cluster (big body and three moons on retrograde epicycles about it, no impacts, no boundary
    crossings) stays within 1e-6 of its size over 10 orbits; the constant expansion misses by >1e3 times."""
    err_linear = epicycle_error("linear", 0.001)
    err_constant = epicycle_error("constant", 0.001)
    # Normalisation: E0 here is the sum of a positive epicyclic part and the negative binding energy and
    # is not dominated by either, so |E0| is no natural scale; the sum of the magnitudes of the terms of
    # (A.1) is. The pair potential is 1.4 % of that sum here (the moons stay beyond ~3 r_Hill),
    # which is what lets 1e-6 be met: relative to the pair potential alone the linear-expansion error is
    # ~3e-5 ~ (Omega dT)^2, the size of the periodic dT^2 term of eq. (A.8). A jerk wrong by 0.1 % would
    # leave ~0.1 % of the constant-expansion error (~3e-3), i.e. ~3e-6, and fail.
    run = energy_run("epicycle", EPICYCLES, 0.001, "linear", 10.0, 200)
    assert abs(run["terms0"][2]) < 0.02 * sum(abs(x) for x in run["terms0"])  # as stated above
    assert err_linear <= 1e-6, err_linear
    assert err_constant > 1e3 * err_linear, (err_constant, err_linear)


def loglog_slope(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def test_energy_error_order_in_gravity_interval():
    """Over dt_orbits = 0.004, 0.002, 0.001 the energy error of the epicycle cluster scales as dT for the
    constant expansion (secular heating, eq. A.7) and as dT^2 for the linear one (eq. A.8)."""
    const = [epicycle_error("constant", dt) for dt in DT_ORBITS]
    linear = [epicycle_error("linear", dt) for dt in DT_ORBITS]
    slope_const, slope_linear = loglog_slope(DT_ORBITS, const), loglog_slope(DT_ORBITS, linear)
    # measured 0.99 and 2.10 (errors 1.25e-2, 6.3e-3, 3.2e-3 and 6.8e-6, 1.5e-6, 3.7e-7); the leading
    # terms, first order (A.7) and second order (A.8), give exactly 1 and 2
    assert 0.8 <= slope_const <= 1.3, (slope_const, const)
    assert 1.6 <= slope_linear <= 2.6, (slope_linear, linear)
    # the constant expansion's error is a secular input of energy (eq. A.7 is positive here)
    for dt in DT_ORBITS:
        run = energy_run("epicycle", EPICYCLES, dt, "constant", 10.0, 200)
        assert run["energy"][-1] - run["energy"][0] > 0.9 * np.abs(run["energy"] - run["energy"][0]).max()


# Moons on near-circular retrograde orbits well inside the Hill sphere (V.R ~ 0 about the big body).
CIRCULAR = (0.3, 0.45, 0.6)


@pytest.mark.parametrize(("dt_orbits", "orbits"), [(1e-4, 1.0), (4e-4, 0.25)])
def test_constant_expansion_heating_matches_eq_A7(dt_orbits, orbits):
    """Eq. (A.7): holding the force constant over each interval dT feeds energy in at the rate
    -(dT/2) sum_i m_i V_i . jerk_i, positive for moons circling a big body (V.R ~ 0): the measured change
    of the energy integral equals that rate integrated along the run. The linear expansion removes it."""
    run = energy_run("circular", CIRCULAR, dt_orbits, "constant", orbits, 400)
    check_clean(run)
    t, power = run["t"], run["power"]
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    predicted = -0.5 * run["gravity_interval"] * cumulative
    measured = run["energy"] - run["energy"][0]
    assert predicted[-1] > 0.05 * run["binding"]  # a large, positive input (~10 % of the binding energy)
    # (A.7) is the first term in dT. For uniform circular motion the next one, -(dT^2/3) int (A.dF/dt +
    # V.d2F/dt2 / 2) dt, vanishes (A is antiparallel to F and V perpendicular to d2F/dt2 = -w^2 F), leaving
    # relative corrections of order (w dT)^2, w the moons' angular speed in the rotating frame. Measured:
    # 3.8e-5 and 6.5e-4 of the input, in ratio 17 for a ratio 4 in dT, i.e. indeed quadratic. Bound:
    # 3 (w dT)^2 with the fastest moon's w = 11.5 Omega (1.6e-4 and 2.5e-3). The trapezoid rule over 400
    # samples adds ~2e-6.
    w_dt = run["w_max"] * run["gravity_interval"]
    tol = 3.0 * w_dt**2
    np.testing.assert_allclose(measured[1:], predicted[1:], rtol=0, atol=tol * predicted[-1])
    # Linear expansion, same start: its error is the dT^2 term (A.8), ~ (w dT)^2 / 24 x O(1) of the pair
    # energy for these somewhat eccentric orbits; measured 3.6e-6 and 3.6e-5 of the binding energy against
    # the bound (w dT)^2 = 5.2e-5 and 8.4e-4, while the constant expansion has put in ~0.1 of it.
    linear = energy_run("circular", CIRCULAR, dt_orbits, "linear", orbits, 400)
    check_clean(linear)
    assert np.abs(linear["energy"] - linear["energy"][0]).max() < w_dt**2 * run["binding"]


# ----------------------------------------------------------------------------------------------------
# 4. Gravity off
# ----------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("dt_orbits", [0.001, 0.0037])
def test_gravity_off_has_no_field_and_same_step(dt_orbits):
    """A scene with gravity disabled has a zero gravity field, no gravity work and no pair potential in
    its energy, and the same RK4 step (and steps per gravity interval) as the gravity-on scene."""
    on = scene_for("identical", dt_orbits=dt_orbits)
    off = scene_for("identical", dt_orbits=dt_orbits, law="none")
    d_on, d_off = on.derived, off.derived
    assert d_off["dt"] == d_on["dt"]
    assert d_off["steps_per_gravity"] == d_on["steps_per_gravity"]
    sim_on, sim_off = Simulation(on), Simulation(off)
    np.testing.assert_array_equal(sim_off.positions, sim_on.positions)  # same particles from the seed
    assert sim_off.derived["dt"] == sim_on.derived["dt"]
    acc_on, _ = sim_on.gravity_field()
    assert np.abs(acc_on).max() > 0  # the gravity-on scene does have a field
    sim_off.advance(3 * d_off["steps_per_gravity"])
    acc, jerk = sim_off.gravity_field()
    assert not acc.any() and not jerk.any()
    c = sim_off.counters
    assert c["gravity_pair_evaluations"] == 0 and c["gravity_refreshes"] == 0
    probe_with, _ = sim_off.probe_acceleration(gravity=True)
    probe_without, _ = sim_off.probe_acceleration(gravity=False)
    np.testing.assert_array_equal(probe_with, probe_without)
    p, v, m = sim_off.positions, sim_off.velocities, sim_off.masses
    omega = d_off["Omega"]
    expected = np.sum(m * (0.5 * np.sum(v**2, axis=1) - 1.5 * omega**2 * p[:, 0] ** 2 + 0.5 * omega**2 * p[:, 2] ** 2))
    assert sim_off.energy() == pytest.approx(expected, rel=1e-12)
