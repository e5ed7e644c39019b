"""Scenes: derived quantities against the paper, size distributions, determinism, refusal of bad input,
and a standard run that stays within its overlap budget."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats
from two_body import peak_overlap

import ringsim
from ringsim import Friction, Gravity, Impacts, Scene, Simulation, Sizes


def test_derived_quantities_reproduce_the_paper() -> None:
    """r_p at 137 000 and 146 000 km (Section 1, eq. 6), the μ = 1000 reduction (Section 2), Σ and L/λ_cr
    of the standard case (Sections 2-3): the paper quotes three digits, so ±1e-3 (±5e-3 for the rounded 0.69)."""
    assert ringsim.r_p(137_000) == pytest.approx(0.889, abs=1e-3)
    assert ringsim.r_p(146_000) == pytest.approx(0.835, abs=1e-3)
    # μ = m1/m2 = 1000 at equal density: r1/r2 = 10.
    ratio = ringsim.r_p(146_000, 10.0, 1.0) / ringsim.r_p(146_000, 1.0, 1.0)
    assert ratio == pytest.approx(0.69, abs=5e-3)
    d = Scene.standard(a_km=130_000).derived
    assert d["Sigma"] == pytest.approx(300.0, rel=1e-9)  # τ m/(π r²) = 0.25 · 3770 kg / π m²
    assert d["L_over_lambda_cr"] == pytest.approx(1.73, abs=5e-3)
    assert d["r_p"] == pytest.approx(ringsim.r_p(130_000), rel=1e-12)
    # Ω = sqrt(GM/a³), T_dur = π/ω0 = 1/800 orbit, dt = T_dur/50 = 1/40000 orbit, ΔT = 40 dt.
    assert d["Omega"] == pytest.approx(math.sqrt(ringsim.SATURN_GM / 1.3e8**3), rel=1e-14)
    assert d["impact_duration"] / d["period"] == pytest.approx(1 / 800, rel=1e-12)
    assert d["steps_per_orbit"] == 40_000
    assert d["steps_per_gravity"] == 40
    assert d["v_esc"] == pytest.approx(math.sqrt(2 * ringsim.G * 900 * 4 / 3 * math.pi), rel=1e-12)


def test_power_law_radii_and_exact_optical_depth() -> None:
    """Radii drawn from dN/dr ∝ r⁻³ on [0.5, 5] m pass a Kolmogorov-Smirnov test (p > 0.01 for a correct
    sampler fails one seed in a hundred; the seed is fixed), and the box side meets τ to 1e-12."""
    scene = Scene(
        n_particles=4000,
        sizes=Sizes(law="power_law", r_min=0.5, r_max=5.0, q=3.0),
        gravity=Gravity(law="none"),
    )
    sim = Simulation(scene)
    r = np.asarray(sim.radii)
    lo, hi = 0.5, 5.0

    def cdf(x: np.ndarray) -> np.ndarray:  # ∫ r⁻³ from lo, normalised
        return (lo**-2 - np.clip(x, lo, hi) ** -2) / (lo**-2 - hi**-2)

    assert stats.kstest(r, cdf).pvalue > 0.01
    assert r.min() >= lo and r.max() <= hi
    tau = np.sum(np.pi * r**2) / sim.derived["L"] ** 2
    assert abs(tau - 0.25) <= 1e-12
    assert np.allclose(sim.masses, 900 * 4 / 3 * np.pi * r**3, rtol=1e-14)
    # A steep law has many more small particles: the median sits near the analytic 0.5·sqrt(2/(1 + 0.01)).
    assert np.median(r) == pytest.approx(lo * math.sqrt(2 / (1 + (lo / hi) ** 2)), rel=0.03)


def test_initial_particles_do_not_overlap_and_follow_the_shear() -> None:
    """Random initial positions are overlap-free through the periodic images and velocities scatter about the
    shear flow ẏ = −(3/2)Ωx with the requested dispersion (500 samples per axis: ±15 % covers 3σ)."""
    scene = Scene(seed=11, tau=0.5, gravity=Gravity(law="none"))
    sim = Simulation(scene)
    p, v, r = np.asarray(sim.positions), np.asarray(sim.velocities), np.asarray(sim.radii)
    L, om = sim.derived["L"], sim.derived["Omega"]
    d = p[:, None, :] - p[None, :, :]
    n = np.round(d[..., 0] / L)
    d[..., 0] -= n * L
    d[..., 1] -= L * np.round(d[..., 1] / L)  # t = 0: no shear offset
    dist = np.sqrt((d**2).sum(-1)) + np.eye(len(r)) * 1e9
    assert (dist >= (r[:, None] + r[None, :]) * (1 - 1e-12)).all()
    u = v.copy()
    u[:, 1] += 1.5 * om * p[:, 0]
    c = sim.derived["c_init"]
    assert c == pytest.approx(2 * 1.0 * om, rel=1e-12)
    assert np.std(u, axis=0) == pytest.approx([c, c, c], rel=0.15)


def test_same_seed_is_bit_identical_and_other_seed_differs() -> None:
    """Determinism: the same scene and seed give bit-identical states after an orbit; another seed not."""
    scene = Scene(n_particles=120, tau=0.25, gravity=Gravity(r_grav=15.0), seed=5)
    runs = []
    for seed in (5, 5, 6):
        sim = Simulation(Scene(**{**scene.__dict__, "seed": seed}))
        sim.run(orbits=1)
        runs.append(np.concatenate([sim.positions, sim.velocities]).copy())
        assert sim.counters["impacts"] > 0
    assert np.array_equal(runs[0], runs[1])
    assert not np.allclose(runs[0], runs[2])


def test_a_standard_orbit_keeps_overlaps_to_the_impact_response() -> None:
    """The paper's standard case for one orbit at 130 000 km: the deepest overlap is the spring's response to the
    fastest impact (a free impact at that speed, within 10 %), so nothing sinks in or is caught late, and stays
    below 3 % of r_i + r_j.

    The cold start (Q ≈ 0.5) collapses into wakes and heats the layer to ~8 rΩ rms within the orbit; its fastest
    impacts reach ~30 rΩ, and at ω0/Ω = 400 an impact at v_n overlaps by ξ/(2r) ≈ 0.79 v_n/(800 rΩ): 2 % of
    r_i + r_j for 25 rΩ, 3 % for 38 rΩ. Without gravity the fastest impact is ~15 rΩ and the overlap ~1.2 %."""
    sim = Simulation(Scene.standard(a_km=130_000, seed=7))
    sim.run(orbits=1)
    c = sim.counters
    assert c["steps"] == 40_000
    assert c["gravity_refreshes"] == 1000
    assert c["impacts"] > 500
    v = c["max_onset_speed"]
    g = ringsim.damping_for_restitution(ringsim.bridges_eps(v))
    peak = peak_overlap(g) * v / sim.derived["omega0"] / 2.0  # ξ_max/(r_i + r_j), r_i + r_j = 2 m
    assert 0.9 * peak <= c["max_overlap"] <= 1.1 * peak
    assert c["max_overlap"] < 0.03
    assert np.isfinite(sim.positions).all()
    assert sim.orbits == pytest.approx(1.0, rel=1e-12)


BAD_SCENES = {
    "n_particles": dict(n_particles=1),
    "a_km": dict(a_km=-1.0),
    "density": dict(density=0.0),
    "tau": dict(tau=float("nan")),
    "seed": dict(seed=-3),
    "c_init": dict(c_init=-1e-4),
    "steps_per_impact": dict(steps_per_impact=5.0),
    "frame": dict(frame="rotating"),
    "integrator": dict(integrator="leapfrog"),
    "planet_gm": dict(planet_gm=-ringsim.SATURN_GM),
    "sizes.radius": dict(sizes=Sizes(radius=-1.0)),
    "sizes.r_max": dict(sizes=Sizes(law="power_law", r_min=5.0, r_max=0.5)),
    "sizes.law": dict(sizes=Sizes(law="lognormal")),
    "sizes.q": dict(sizes=Sizes(law="power_law", q=float("inf"))),
    "impacts.restitution": dict(impacts=Impacts(restitution="hertz")),
    "impacts.eps_n": dict(impacts=Impacts(restitution="constant", eps_n=1.5)),
    "impacts.v_c": dict(impacts=Impacts(v_c=0.0)),
    "impacts.floor": dict(impacts=Impacts(floor=-0.1)),
    "impacts.exponent": dict(impacts=Impacts(exponent=0.3)),
    "impacts.omega0_over_omega": dict(impacts=Impacts(omega0_over_omega=2.0)),
    "friction.k_f": dict(friction=Friction(law="coulomb", k_f=-0.1)),
    "gravity.r_grav": dict(gravity=Gravity(r_grav=45.0)),  # ≥ L/2 = 39.6 m: an aggregate would feel its own image
    "gravity.dt_orbits": dict(gravity=Gravity(dt_orbits=0.0)),
    "gravity.expansion": dict(gravity=Gravity(expansion="quadratic")),
    "tau ": dict(n_particles=2, tau=1.0),  # box too small for one image per contact
    "a_km ": dict(a_km="130000"),  # wrong type
    "gravity.law": dict(gravity=Gravity(law=1)),  # wrong type
}


@pytest.mark.parametrize("name", list(BAD_SCENES))
def test_invalid_scenes_are_refused_naming_the_parameter(name: str) -> None:
    """Each bad scene raises ValueError whose message names the parameter, before any simulation is built."""
    scene = Scene(**BAD_SCENES[name])
    with pytest.raises(ValueError, match=f"'{name.strip()}'"):
        Simulation(scene)
    with pytest.raises(ValueError, match=f"'{name.strip()}'"):
        _ = scene.derived


def test_bad_initial_particles_are_refused() -> None:
    """Overlapping, mis-shaped, non-finite or out-of-box initial particles are refused with ValueError."""
    scene = Scene(n_particles=2, tau=0.01, gravity=Gravity(law="none"))
    ok = dict(positions=[[0, 0, 0], [3, 0, 0]], velocities=np.zeros((2, 3)), radii=[1.0, 1.0])
    Simulation(scene, **ok)
    cases = {
        "overlap": dict(ok, positions=[[0, 0, 0], [1.5, 0, 0]]),
        "radii": dict(ok, radii=[1.0]),
        "velocities": dict(ok, velocities=[[0, 0, float("nan")], [0, 0, 0]]),
        "positions": dict(ok, positions=[[100.0, 0, 0], [3, 0, 0]]),
    }
    for what, kwargs in cases.items():
        with pytest.raises(ValueError, match="positions|radii|velocities"):
            Simulation(scene, **kwargs)
        assert what
    with pytest.raises(ValueError, match="orbits"):
        Simulation(scene, **ok).run(orbits=float("nan"))


def test_effects_switch_on_and_off() -> None:
    """A switched-off effect changes nothing else: friction enabled with k_f = 0 reproduces the friction-free
    run bit for bit (spins stay zero), and gravity off keeps the same step."""
    base = Scene(n_particles=100, tau=0.25, gravity=Gravity(law="none"), seed=2)
    a = Simulation(base)
    b = Simulation(Scene(**{**base.__dict__, "friction": Friction(law="coulomb", k_f=0.0)}))
    for sim in (a, b):
        sim.run(orbits=0.2)
    assert a.counters["impacts"] > 0
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.velocities, b.velocities)
    assert not np.any(b.spins)
    assert base.derived["dt"] == Scene().derived["dt"]
