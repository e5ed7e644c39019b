"""Hard contact cases of the force method: stiff springs (omega0/Omega = 3200), strong dissipation and
resting contacts (eps_n = 0.1, the Bridges floor, a gravitationally bound pair against eq. (29)), and a
mass ratio of 1000 (radii 0.5 and 5 m).

Each case has a preset scene in config/scenes/ (stiff_springs, strong_dissipation, mass_ratio_1000); the
scenes here are built from those presets, so a preset that stops loading or validating fails here too.
Two-body cases run in frame "inertial" (free space) unless the tidal field is the point; the two-body
helpers come from two_body.py and the free-flight impact locator from test_impacts.py (head-on restitution,
duration, Bridges law at 3200 and the free-space momentum of the 0.5/5 m pair are proved there and not
repeated). Every number asserted is derived independently of the core (closed forms, the equilibrium of
the spring against gravity and tide, an ODE integration); tolerances are justified where they are set.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest
import yaml
from scipy.integrate import solve_ivp
from two_body import (
    V_IMPACT,
    free_scene,
    impact,
    oblique_ode,
    pair_state,
    peak_overlap,
    run_through_impact,
    sphere_masses,
)

import ringsim
from ringsim import Gravity, Scene, Simulation

SCENES = Path(__file__).resolve().parents[1] / "config" / "scenes"
EPS64 = float(np.finfo(float).eps)  # 2.2e-16


def preset(name: str) -> Scene:
    """A preset scene file, loaded the way `ringsim run --scene config/scenes/<name>.yaml` loads it."""
    return Scene.from_dict(yaml.safe_load((SCENES / f"{name}.yaml").read_text(encoding="utf-8")) or {})


def bridges_peak(v: float, omega0: float) -> float:
    """Peak overlap (m) of a free two-body impact at normal speed v under the Bridges law: the clipped
    dashpot's analytic maximum xi_max(g) v/omega0 (test_impacts.peak_overlap)."""
    return peak_overlap(ringsim.damping_for_restitution(ringsim.bridges_eps(v))) * v / omega0


# ---------------------------------------------------------------------------------------------------------
# 0. The presets are what their headers say.


def test_presets_are_the_standard_scene_with_one_change() -> None:
    """Each preset differs from Scene.standard() only in what it is for, and validates (eq. (11) included):
    the stiff one has 8x the steps per orbit of the standard one (the step scales with 1/omega0 at 50 steps
    per impact); the mass-ratio one spans radii 0.5-5 m (masses 1000:1) with r_grav inside eq. (11)."""
    standard = Scene.standard()
    stiff = preset("stiff_springs")
    assert stiff.as_dict() == standard.with_values({"impacts.omega0_over_omega": 3200.0}).as_dict()
    assert stiff.derived["steps_per_orbit"] == 8 * standard.derived["steps_per_orbit"]
    assert stiff.derived["dt"] * stiff.derived["omega0"] == pytest.approx(math.pi / 50.0, rel=1e-9)

    strong = preset("strong_dissipation")
    expected = standard.with_values({"impacts.restitution": "constant", "impacts.eps_n": 0.1})
    assert strong.as_dict() == expected.as_dict()
    strong.validate()

    ratio = preset("mass_ratio_1000")
    assert ratio.sizes.law == "power_law" and (ratio.sizes.r_min, ratio.sizes.r_max, ratio.sizes.q) == (0.5, 5.0, 3.0)
    assert (ratio.sizes.r_max / ratio.sizes.r_min) ** 3 == pytest.approx(1000.0, rel=1e-12)
    for seed in (0, 1, 2):  # eq. (11) for the drawn radii of several seeds, not only the default one
        d = ratio.with_values({"seed": seed}).derived
        assert d["D_clump"] < ratio.gravity.r_grav < min(d["L"] / 2.0, d["L"] - d["D_clump"])


# ---------------------------------------------------------------------------------------------------------
# 1. Stiff springs, omega0/Omega = 3200.

STIFF = 3200.0


@pytest.mark.parametrize(
    ("restitution", "speed", "b_over_reach"),
    [
        ("constant", V_IMPACT, 0.0),
        ("constant", V_IMPACT, 0.4),
        ("bridges", 2e-4, 0.0),
        ("bridges", 2e-4, 0.4),
        ("bridges", 1e-3, 0.4),
        ("bridges", 5e-2, 0.0),
        ("bridges", 5e-2, 0.4),
    ],
)
def test_stiff_unequal_pair_restitution(restitution: str, speed: float, b_over_reach: float) -> None:
    """At omega0/Omega = 3200 (dt 8x smaller than at 400) the 0.5 m / 5 m pair (mass ratio 1000) realises
    the target eps_n within 1 % head-on, and the independent 2-D integration of the same central force
    (test_impacts.oblique_ode) within 1e-3 when oblique, for constant eps_n = 0.5 and the Bridges law on its
    power-law branch and its floor. A code that did not scale the step with omega0 (6 steps per impact at
    the standard step), or whose contact frequency for a 1000:1 pair were not omega0 (a spring per particle
    mass instead of k = M omega0^2 changes the duration, checked against the 2-D integration), would miss
    these by far more. (test_impacts covers equal spheres at 3200 and this pair at 400.)"""
    radii = (0.5, 5.0)
    scene = free_scene(STIFF, restitution=restitution, eps_n=0.5, tau=1e-3)
    omega0 = scene.derived["omega0"]
    reach = sum(radii)
    hit = impact(scene, radii=radii, speed=speed, b=b_over_reach * reach)
    assert hit.sim.counters["impacts"] == 1
    target = 0.5 if restitution == "constant" else ringsim.bridges_eps(hit.vn_in)
    if b_over_reach == 0.0:
        # 1 % is the brief's bound; the RK4 error at 50 steps per impact is ~1e-4 (measured <= 9e-5).
        assert hit.eps == pytest.approx(target, rel=1e-2)
    else:
        # Oblique, the normal turns during contact by ~v_t T/(r1 + r2): the realised eps departs from the 1-D
        # target by O(xi/(r1 + r2)), 2.3 % at 0.05 m/s, a property of the model that the 2-D integration
        # shares; against it only the RK4 error remains (measured <= 1.2e-4 in eps, 3e-5 in duration), so 1e-3.
        gamma = ringsim.damping_for_restitution(target) * omega0
        eps_2d, duration_2d = oblique_ode(omega0, gamma, reach, hit.c_in, hit.v_in)
        assert hit.eps == pytest.approx(eps_2d, rel=1e-3)
        assert hit.duration == pytest.approx(duration_2d, rel=1e-3)


def strip_particles(n: int, side: float, half_width: float, half_height: float, seed: int) -> np.ndarray:
    """n non-overlapping unit spheres uniform in |x| < half_width, |z| < half_height and the whole periodic
    y range of a box of the given side (random sequential addition)."""
    rng = np.random.default_rng(seed)
    pos = np.empty((0, 3))
    while len(pos) < n:
        p = np.array(
            [
                rng.uniform(-half_width, half_width),
                rng.uniform(-side / 2, side / 2),
                rng.uniform(-half_height, half_height),
            ]
        )
        d = pos - p
        d[:, 1] -= side * np.round(d[:, 1] / side)
        if len(pos) == 0 or (d * d).sum(axis=1).min() > 4.0 * (1.0 + 1e-6):
            pos = np.vstack([pos, p])
    return pos


def elastic_energy_error(
    omega0_over_omega: float, seed: int, integrator: str = "rk4_onset"
) -> tuple[float, int, float]:
    """One elastic (eps_n = 1), gravity-free shearing-box run of 0.1 orbit in frame "hill": 150 unit spheres
    in the central half of the box in x (local tau ~ 0.5), dispersion 2 r Omega about the shear flow.

    Returns (max over 50 sample times of |E(t) - E(0)| / sum of impact energies, impacts, the smallest gap
    in m between a particle centre and an x edge of the box at the samples).
    E is the energy integral (A.1) plus the spring energy 1/2 M omega0^2 xi^2 stored in the overlaps at that
    moment, computed here from the positions; the sample times are the same physical times at every
    stiffness. Impact energies are 1/2 M v_n^2 at each onset (from the impact log)."""
    n, tau = 150, 0.25
    scene = Scene(
        n_particles=n,
        tau=tau,
        frame="hill",
        gravity=Gravity(law="none"),
        impacts=ringsim.Impacts(omega0_over_omega=omega0_over_omega, restitution="constant", eps_n=1.0),
        integrator=integrator,
    )
    d = scene.derived
    side, omega, omega0 = d["L"], d["Omega"], d["omega0"]
    pos = strip_particles(n, side, side / 4.0, 2.0, seed)
    rng = np.random.default_rng(1000 + seed)
    vel = 2.0 * omega * rng.standard_normal((n, 3))
    vel[:, 1] -= 1.5 * omega * pos[:, 0]
    sim = Simulation(scene, positions=pos, velocities=vel, radii=np.ones(n))
    m = sim.masses
    iu = np.triu_indices(n, 1)
    reduced = (m[:, None] * m[None, :] / (m[:, None] + m[None, :]))[iu]

    def total_energy() -> float:
        p = sim.positions
        dd = p[:, None, :] - p[None, :, :]
        dd[..., 1] -= side * np.round(dd[..., 1] / side)  # y is plainly periodic; no x images (checked)
        xi = np.clip(2.0 - np.sqrt((dd * dd).sum(axis=-1))[iu], 0.0, None)
        return sim.energy() + 0.5 * omega0**2 * float((reduced * xi * xi).sum())

    e0 = total_energy()
    samples, steps = 50, round(0.1 * d["steps_per_orbit"])
    assert steps % samples == 0
    errors, x_max = [], 0.0
    for _ in range(samples):
        sim.advance(steps // samples)
        errors.append(total_energy() - e0)
        x_max = max(x_max, float(np.abs(sim.positions[:, 0]).max()))
    onsets = sim.drain_impacts()
    i, j, v_n = onsets.i, onsets.j, onsets.speed
    e_impacts = float((0.5 * m[i] * m[j] / (m[i] + m[j]) * v_n**2).sum())
    return float(np.abs(errors).max()) / e_impacts, len(v_n), side / 2.0 - x_max


@pytest.mark.parametrize("integrator", ("rk4_split", "rk4_onset"))
def test_stiff_springs_energy_bookkeeping(integrator: str) -> None:
    """Elastic impacts in a Hill-frame box without gravity or boundary crossings conserve the energy integral
    (A.1) plus the spring energy stored in the current overlaps; its error at omega0/Omega = 3200 does not
    grow over that at 400 for the same initial states, and both are small.

    Why this measure: gravity's r_grav cut-off and x-boundary crossings (the image's vy shift) change (A.1)
    for physical reasons, so both are excluded (no gravity; every particle stays > 2 r from the x edges, so
    no crossing and no contact through an x image); the core does not report dissipated energy, so the
    impacts are elastic and the only missing term is the spring energy, computed here from the positions.
    What remains is integration error. At a fixed 50 steps per impact a stiffer spring has the same
    omega0 dt. rk4_split takes an elastic onset's step whole (nothing jumps), so its errors at touch and
    separation cancel by time symmetry and what remains is the oblique-impact error, which scales with the
    overlap over the radius (~v/(omega0 r)) and so falls with stiffness (free two-body oblique eps error:
    ~1e-4 at 400, ~1e-5 at 3200). rk4_onset's onsets are exact, which leaves the separation's plain-step error
    (~5e-5 of eps per impact, tests/test_impacts.py), the same at every stiffness. A naive code that did not
    scale dt with omega0, or whose contact search missed contacts over the 8x more steps, would show a
    growth of error with stiffness."""
    seeds = (0, 1, 2, 3)
    results = {w: [elastic_energy_error(w, s, integrator) for s in seeds] for w in (400.0, STIFF)}
    for w, rows in results.items():
        for err, impacts, edge_gap in rows:
            assert impacts > 50, w  # enough impacts to weigh (measured 77-102 per run)
            # >= 2 r from the x edges (measured >= 7.8 m; samples 96 s apart, motion ~0.1 m between them): no
            # crossing and no contact through an x image
            assert edge_gap > 2.0, (w, edge_gap)
            # Each impact errs by ~1e-4 of its energy or less (free two-body, above), with either sign; 1e-3
            # of the sum of impact energies would need every impact to err by 1e-3 the same way. Measured with
            # rk4_split 1.8e-5 to 2.7e-5 at 400, 3.3e-6 to 8.1e-6 at 3200 (9e-6 to 3.8e-5 and 3e-6 to 1.1e-5
            # over 16 seeds); with rk4_onset 1.1e-5 to 2.9e-5 at 400 and 1.2e-5 to 4.2e-5 at 3200 (8 seeds).
            assert err < 1e-3, (w, err)
    mean_400 = np.mean([r[0] for r in results[400.0]])
    mean_3200 = np.mean([r[0] for r in results[STIFF]])
    # The runs diverge (chaotic), so each error is a random walk over ~80 impacts. rk4_split: single-seed
    # ratios 3200/400 spread over 0.13-0.65 (16 seeds), 4-seed means over 0.22-0.47 (measured here 0.22), so
    # < 1 says "no growth with stiffness" with a margin of >= 2. rk4_onset: 4-seed means 2.28e-5 and 2.40e-5
    # (ratio 1.05; 1.12 over 8 seeds), so < 2 says the same, where the 8x more steps of a naive code would
    # multiply the error.
    assert mean_3200 < (1.0 if integrator == "rk4_split" else 2.0) * mean_400, (mean_3200, mean_400)


# ---------------------------------------------------------------------------------------------------------
# 2. Strong dissipation and resting contacts.


@pytest.mark.parametrize(
    ("restitution", "omega0_over_omega", "radii", "b", "speed"),
    [
        ("constant", STIFF, (0.5, 5.0), 2.0, V_IMPACT),  # eps 0.1, stiff, unequal, oblique
        ("bridges", 400.0, (1.0, 1.0), 0.0, 0.05),  # eps on the 0.25 floor, head-on
        ("bridges", STIFF, (0.5, 5.0), 2.0, 0.05),  # floor, stiff, unequal, oblique
    ],
)
def test_strong_dissipation_never_attracts(
    restitution: str, omega0_over_omega: float, radii: tuple[float, float], b: float, speed: float
) -> None:
    """Through a whole impact with eps_n = 0.1 (over-damped dashpot) or on the Bridges floor eps = 0.25, the
    normal relative acceleration from the contact, probed every step while the spheres overlap, is
    max(0, omega0^2 xi - 2 gamma v_n): never negative beyond rounding, although the unclipped dashpot would
    pull the pair together late in the contact (checked to happen, so the test has teeth). A naive
    F = k xi + beta xi_dot would glue the spheres at the end of every strongly damped impact. (test_impacts
    checks eps 0.1 at omega0/Omega = 400; here the stiff spring and the Bridges floor.)"""
    eps_n = 0.1 if restitution == "constant" else None  # the Bridges law sets its own
    scene = free_scene(omega0_over_omega, restitution=restitution, eps_n=eps_n, tau=1e-3)
    omega0 = scene.derived["omega0"]
    reach = sum(radii)
    rows: list[tuple[float, float]] = []
    gammas: list[float] = []

    def watch(sim: Simulation) -> None:
        p, u = sim.positions, sim.velocities
        r, v = p[0] - p[1], u[0] - u[1]
        dist = float(np.linalg.norm(r))
        if dist >= reach:
            return
        if not gammas:  # eps fixed at the onset from the approach speed: the design damping
            eps = 0.1 if restitution == "constant" else 0.25
            gammas.append(ringsim.damping_for_restitution(eps) * omega0)
        c = r / dist
        acc, _ = sim.probe_acceleration(frame=False, gravity=False)
        rows.append((float((acc[0] - acc[1]) @ c), omega0**2 * (reach - dist) - 2.0 * gammas[0] * float(v @ c)))

    if restitution == "bridges":  # really on the floor, at the normal approach speed of this impact parameter
        assert ringsim.bridges_eps(speed * math.sqrt(1.0 - (b / reach) ** 2)) == 0.25
    hit = impact(scene, radii=radii, speed=speed, b=b, on_step=watch)
    a_n, raw = np.array(rows).T
    scale = omega0 * speed  # m/s^2, the size of the contact's relative acceleration
    assert len(a_n) > 40  # the whole contact was watched (50-70 steps)
    assert a_n.min() >= -1e-14 * scale  # never attractive, up to rounding of ~1e-16 relative terms
    clipped = raw < 0.0
    assert clipped.sum() >= 3  # the unclipped dashpot would attract here
    assert np.all(np.abs(a_n[clipped]) <= 1e-14 * scale)  # clipped: exactly no force
    np.testing.assert_allclose(a_n[~clipped], raw[~clipped], rtol=1e-9, atol=1e-12 * scale)
    if b == 0.0:  # head-on: the realised eps is the floor's (RK4 error ~1e-4; brief's bound 1 %)
        assert hit.eps == pytest.approx(0.25, rel=1e-2)


def resting_overlap(omega0: float, omega: float, total_mass: float, reach: float, tide: bool) -> float:
    """Residual overlap xi (m) of a pair at rest in contact, radially aligned in the Hill frame (tide) or in
    free space: the spring balances mutual gravity minus the tidal-plus-centrifugal stretching.

    Relative motion along the line of centres (x), at rest in the rotating frame (synchronous rotation, so
    no Coriolis force): 0 = 3 Omega^2 d - A d + omega0^2 xi, with d = R - xi the centre distance and
    A = G (m1 + m2)/R^3 (gravity inside the contact distance is linear in d, G m m' d / R^3). Hence
    xi / R = (A - 3 Omega^2) / (omega0^2 + A - 3 Omega^2). With G (m1 + m2) = 3 Omega^2 R_Hill^3 (eq. 5),
    A = 3 Omega^2 r_p^-3, so xi/R ~ 3 (omega0/Omega)^-2 (r_p^-3 - 1): eq. (29) without the tide's -1."""
    a = ringsim.G * total_mass / reach**3
    stretch = 3.0 * omega**2 if tide else 0.0
    return reach * (a - stretch) / (omega0**2 + a - stretch)


@pytest.mark.parametrize("omega0_over_omega", (400.0, STIFF))
def test_bound_pair_rests_with_eq29_overlap(omega0_over_omega: float) -> None:
    """Two 1 m spheres placed touching, radially aligned, rotating synchronously (at rest in the rotating
    frame; the pair's centre at x = 10 m moves with the shear flow there), at a = 160 000 km with gravity
    (r_p = 0.76 < 1: bound) and eps_n = 0.1, sink to the residual overlap of the spring against gravity and
    tide and rest there for 20 orbits: the mean overlap is the exact equilibrium (resting_overlap) within
    1e-5 and eq. (29) within a factor 2; every sample stays within 1e-3 of it (no drifting apart, no sinking
    in); no secular trend; the contact never breaks (one onset); the line of centres stays radial; the
    contact force is pure spring (no damping at rest) and never attractive.

    A naive code fails here if the tidal term is wrong (the tide is 44 % of the binding here: without it
    xi would be 1.8x larger), gravity inside the overlap departs from the linear law (1/d^2 there shifts xi
    by 1.3e-4 at 400, 13x the tolerance), the dashpot keeps acting at rest, the contact is lost when the pair
    crosses the periodic y boundary (8 times in 20 orbits, carried by the shear flow), or the gravity
    expansion feeds energy into a bound pair (it would drift apart or librate)."""
    scene = preset("strong_dissipation").with_values(
        {"a_km": 160_000.0, "n_particles": 2, "tau": 1e-4, "impacts.omega0_over_omega": omega0_over_omega}
    )
    d = scene.derived
    omega, omega0, side = d["Omega"], d["omega0"], d["L"]
    assert d["D_clump"] < scene.gravity.r_grav < min(side / 2, side - d["D_clump"])  # eq. (11), big box
    r_p = ringsim.r_p(scene.a_km)
    assert r_p == pytest.approx(d["r_p"], rel=1e-12) and r_p < 0.8  # bound, and (29) within 2 (below)
    x_c = 10.0
    pos = np.array([[x_c + 1.0, 0.0, 0.0], [x_c - 1.0, 0.0, 0.0]])  # touching: |d| = r1 + r2 exactly
    vel = np.zeros((2, 3))
    vel[:, 1] = -1.5 * omega * x_c  # rigid rotation at Omega: zero relative velocity in the rotating frame
    sim = Simulation(scene, positions=pos, velocities=vel, radii=np.ones(2))
    m = sim.masses
    reach = 2.0
    xi_exact = resting_overlap(omega0, omega, float(m.sum()), reach, tide=True)
    xi_29 = reach * 3.0 * omega0_over_omega**-2 * r_p**-3
    # xi_exact/xi_29 = 1 - r_p^3 = 0.558 here: (29) is the order of magnitude, within a factor 2.
    assert 0.5 < xi_exact / xi_29 < 2.0

    per_orbit = d["steps_per_orbit"]
    sim.advance(per_orbit // 10)  # settle: the over-damped spring relaxes in ~10/omega0 (<< 0.1 orbit)
    rows = []
    for _ in range(400):  # 20 orbits, sampled every 0.05 orbit
        sim.advance(per_orbit // 20)
        p, u = sim.positions, sim.velocities
        r = p[0] - p[1]
        r[1] -= side * np.round(r[1] / side)
        dist = float(np.linalg.norm(r))
        c = r / dist
        a_contact, _ = sim.probe_acceleration(frame=False, gravity=False)
        a_total, _ = sim.probe_acceleration()
        rows.append(
            (
                sim.orbits,
                reach - dist,
                math.atan2(r[1], r[0]),
                float((a_contact[0] - a_contact[1]) @ c),
                float(np.abs(a_total[0] - a_total[1]).max()),
                float(p[:, 0] @ m) / float(m.sum()),
                float(p[0, 1]),
                float((u[0] - u[1]) @ c),
            )
        )
    orbits, xi, angle, a_n, a_rel, x_mid, y_0, v_n = np.array(rows).T
    # Carried along -y at 1.5 Omega x_c (94 m per orbit) it crosses the periodic y boundary of the 251 m box
    # 8 times in 20.1 orbits (each a jump of +L between samples 4.7 m apart), keeping its contact throughout.
    assert int((np.diff(y_0) > side / 2).sum()) >= 7
    assert sim.counters["impacts"] == 1  # one contact, never broken in 20 orbits
    assert np.all(np.isfinite(sim.positions)) and np.all(np.isfinite(sim.velocities))
    # Exact equilibrium: the discrete RK4 map has the same fixed point (zero velocity, zero acceleration).
    # What moves the overlap is a libration of the pair about radial at sqrt(3) Omega, excited by the
    # Coriolis force while it settled (tangential speed ~2 Omega xi); its Coriolis push 2 Omega v_t on the
    # spring changes xi by ~4 (Omega/omega0)^2 = 2.5e-5 relative at 400, 3.9e-7 at 3200 (measured the same),
    # and averages out over 35 libration periods (measured mean 2e-7 off at 400, 2e-8 at 3200). Mean within
    # 1e-5, every sample within 1e-3.
    assert xi.mean() == pytest.approx(xi_exact, rel=1e-5)
    assert np.all(np.abs(xi / xi_exact - 1.0) < 1e-3)  # never separating (xi > 0: d < r1 + r2), never sinking
    assert 0.5 < xi.mean() / xi_29 < 2.0  # eq. (29) as the paper's order of magnitude
    trend = np.polyfit(orbits, xi, 1)[0] * (orbits[-1] - orbits[0])  # m over the 20 orbits
    assert abs(trend) < 1e-5 * xi_exact  # measured <= 1.3e-7 relative
    assert np.abs(angle).max() < 1e-3  # radially aligned (libration measured 2.7e-5 rad at 400)
    assert np.abs(x_mid - x_c).max() < 1e-6  # the centre stays on its circular orbit (measured ~1e-11 m)
    # At rest along the line of centres: the libration's breathing (2.5e-5 xi at sqrt(3) Omega) moves at
    # 2.5e-5 sqrt(3) Omega/omega0 = 1.1e-7 of the spring's own speed scale omega0 xi at 400 (measured 1.1e-7;
    # 4e-8 at 3200); a pair that kept bouncing (an undamped resting contact) would reach ~1.
    assert np.abs(v_n).max() < 1e-5 * omega0 * xi_exact
    # At rest the contact force is the spring alone, omega0^2 xi > 0 (relative acceleration), and it
    # balances gravity and tide: the total relative acceleration vanishes against it (measured 2.2e-5 at 400,
    # from the libration's Coriolis force; 3.4e-7 at 3200).
    np.testing.assert_allclose(a_n, omega0**2 * xi, rtol=1e-5)
    assert np.all(a_rel < 1e-3 * omega0**2 * xi_exact)


# ---------------------------------------------------------------------------------------------------------
# 3. Mass ratio 1000 (radii 0.5 and 5 m).

SMALL, LARGE = 0.5, 5.0


def mass_ratio_pair_scene(**values: object) -> Scene:
    """The mass_ratio_1000 preset as a free-space pair (frame inertial) in a 281 m box with its gravity on
    (r_grav 35 m inside eq. (11): D_clump = 11.9 m for the pair)."""
    scene = preset("mass_ratio_1000").with_values({"n_particles": 2, "tau": 1e-3, "frame": "inertial", **values})
    d = scene.derived
    assert d["D_clump"] < scene.gravity.r_grav < min(d["L"] / 2, d["L"] - d["D_clump"])
    return scene


def flight_gap(speed: float | npt.NDArray[np.float64], total_mass: float) -> npt.NDArray[np.float64]:
    """The widest gap (m) between a 0.5 m and a 5 m sphere whose free flight in their mutual gravity starts or ends
    at contact with normal relative speed `speed` (m/s): energy conservation of the radial two-body orbit."""
    gm, reach = ringsim.G * total_mass, SMALL + LARGE
    return np.asarray(1.0 / (1.0 / reach - 0.5 * np.asarray(speed) ** 2 / gm) - reach)


@pytest.mark.parametrize("stepping", ("paper", "fast"))
@pytest.mark.parametrize("drop", (0.3, 3.0))
def test_small_chattering_on_large_is_one_impact(drop: float, stepping: str) -> None:
    """A 0.5 m sphere dropped from rest onto a 5 m one (mutual gravity, Bridges eps_n, free space) bounces ever
    lower and, below v_c = 0.0077 cm/s where eps_n = 1, keeps bouncing at ~3 mm: hundreds of contact onsets in two
    orbits. Each rebound leaves the pair bound (negative Hill energy; escape speed 3.4 mm/s against rebounds below
    1 mm/s), so the onsets make one impact, plus one for each bounce higher than half the small radius (0.25 m):
    none from a 0.3 m drop (first bounce 0.09 m), one from a 3 m drop (0.44 m, then 0.12 m). The logged widest gaps
    are the bounce heights that energy conservation gives from the next onset's speed (flight_gap) within 1e-3 in
    paper mode (sampled every step; measured 2e-4), 3e-2 in fast mode (where the pair is free, at its fast steps'
    starts; measured 2e-2); a resumed run logs the same onsets."""
    scene = mass_ratio_pair_scene(stepping=stepping)
    radii = np.array([SMALL, LARGE])
    direction = np.array([2.0, 1.0, 2.0]) / 3.0
    pos, vel, m = pair_state(radii, (SMALL + LARGE + drop) * direction, np.zeros(3))
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii)
    per_orbit = scene.derived["steps_per_orbit"]
    sim.advance(per_orbit)
    resumed = Simulation(scene, positions=pos, velocities=vel, radii=radii)
    resumed.restore(sim.checkpoint())
    for s in (sim, resumed):
        s.advance(per_orbit)
    log, again = sim.drain_impacts(), resumed.drain_impacts()
    for a, b in zip(log, again, strict=True):
        assert np.array_equal(a, b)
    c = sim.counters
    assert c["contacts"] > 100 and c["contacts"] == len(log.i)  # measured 430 onsets from the 0.3 m drop
    np.testing.assert_allclose(log.speed[0], math.sqrt(2 * ringsim.G * m.sum() * (1 / 5.5 - 1 / (5.5 + drop))), 1e-3)
    heights = flight_gap(log.speed[1:], float(m.sum()))  # the flight before each later onset
    high = heights > ringsim._core.IMPACT_CAPTURE_GAP * SMALL
    assert int(high.sum()) == (0 if drop < 1.0 else 1) and not high[int(high.sum()) :].any()  # only the first
    assert c["impacts"] == 1 + int(high.sum()) and np.array_equal(log.impact[1:], high) and log.impact[0]
    assert np.isinf(log.gap[0]) and np.all(np.isinf(log.gap[1:][high]))  # the drop; gaps beyond the limit
    rtol = 1e-3 if stepping == "paper" else 3e-2  # fast mode: a free pair's gap seen where its steps begin
    np.testing.assert_allclose(log.gap[1:][~high][:50], heights[~high][:50], rtol=rtol)


def test_small_rests_on_large_conserving_momentum() -> None:
    """A 0.5 m sphere placed touching a 5 m one (mass ratio 1000) at rest in free space with their mutual
    gravity, eps_n = 0.5, sinks to the equilibrium overlap omega0^2 xi = A d (A = G (m1 + m2)/R^3) and
    rests there for 2 orbits: overlap = exact within 1e-6, far below 5 % of the small radius, and the
    total momentum stays zero to rounding at every sample. A spring built on the total or the larger mass
    instead of the reduced one would make the overlap ~1000x smaller; springs per particle (F_i = m_i
    omega0^2 xi on each) would not be equal and opposite and the momentum would drift by ~m_large omega0^2
    xi dt = 0.6 kg m/s per step, 1e12 times the bound below."""
    scene = mass_ratio_pair_scene(**{"impacts.restitution": "constant", "impacts.eps_n": 0.5})
    d = scene.derived
    omega0 = d["omega0"]
    radii = np.array([SMALL, LARGE])
    reach = SMALL + LARGE
    direction = np.array([2.0, 1.0, 2.0]) / 3.0  # a generic direction: no symmetry helps
    pos, vel, m = pair_state(radii, reach * (1.0 + 1e-12) * direction, np.zeros(3))
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii)
    assert m[1] / m[0] == pytest.approx(1000.0, rel=1e-12)
    p_start = (sim.masses[:, None] * sim.velocities).sum(axis=0)
    xi_exact = resting_overlap(omega0, d["Omega"], float(m.sum()), reach, tide=False)
    weight = ringsim.G * m[0] * m[1] / reach**2  # N, the contact force at rest (to xi/R = 7e-5)
    per_orbit = d["steps_per_orbit"]
    sim.advance(per_orbit // 10)  # settle: the dashpot damps at gamma = 0.26 omega0 (e-folds in 75 s)
    drift, overlaps, momentum_sum = [], [], 0.0
    for _ in range(40):
        sim.advance(per_orbit // 20)
        p, u = sim.positions, sim.velocities
        overlaps.append(reach - float(np.linalg.norm(p[0] - p[1])))
        drift.append(float(np.abs((sim.masses[:, None] * u).sum(axis=0) - p_start).max()))
        momentum_sum = max(momentum_sum, float((sim.masses * np.abs(u).max(axis=1)).sum()))
    overlaps_a = np.array(overlaps)
    assert sim.counters["impacts"] == 1
    # Static equilibrium: the fixed point of the RK4 map; the settling has decayed by e^-90 at the first
    # sample and
    # xi = R - d rounds at ~1e-15 m of 3.8e-4 m (measured 1e-12 relative). 1e-6.
    np.testing.assert_allclose(overlaps_a, xi_exact, rtol=1e-6)
    assert overlaps_a.max() < 0.05 * SMALL  # brief's bound; measured 3.8e-4 m = 7.6e-4 of r_small
    assert sim.counters["max_overlap"] * reach < 0.05 * SMALL  # the deepest point of the settling too
    # Momentum: each step adds +F h/m_i to v_i and -F h/m_j to v_j for contact and gravity; m_i (F/m_i)
    # cancels m_j (F/m_j) to a few ulp of F h, and adding to v rounds at ulp(v). Worst case, linear in the
    # steps: n eps (8 F h + 2 sum m|v|). The real drift is a random walk far below it.
    steps = sim.counters["steps"]
    bound = steps * EPS64 * (8.0 * weight * d["dt"] + 2.0 * momentum_sum)
    assert max(drift) < bound, (max(drift), bound)


def infall_peak_ode(omega0: float, gamma: float, accel: float, reach: float, v_on: float) -> float:
    """Peak overlap (m) of a head-on contact with mutual gravity: xi'' = -max(0, omega0^2 xi + 2 gamma xi')
    + A (R - xi), xi(0) = 0, xi'(0) = v_on (gravity inside the contact distance is linear in the centre
    distance, A = G (m1 + m2)/R^3), integrated independently to the turning point xi' = 0."""

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -max(0.0, omega0**2 * y[0] + 2.0 * gamma * y[1]) + accel * (reach - y[0])]

    def turn(_t: float, y: np.ndarray) -> float:
        return y[1]

    turn.terminal = True
    turn.direction = -1.0
    sol = solve_ivp(rhs, (0.0, 20.0 / omega0), [0.0, v_on], method="DOP853", rtol=1e-12, atol=1e-16, events=turn)
    assert sol.status == 1
    return float(sol.y_events[0][0][0])


@pytest.mark.parametrize(("case", "height"), [("from rest 0.5 m above", 0.5), ("at the escape speed", None)])
def test_small_falls_onto_large(case: str, height: float | None) -> None:
    """The 0.5 m sphere falls head-on onto the 5 m one under their gravity (free space, Bridges law): from
    rest 0.5 m above the surface (arrival ~1e-3 m/s, a typical ring impact speed) and parabolically from
    afar (arrival at the pair's escape speed 3.4e-3 m/s). The peak overlap, sampled at every step, is the
    independently integrated peak of the same model with gravity (infall_peak_ode) within 1 %, and total
    momentum is conserved to 1e-12 of the momentum exchanged. At ~1e-3 m/s the peak stays below 5 % of the
    small radius; at the escape speed it is 8.3 % of it at omega0/Omega = 400 (xi ~ v/omega0 does not
    shrink with the radius): asserted only against the model, and reported.

    A code that fixed the damping from anything but the onset speed, used another mass than the reduced one
    in k = M omega0^2, or dropped gravity during the contact (-1.9 % from rest) misses the 1 %."""
    scene = mass_ratio_pair_scene()
    d = scene.derived
    omega0 = d["omega0"]
    radii = np.array([SMALL, LARGE])
    reach = SMALL + LARGE
    gm = ringsim.G * float(sphere_masses(radii).sum())
    if height is not None:
        d0, v0 = reach + height, 0.0
    else:
        d0 = reach + 0.05  # parabolic: v^2 = 2 G M/d0 at d0, so it arrives at sqrt(2 G M / R)
        v0 = math.sqrt(2.0 * gm / d0)
    v_arrival = math.sqrt(v0 * v0 + 2.0 * gm * (1.0 / reach - 1.0 / d0))
    pos, vel, m = pair_state(radii, np.array([d0, 0.0, 0.0]), np.array([-v0, 0.0, 0.0]))
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii)
    p_start = (sim.masses[:, None] * sim.velocities).sum(axis=0)
    mu = m[0] * m[1] / m.sum()
    drift, overlaps = [], []

    def watch(s: Simulation) -> None:
        p, u = s.positions, s.velocities
        drift.append(float(np.abs((s.masses[:, None] * u).sum(axis=0) - p_start).max()))
        overlaps.append(reach - float(np.linalg.norm(p[0] - p[1])))

    run_through_impact(sim, watch, max_steps=5000)
    speeds = sim.drain_impacts().speed
    assert len(speeds) == 1
    v_on = float(speeds[0])
    # The onset speed is the energy-conserving arrival speed, up to the linear force expansion (21) over
    # Delta T = 48 s, which misses the curvature of the 1/d^2 force: ~(v Delta T/d)^2 ~ 1e-4 of it near
    # contact (measured 8e-5 relative in v from rest, where the fall takes 10 Delta T); 1e-3.
    assert v_on == pytest.approx(v_arrival, rel=1e-3)
    gamma = ringsim.damping_for_restitution(ringsim.bridges_eps(v_on)) * omega0
    expected = infall_peak_ode(omega0, gamma, gm / reach**3, reach, v_on)
    measured = max(max(overlaps), sim.counters["max_overlap"] * reach)
    # Sampling the peak at 50 steps per pi/omega0 lowers it by at most ~(pi/50)^2/2 = 0.2 %; RK4 ~1e-4.
    assert measured == pytest.approx(expected, rel=1e-2)
    assert measured <= expected * (1.0 + 1e-3)
    # Gravity deepens the free-space peak (bridges_peak) by ~A R/omega0^2 over xi, a few %: it is in.
    assert expected > bridges_peak(v_on, omega0)
    if height is not None:
        assert measured < 0.05 * SMALL  # measured 1.4e-2 m = 2.8 % of r_small
    # Forces are applied as +F/m_i and -F/m_j (contact and gravity), so momentum cancels to rounding:
    # ~1e-16 of mu v per step over <= 1000 steps.
    assert max(drift) < 1e-12 * mu * v_on


def test_mass_ratio_preset_short_run() -> None:
    """A quarter orbit of the mass_ratio_1000 preset (N = 500, radii 0.5-5 m, gravity, Bridges law) stays
    finite, and its deepest overlap over the smaller radius of the pair that made it (counters max_overlap_i
    and _j) is bounded by the two-body peak of that pair's fastest contact onset over the same radius:
    xi_max/r_small <= 1.02 bridges_peak(v_onset)/r_small. Gravity
    deepens a contact by ~A R/omega0^2 ~ 1e-3 of it for these sizes and the oblique geometry only lowers the
    peak, so a deeper overlap would mean a contact missed or resolved too late (e.g. a neighbour list whose
    reach ignored the 5 m particles), or a pile-up the force cannot hold.

    The overlap is not below 5 % of the small radius here: impacts at up to ~7e-3 m/s (the initial
    dispersion is 2 r_max Omega = 1.2e-3 m/s per axis for every size) overlap by ~v/omega0 whatever the
    radius: 0.071 m, 12.8 % of the 0.55 m sphere of the deepest pair, at omega0/Omega = 400."""
    scene = preset("mass_ratio_1000")
    d = scene.derived
    sim = Simulation(scene)
    chunk = d["steps_per_orbit"] // 40
    onsets: dict[tuple[int, int], float] = {}
    for _ in range(10):
        sim.advance(chunk)
        log = sim.drain_impacts()
        for a, b, v in zip(log.i, log.j, log.speed, strict=True):
            key = (min(int(a), int(b)), max(int(a), int(b)))
            onsets[key] = max(onsets.get(key, 0.0), float(v))
    assert np.all(np.isfinite(sim.positions)) and np.all(np.isfinite(sim.velocities))
    c = sim.counters
    i, j = int(c["max_overlap_i"]), int(c["max_overlap_j"])
    r_i, r_j = float(sim.radii[i]), float(sim.radii[j])
    xi = c["max_overlap"] * (r_i + r_j)
    v_pair = onsets[(min(i, j), max(i, j))]
    r_small = min(r_i, r_j)
    # Measured (seeds 0-2): xi/bridges_peak(v_pair) = 0.93-0.997; xi/r_small = 0.13-0.16 (0.128 here).
    assert xi / r_small <= 1.02 * bridges_peak(v_pair, d["omega0"]) / r_small
    assert xi <= 1.02 * bridges_peak(c["max_onset_speed"], d["omega0"])  # and by the fastest onset of all
    assert c["max_overlap"] < 0.1  # this early in the run; the run driver stops only beyond 0.25 of r_i + r_j
    assert c["impacts"] > 200  # the run did collide (measured 563)
