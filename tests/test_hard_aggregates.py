"""Hard cases of long-lived aggregates: their spin under the two gravity expansions (Karjalainen & Salo 2004,
Appendix A and Fig. 13), an aggregate straddling the shear-periodic boundary (issue case 6b) and a long-lived
aggregate (issue case 8).

The default tests start from a pre-assembled aggregate (ringsim.initial.packed_aggregate): identical 1 m ice
spheres (rho = 900 kg/m^3) on an fcc lattice cut to an ellipsoid with relative semi-axes (1.3, 1.0, 0.9), the
long axis radial, in synchronous rotation (at rest in the rotating frame) on the shear flow at its centre, with
friction k_f = 0.1 (the paper's Fig. 12-13 setting; the members' spins start co-rotating, (0, 0, Omega)). At
a = 180 000 km, r_p = 0.68 for a pair: self-gravity beats the tidal and centrifugal stresses comfortably, so the
small aggregate (N = 40-80) is strongly bound and nothing but numerics can take it apart. Springs
(omega0/Omega = 400), Bridges' restitution and the RK4 step are the standard ones; R_grav and the box side L
are chosen for eq. (11) at each N; gravity is refreshed every dT = 0.005 or 0.0025 orbits, the values of
Fig. 13. The contacts of the pre-assembled body start at rest (touching), so Bridges' law makes them elastic
(onset speed 2e-5 m/s < v_c); the spheres settle into the residual overlap of self-gravity within the first
hundredth of an orbit: xi/(r_i + r_j) = 3.3e-4 in the body's deepest contact (eq. (29) gives 6e-5 for a lone
pair; the weight of the body above a contact raises it, the paper's (D_clump/r)^2 scaling).

Libration theory used below (the rigid-body limit of Appendix A). A rigid body with principal moments
A < B < C (about the radial long axis x, the azimuthal y and the vertical z) in synchronous rotation librates
about the radial alignment under the tidal torque, theta'' = -3 Omega^2 (B - A)/C theta, so
omega_lib^2 = 3 Omega^2 (B - A)/C, B - A = sum m (x^2 - y^2); with friction the members co-rotate and C includes
their own (2/5) m r^2. theta is the long-axis angle from the radial direction and theta' = omega_z - Omega, so
eps^2 = (omega_z/Omega - 1)^2 + (omega_lib/Omega)^2 theta^2 = 2 E_lib/(C Omega^2) is the libration energy in
units of C Omega^2 / 2, a constant of the motion. In a rigid rotation V_ij = theta' z x R_ij, so V_ij . R_ij = 0
and eq. (A.7) (1/4 dT sum over i and j != i = 1/2 dT per pair) gives, for the constant force, an energy input
dE/dt = 1/2 dT theta'^2 S with S = sum over pairs G m_i m_j (R_x^2 + R_y^2)/max(r, r_i + r_j)^3 (the core's force
is linear inside contact, whose jerk is G m V/(r_i + r_j)^3). Averaged over a cycle <theta'^2> = E_lib/C, so
d ln(eps^2)/dt = dT S/(2 C): the libration grows exponentially at a rate proportional to dT (the paper's
instability time ~ 1/dT), while the linear expansion leaves only a periodic O(dT^2) error and a secular O(dT^3)
one, so eps^2 stays constant. These figures (omega_lib, the predicted rate) are computed here from the initial
particles, independently of the core.

Every test runs a few orbits (40 000 RK4 steps each at omega0/Omega = 400); the paper-length runs are marked
long (pytest --long).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import ringsim
from ringsim import Friction, Gravity, Scene, Simulation, Sizes
from ringsim.cli import load_scene
from ringsim.diagnostics.measures import Box, aggregate_properties, find_clumps
from ringsim.initial import friction_spins, into_box, packed_aggregate, tau_for_box_side

SCENES = Path(__file__).resolve().parents[1] / "config" / "scenes"

A_KM = 180_000.0  # km: r_p = 0.68, a strongly bound aggregate
RADIUS = 1.0  # m
K_F = 0.1
SHAPE = (1.3, 1.0, 0.9)  # relative semi-axes of the pre-assembled body, long axis radial

# The libration-growth runs: N = 80 in L = 64 m with R_grav = 30 m (D_clump = 10.2 m < 30 < min(32, 53.8)).
N_ROT, L_ROT, RG_ROT = 80, 64.0, 30.0
LIBRATION_SEED = 1.02  # omega_z/Omega at the start of the growth runs: a libration of eps = 0.02 (1.8 degrees)


# --------------------------------------------------------------------------------------------------------------------
# Building and sampling


def aggregate_scene(
    n: int,
    L: float,
    r_grav: float,
    *,
    expansion: str = "linear",
    dt_orbits: float = 0.005,
    friction: bool = True,
    a_km: float = A_KM,
) -> Scene:
    """The standard scene at a_km for n identical 1 m spheres in a box of side L (tau from L)."""
    return Scene(
        a_km=a_km,
        n_particles=n,
        tau=tau_for_box_side(n, RADIUS, L),
        sizes=Sizes(radius=RADIUS),
        gravity=Gravity(r_grav=r_grav, dt_orbits=dt_orbits, expansion=expansion),
        friction=Friction(law="coulomb", k_f=K_F) if friction else Friction(),
    )


def aggregate_sim(
    scene: Scene,
    spin0: float = 1.0,
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0),
    common_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> Simulation:
    """A simulation of one pre-assembled aggregate of scene.n_particles spheres (all the particles)."""
    n, d = scene.n_particles, scene.derived
    omega = d["Omega"]
    pos, vel, radii = packed_aggregate(
        n,
        RADIUS,
        omega=omega,
        density=scene.density,
        shape=SHAPE,
        centre=centre,
        spin_z_over_omega=spin0,
        common_velocity=common_velocity,
    )
    pos, vel = into_box(pos, vel, d["L"], omega)
    spins = friction_spins(n, omega, spin0) if scene.friction.law == "coulomb" else None
    return Simulation(scene, positions=pos, velocities=vel, radii=radii, spins=spins)


@dataclass
class Sample:
    """One look at the largest clump: orbits; members (0 if no clump); spin ω_z/Ω from the members' mean spin
    (friction on) and from their angular momentum; long-axis angle (deg); deepest overlap ξ/(r_i + r_j) of all
    pairs; energy integral (A.1) (J); spring energy Σ ½ M ω0² ξ² of the members' contacts (J); number of
    particles with box x < 0; members' positions relative to their centre of mass, in particle order (m)."""

    orbits: float
    members: int
    spin: float
    spin_from_l: float
    angle_deg: float
    overlap: float
    energy: float
    spring: float
    n_left: int
    rel: np.ndarray


def spring_energy(pos: np.ndarray, radii: np.ndarray, masses: np.ndarray, omega0: float) -> float:
    """Σ ½ M ω0² ξ² over overlapping pairs (J): the potential of the contact springs F_n = M ω0² ξ, which the
    energy integral (A.1) leaves out; positions image-consistent (m)."""
    pairs = cKDTree(pos).query_pairs(2.0 * float(radii.max()), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    xi = np.clip(radii[i] + radii[j] - np.linalg.norm(pos[i] - pos[j], axis=1), 0.0, None)
    reduced = masses[i] * masses[j] / (masses[i] + masses[j])
    return float(np.sum(0.5 * reduced * omega0**2 * xi**2))


def sample(sim: Simulation) -> Sample:
    d = sim.derived
    omega = d["Omega"]
    box = Box.of(sim)
    cl = find_clumps(sim.positions, sim.velocities, sim.radii, box)
    n_left = int(np.sum(sim.positions[:, 0] < 0.0))
    if not len(cl.sizes):
        nan = math.nan
        return Sample(sim.orbits, 0, nan, nan, nan, cl.max_overlap, sim.energy(), nan, n_left, np.zeros((0, 3)))
    mem = cl.labels == 0
    args = (cl.unwrapped[mem], cl.unwrapped_velocities[mem], sim.spins[mem], sim.masses[mem], sim.radii[mem], omega)
    by_l = aggregate_properties(*args, use_spins=False)
    by_spin = aggregate_properties(*args, use_spins=True) if sim.scene.friction.law == "coulomb" else by_l
    pos = cl.unwrapped[mem]
    return Sample(
        orbits=sim.orbits,
        members=int(cl.sizes[0]),
        spin=by_spin["spin_z_over_omega"],
        spin_from_l=by_l["spin_z_over_omega"],
        angle_deg=by_l["long_axis_angle_deg"],
        overlap=cl.max_overlap,
        energy=sim.energy(),
        spring=spring_energy(pos, sim.radii[mem], sim.masses[mem], d["omega0"]),
        n_left=n_left,
        rel=pos - pos.mean(axis=0),
    )


def run_samples(sim: Simulation, orbits: float, every: float) -> list[Sample]:
    """Samples at the start and every `every` orbits for `orbits` orbits."""
    out = [sample(sim)]
    for _ in range(int(round(orbits / every))):
        sim.run(every)
        out.append(sample(sim))
    return out


def column(samples: list[Sample], name: str) -> np.ndarray:
    return np.array([getattr(s, name) for s in samples], dtype=float)


# --------------------------------------------------------------------------------------------------------------------
# 0. The prepared aggregate itself


@pytest.mark.parametrize("lattice", ["fcc", "hcp"])
def test_packed_aggregate_is_a_touching_rigid_body(lattice: str):
    """packed_aggregate gives what the tests below rely on: n spheres with centre distances >= 2 r (the nearest
    exactly in touch, within the 1e-9 padding), a close packing (12 touching neighbours for an inner sphere,
    filling factor near 0.74), the centre of mass at `centre`, the long axis radial, a rigid rotation at
    (spin - 1) Omega in the rotating frame (read back by aggregate_properties from the angular momentum) on the
    shear flow of the centre, and positions that the core's constructor takes after into_box, also across
    x = L/2 (the core keeps them as given)."""
    omega, n, spin = 1.2e-4, 80, 1.3
    centre = np.array([31.0, -5.0, 0.5])
    pos, vel, radii = packed_aggregate(
        n, RADIUS, omega=omega, shape=SHAPE, centre=centre, spin_z_over_omega=spin, lattice=lattice
    )
    assert pos.shape == (n, 3) and vel.shape == (n, 3) and np.all(radii == RADIUS)
    dist, _ = cKDTree(pos).query(pos, k=13)
    assert dist[:, 1].min() >= 2.0 * RADIUS
    assert dist[:, 1].max() < 2.0 * RADIUS * (1.0 + 1e-8)  # every sphere touches a neighbour
    assert np.max(np.sum(dist[:, 1:] < 2.0 * RADIUS * (1.0 + 1e-8), axis=1)) == 12  # close packed inside
    np.testing.assert_allclose(pos.mean(axis=0), centre, rtol=0.0, atol=1e-12)
    masses = np.full(n, 1.0)
    props = aggregate_properties(pos, vel, np.zeros((n, 3)), masses, radii, omega, use_spins=False)
    assert props["spin_z_over_omega"] == pytest.approx(spin, abs=1e-12)  # rigid rotation, exactly
    assert abs(props["long_axis_angle_deg"]) < 1e-6  # principal axes turned onto x, y, z
    # Shape: the cut follows the ellipsoid (1.3 : 1 : 0.9) up to the graininess of one shell of spheres
    # (measured b/a = 0.87 fcc, 0.76 hcp against 0.77).
    assert props["b_over_a"] == pytest.approx(1.0 / 1.3, abs=0.12) and props["c_over_a"] < props["b_over_a"]
    # The homogeneous ellipsoid of the same second moments holds the spheres at a filling factor below close
    # packing, 0.74 (its surface cuts through the rim of half-spheres): measured 0.69-0.70.
    fill = n * RADIUS**3 / (props["a"] ** 3 * props["b_over_a"] * props["c_over_a"])
    assert 0.45 < fill < 0.74
    rel_v = vel - np.array([0.0, -1.5 * omega * centre[0], 0.0])
    expected = (spin - 1.0) * omega * np.stack([-(pos[:, 1] - centre[1]), pos[:, 0] - centre[0], 0 * pos[:, 0]], 1)
    np.testing.assert_allclose(rel_v, expected, rtol=0.0, atol=1e-15)
    np.testing.assert_array_equal(friction_spins(n, omega, spin), np.tile([0.0, 0.0, spin * omega], (n, 1)))
    # Compressed: the nearest centre distance is spacing * 2 r.
    tight, _, _ = packed_aggregate(n, RADIUS, omega=omega, shape=SHAPE, spacing=0.999, lattice=lattice)
    assert cKDTree(tight).query(tight, k=2)[0][:, 1].min() == pytest.approx(2.0 * RADIUS * 0.999, rel=1e-12)
    # Into the box across x = L/2 (L = 64 m: the body spans x = 25-37 m) and into the core.
    scene = aggregate_scene(n, 64.0, 30.0)
    om, L = scene.derived["Omega"], scene.derived["L"]
    pos, vel, radii = packed_aggregate(n, RADIUS, omega=om, shape=SHAPE, centre=(0.5 * L, 0.0, 0.0))
    boxed, boxed_v = into_box(pos, vel, L, om)
    moved = pos[:, 0] >= 0.5 * L
    assert moved.any() and (~moved).any()
    np.testing.assert_allclose(boxed[moved, 0], pos[moved, 0] - L, rtol=0.0, atol=1e-12)
    np.testing.assert_allclose(boxed_v[moved, 1], vel[moved, 1] + 1.5 * om * L, rtol=0.0, atol=1e-15)
    sim = Simulation(scene, positions=boxed, velocities=boxed_v, radii=radii, spins=friction_spins(n, om))
    np.testing.assert_array_equal(sim.positions, boxed)
    cl = find_clumps(sim.positions, sim.velocities, sim.radii, Box.of(sim))
    assert list(cl.sizes) == [n]  # one body through the images
    np.testing.assert_allclose(cl.unwrapped - cl.unwrapped.mean(axis=0), pos - pos.mean(axis=0), atol=1e-12)


# --------------------------------------------------------------------------------------------------------------------
# 1. Aggregate rotation (Appendix A, Fig. 13)


@dataclass
class Libration:
    """Rigid-body libration constants of the initial aggregate: omega_lib/Omega and the growth rate of ln eps²
    per orbit predicted by eq. (A.7) for the constant force at the scene's dT."""

    w_lib: float
    predicted_rate: float
    c_zz: float  # kg m², the moment C about z (with the members' own (2/5) m r² when they co-rotate)
    c_points: float  # kg m², its point-mass part Σ m (x² + y²): the part of the libration energy in (A.1)


def libration_constants(sim: Simulation) -> Libration:
    d = sim.derived
    pos, m, r = np.array(sim.positions), np.array(sim.masses), np.array(sim.radii)
    rel = pos - (m @ pos) / m.sum()
    own = 0.4 * float(np.sum(m * r**2)) if sim.scene.friction.law == "coulomb" else 0.0  # co-rotating members
    c_zz = float(np.sum(m * (rel[:, 0] ** 2 + rel[:, 1] ** 2))) + own
    b_minus_a = float(np.sum(m * (rel[:, 0] ** 2 - rel[:, 1] ** 2)))
    sep = rel[:, None, :] - rel[None, :, :]
    dist = np.linalg.norm(sep, axis=2)
    reach = r[:, None] + r[None, :]
    iu = np.triu_indices(len(m), 1)
    weight = (sep[..., 0] ** 2 + sep[..., 1] ** 2) / np.maximum(dist, reach) ** 3  # (R_x² + R_y²)/r³, m^-1
    s = float(np.sum((ringsim.G * m[:, None] * m[None, :] * weight)[iu]))  # J, over pairs i < j
    dt_s = sim.scene.gravity.dt_orbits * d["period"]
    rate_per_s = dt_s * s / (2.0 * c_zz)
    return Libration(
        w_lib=math.sqrt(3.0 * b_minus_a / c_zz),
        predicted_rate=rate_per_s * d["period"],
        c_zz=c_zz,
        c_points=c_zz - own,
    )


def eps2(samples: list[Sample], w_lib: float) -> np.ndarray:
    """Libration invariant (ω_z/Ω - 1)² + (ω_lib/Ω)² θ² of each sample (spin from the angular momentum)."""
    return (column(samples, "spin_from_l") - 1.0) ** 2 + (w_lib * np.radians(column(samples, "angle_deg"))) ** 2


@functools.cache
def rotation_run(
    expansion: str, dt_orbits: float, spin0: float, orbits: float, every: float, friction: bool = True
) -> tuple[Libration, list[Sample]]:
    sim = aggregate_sim(
        aggregate_scene(N_ROT, L_ROT, RG_ROT, expansion=expansion, dt_orbits=dt_orbits, friction=friction), spin0
    )
    constants = libration_constants(sim)
    return constants, run_samples(sim, orbits, every)


# Orbits: the first sample after the contacts have taken up their residual overlap (within ~0.01 orbit). The
# contraction of the settling changes C, hence the spin and eps^2 of the seeded libration, by ~6 %: the fits and
# energy balances start here.
SETTLED = 0.05


def growth_window(w_lib: float) -> float:
    """Orbits: three half-periods of the libration, 3 π/ω_lib. The (A.7) input ∝ θ'² comes in two bursts per
    period, so a fit over whole half-periods sees no phase bias."""
    return 3.0 / (2.0 * w_lib)


@functools.cache
def growth_run(expansion: str, dt_orbits: float) -> tuple[Libration, list[Sample], float]:
    """A run seeded with a libration of eps = 0.02, sampled every 0.05 orbit to the end of the growth window that
    starts at SETTLED: the constants, the samples and the fitted slope of ln eps² per orbit over the window."""
    scene = aggregate_scene(N_ROT, L_ROT, RG_ROT, expansion=expansion, dt_orbits=dt_orbits)
    window = growth_window(libration_constants(aggregate_sim(scene, LIBRATION_SEED)).w_lib)
    orbits = math.ceil((SETTLED + window) / 0.05 - 1e-9) * 0.05
    constants, samples = rotation_run(expansion, dt_orbits, LIBRATION_SEED, orbits, 0.05)
    t = column(samples, "orbits")
    keep = (t >= SETTLED - 1e-9) & (t <= SETTLED + window + 1e-9)
    slope = float(np.polyfit(t[keep], np.log(eps2(samples, constants.w_lib)[keep]), 1)[0])
    return constants, samples, slope


@pytest.mark.parametrize("dt_orbits", [0.005, 0.0025])
def test_linear_expansion_keeps_a_preassembled_aggregate_synchronous(dt_orbits: float):
    """Fig. 13 "linear": with the linear force expansion (eq. 21) a synchronously rotating aggregate stays
    synchronous, at the paper's dT = 0.005 and 0.0025, for 3 orbits (2 libration periods). A naive code (a
    constant force: the libration left by the settling grows; a wrong sign of the jerk: it grows twice as fast;
    Coriolis or tidal terms off: the body turns; member spins not precessing with the frame or friction torques
    that do not balance: the member spins drift from the body's) fails the tight bounds below. The mean member
    spin (friction on) and the spin from the angular momentum must agree, because friction locks the members to
    the body."""
    _, samples = rotation_run("linear", dt_orbits, 1.0, 3.0, 0.1)
    members = column(samples, "members")
    spin, spin_l = column(samples, "spin"), column(samples, "spin_from_l")
    angle = column(samples, "angle_deg")
    assert np.all(members == N_ROT), f"the aggregate lost particles: {members.min()}"
    # The brief's criterion: synchronous within 5 %.
    assert np.max(np.abs(spin - 1.0)) < 0.05
    # Measured: |spin - 1| <= 6.3e-4 (time mean -1.5e-5), |angle| <= 0.055 degrees at both dT: the only
    # perturbation is the settling of the contacts in the first 1e-2 orbit, which leaves a libration of
    # eps ~ 6e-4. 1e-2 and 1 degree leave a margin of ~15 on it; with the constant force this libration grows
    # by exp(2.06 t / 2) per orbit (test below) and passes 1e-2 within ~3 orbits.
    assert np.max(np.abs(spin - 1.0)) < 1e-2
    assert np.max(np.abs(angle)) < 1.0
    # Friction locks the member spins to the body rotation: both spin measures agree (measured 1.3e-7).
    assert np.max(np.abs(spin - spin_l)) < 1e-3


def test_linear_expansion_synchronous_without_friction():
    """The same with friction off: no spins are integrated, the body holds together by normal forces alone, and
    its spin is measured from the members' angular momentum about the centre of mass (aggregate_properties with
    use_spins=False). It stays synchronous. A body set up with each member on its own shear flow
    (vy = -1.5 Omega x) instead of the body's common velocity would start rotating backwards at -0.86 Omega in
    the rotating frame (spin 0.14); a body not held by its own gravity would be sheared apart."""
    _, samples = rotation_run("linear", 0.005, 1.0, 3.0, 0.1, friction=False)
    spin_l = column(samples, "spin_from_l")
    assert np.all(column(samples, "members") == N_ROT)
    assert np.max(np.abs(spin_l - 1.0)) < 0.05  # the brief's 5 %
    assert np.max(np.abs(spin_l - 1.0)) < 1e-2  # measured <= 7.2e-4, margin as above


@pytest.mark.parametrize("dt_orbits", [0.005, 0.0025])
def test_constant_expansion_libration_grows_at_the_rate_of_eq_a7(dt_orbits: float):
    """Appendix A: with the force held constant over dT, the libration energy of a rigid aggregate grows
    exponentially at d ln(eps^2)/dt = dT S/(2 C) (eq. A.7 for a rigid rotation, see the module docstring), and
    the growth is proportional to dT. Seeded with eps = 0.02, the measured rate over three half-periods of
    libration must match the prediction computed from the initial particles. A code whose "constant" mode were
    secretly linear, or whose gravity refresh interval were not dT, fails; so does one that drops the tidal
    torque (no libration, eps^2 not conserved in form)."""
    constants, samples, slope = growth_run("constant", dt_orbits)
    assert np.all(column(samples, "members") == N_ROT)
    # Measured: slope 2.058 per orbit against 2.138 predicted at dT = 0.005 (ratio 0.963), 1.034 against 1.069
    # at dT = 0.0025 (0.967). The prediction neglects the elastic deformation of the body (contacts compressed
    # by ~3e-4 of 2 r, and the settling changes C), the pendulum nonlinearity (theta reaches 17 degrees at the
    # window's end at dT = 0.005: the cycle-mean of theta'^2 drops by ~theta^2/8 ~ 1 %) and dissipation by
    # friction in the slightly non-rigid body: together a few %. 15 % is a margin of ~4 on the measured
    # deviation, while the next wrong answers, a factor 2 in the (A.7) coefficient or in dT, stay far outside.
    ratio = slope / constants.predicted_rate
    assert 0.85 < ratio < 1.15, f"slope {slope:.3f}/orbit, predicted {constants.predicted_rate:.3f}/orbit"


def test_constant_expansion_growth_exceeds_linear():
    """Fig. 13 and eq. (A.7) side by side, from the same seeded libration (eps = 0.02) at dT = 0.005: the
    constant force multiplies the libration amplitude many times within three half-periods while the linear
    expansion keeps it constant (eps^2 is its invariant), and the energy integral (A.1) rises by the libration
    energy gained. The growth rate halves with dT (the paper's instability time ~ 1/dT)."""
    c_const, s_const, slope_const = growth_run("constant", 0.005)
    c_lin, s_lin, slope_lin = growth_run("linear", 0.005)
    _, _, slope_half = growth_run("constant", 0.0025)
    window = growth_window(c_lin.w_lib)
    # Linear: eps^2 is conserved. Measured slope 3e-4 per orbit (ln eps^2 constant to +-3e-3 after the
    # settling, which also shows that omega_lib of the rigid-body formula is the body's own to ~1 %). 0.02 per
    # orbit is 100 times below the constant force's rate.
    assert abs(slope_lin) < 0.02
    # Amplitude growth factors over the window, exp(slope window / 2): measured 10.7 (constant) and 1.0004
    # (linear). The constant force must win by at least 5: the predicted factor is exp(2.14 * 2.31 / 2) = 11.8.
    growth_const = math.exp(0.5 * slope_const * window)
    growth_lin = math.exp(0.5 * slope_lin * window)
    assert growth_const / growth_lin > 5.0
    # dT scaling of the rate (A.7 is linear in dT): measured ratio 1.99; 1.7-2.3 allows the few-% model errors
    # of each rate.
    assert 1.7 < slope_const / slope_half < 2.3
    # Energy: the constant force's input goes into the libration. Between the first settled sample
    # (0.05 orbit, after the contacts have taken up their residual overlap) and the window's end, the change of
    # the energy integral (A.1) plus the spring energy equals the libration energy gained in the members'
    # motion, C_points Omega^2/2 d(eps^2), with C_points = sum m (x^2 + y^2) from the initial body ((A.1) leaves
    # out the members' spins, which carry the rest, (2/5) m r^2 per member, of the mode's energy). The linear
    # run's change is the measure of everything else (round-off, friction, spring ringing): measured
    # |dE_lin| = 5e-9 J against the constant run's gain of 6.2e-4 J.
    omega = aggregate_scene(N_ROT, L_ROT, RG_ROT).derived["Omega"]

    def energy_change(samples: list[Sample], lib: Libration) -> tuple[float, float]:
        t = column(samples, "orbits")
        first, last = int(np.argmin(np.abs(t - SETTLED))), int(np.argmin(np.abs(t - SETTLED - window)))
        total = column(samples, "energy") + column(samples, "spring")
        e = eps2(samples, lib.w_lib)
        return float(total[last] - total[first]), 0.5 * lib.c_points * omega**2 * float(e[last] - e[first])

    de_const, lib_const = energy_change(s_const, c_const)
    de_lin, _ = energy_change(s_lin, c_lin)
    assert lib_const > 0.0
    # Measured ratio dE/dE_lib = 1.002 (dE = 6.2e-4 J = 8.6e-4 of |E|); 5 % covers the harmonic eps^2 (the
    # pendulum at 17 degrees stores ~1 % less potential energy than (omega_lib theta)^2 says) and the body's
    # elastic deformation.
    assert 0.95 < de_const / lib_const < 1.05, (de_const, lib_const)
    assert abs(de_lin) < 0.01 * de_const  # measured 5.4e-9 J, 1e-5 of the constant run's gain


# --------------------------------------------------------------------------------------------------------------------
# 2. An aggregate straddling the shear-periodic boundary (issue case 6b)

N_EDGE, L_EDGE, RG_EDGE = 40, 48.0, 20.0  # D_clump = 8.1 m < R_grav = 20 m < min(24, 39.9) m


@dataclass
class Straddle:
    """The straddling run: the shear offset s at the move (m) and L; the largest departure of the members'
    relative positions from the control's over the first 2 orbits (m); the control's deepest sampled overlap and
    its core counter; the straddling run's samples (to 20 orbits) and final core counters."""

    offset: float
    L: float
    departure: float
    control_overlap: float
    control_counter: float
    samples: list[Sample]
    counters: dict[str, float]


def straddle_run(orbits: float = 20.0) -> Straddle:
    scene = aggregate_scene(N_EDGE, L_EDGE, RG_EDGE)
    d = scene.derived
    omega, L = d["Omega"], d["L"]
    epicycle = 3.0  # m: radial amplitude vx/Omega, a uniform vx of the whole body
    sims = []
    for shift in (0.0, 0.5 * L):  # control in the middle of the box, test across x = L/2
        sim = aggregate_sim(scene)
        sim.run(0.35)  # settle; shear offset s = 1.5 Omega L t mod L = 0.30 L at the move
        pos, vel = np.array(sim.positions), np.array(sim.velocities)
        pos[:, 0] += shift
        vel[:, 1] -= 1.5 * omega * shift
        vel[:, 0] += omega * epicycle
        sim.set_state(pos, vel, np.array(sim.spins))  # the core wraps the members beyond x = L/2 with s(t)
        sims.append(sim)
    control, edge = sims
    offset = Box.of(edge).shear_offset
    first: tuple[list[Sample], list[Sample]] = [sample(control)], [sample(edge)]
    for _ in range(8):  # 2 orbits side by side
        for sim, out in zip(sims, first, strict=True):
            sim.run(0.25)
            out.append(sample(sim))
    departure = max(float(np.max(np.abs(a.rel - b.rel))) for a, b in zip(*first, strict=True))
    samples = first[1] + run_samples(edge, orbits - 2.0, 0.25)[1:]
    return Straddle(
        offset=offset,
        L=L,
        departure=departure,
        control_overlap=max(s.overlap for s in first[0]),
        control_counter=control.counters["max_overlap"],
        samples=samples,
        counters=edge.counters,
    )


def test_aggregate_straddling_the_shear_periodic_boundary():
    """Issue case 6b: an aggregate across x = +-L/2, placed there at a time with a nonzero shear offset and
    swept back and forth through the boundary by an epicycle of 3 m radial amplitude (its members cross it
    mid-contact twice per orbit, while the two halves also wrap in y at different times), stays one intact,
    synchronous body for 20 orbits. Hill's equations are invariant under the shear translation
    (x + X, vy - 1.5 Omega X) for any X, so the body must move exactly like a copy away from the boundary: for 2
    orbits the members' positions relative to the centre of mass are compared with such a control run, which
    catches any image error (wrong y shift or vy shift of images in contacts, friction or jerk, a stale shear
    offset at the wrap, gravity of a member counted through the wrong image). Then 20 orbits: no particle
    leaks (the largest clump, found through the images, holds all N), no contact force jump at the wraps (the
    deepest overlap stays at the settled residual overlap) and the spin stays synchronous."""
    run = straddle_run()
    assert 0.2 * run.L < abs(run.offset) < 0.4 * run.L  # the move happened at a clearly nonzero offset
    # Measured 5e-13 m: round-off of positions ~24 m from the origin against ~0 for the control. 1e-9 m is
    # six orders of magnitude below the residual overlap (~7e-4 m) that a wrong image would disturb first.
    assert run.departure < 1e-9, f"the straddling body departs from the control by {run.departure:.3e} m"
    samples = run.samples
    assert samples[-1].orbits > 20.0
    members, n_left = column(samples, "members"), column(samples, "n_left")
    spin, overlap = column(samples, "spin"), column(samples, "overlap")
    assert np.all(members == N_EDGE), f"particles leaked: {members.min()} of {N_EDGE} left"
    # The epicycle really sweeps the body through the boundary: between 3 and 37 of the 40 members lie at x < 0
    # in the box at the sampled phases (measured); at least a quarter of them on each side at the extremes.
    assert n_left.min() <= N_EDGE // 4 and n_left.max() >= 3 * N_EDGE // 4
    # Overlap: the settled residual overlap of the control, 3.2845e-4, which the straddling body matches to
    # 4e-6 relative at every sample. 1 % allows some breathing of the contacts; a contact force jump at a wrap (a
    # wrong vy shift is 1.5 Omega L ~ 0.02 m/s against contact speeds ~1e-5 m/s) would overlap by O(1e-2).
    assert overlap.max() < 1.01 * run.control_overlap
    # The running maximum of the core (all steps, all RK4 stages) equals the control's, which was reached in
    # the settling of the first 0.01 orbit; nothing at the wraps exceeded it.
    assert run.counters["max_overlap"] <= run.control_counter * (1.0 + 1e-6)
    assert np.max(np.abs(spin - 1.0)) < 0.05  # synchronous within the brief's 5 %
    assert np.max(np.abs(spin - 1.0)) < 1e-2  # measured <= 4.5e-4 (libration of the settling), margin ~20


# --------------------------------------------------------------------------------------------------------------------
# 3. A long-lived aggregate (issue case 8)


def aggregate_lifetime(n: int, L: float, r_grav: float, orbits: float, every: float) -> tuple[Simulation, list[Sample]]:
    sim = aggregate_sim(aggregate_scene(n, L, r_grav))
    return sim, run_samples(sim, orbits, every)


def check_lifetime(
    sim: Simulation, samples: list[Sample], n: int, energy_tol: float, overlap_factor: float
) -> dict[str, float]:
    """The assertions shared by the short and the long version; returns the measured figures."""
    t = column(samples, "orbits")
    members = column(samples, "members")
    assert np.all(members == n), f"particles leaked: {members.min()} of {n} left"
    # Energy: (A.1) plus the spring energy, from the first settled sample (0.5 orbit) on. Friction can only take
    # energy out; the linear expansion's secular error is O(dT^3). Scale: |E| at the start (the binding energy).
    settled = int(np.argmax(t >= 0.5 - 1e-9))
    total = column(samples, "energy") + column(samples, "spring")
    scale = abs(samples[0].energy)
    drift = (total[settled:] - total[settled]) / scale
    assert np.max(np.abs(drift)) < energy_tol, f"energy drift {np.max(np.abs(drift)):.3e} of |E|"
    # Overlap: no growth. The deepest overlap stays at the settled one within overlap_factor, and the core's
    # running maximum (all steps and stages) was set in the settling, before 0.5 orbit.
    overlap = column(samples, "overlap")
    assert overlap[-1] < overlap_factor * overlap[settled]
    assert np.max(overlap[settled:]) < overlap_factor * overlap[settled]
    steps_settle = 0.5 * sim.derived["steps_per_orbit"]
    assert sim.counters["max_overlap_step"] < steps_settle, "the deepest overlap came after the settling"
    spin = column(samples, "spin")
    assert np.max(np.abs(spin - 1.0)) < 0.05
    return {
        "energy_drift": float(np.max(np.abs(drift))),
        "overlap_end": float(overlap[-1]),
        "overlap_settled": float(overlap[settled]),
        "spin_error": float(np.max(np.abs(spin - 1.0))),
    }


def test_aggregate_lifetime_short():
    """Issue case 8, default-suite version: a 48-particle aggregate (L = 48 m, R_grav = 20 m) with the linear
    expansion at dT = 0.005 for 10 orbits keeps every member, its energy (the integral (A.1) plus the contact
    springs: friction only dissipates, the linear expansion's secular error is O(dT^3)) and its residual overlap.
    A naive code loses members through the surface (spurious energy input from the gravity approximation heats
    and finally evaporates the body), or lets the overlap creep (springs that ratchet, damping fixed from a
    wrong onset speed)."""
    sim, samples = aggregate_lifetime(48, 48.0, 20.0, 10.0, 0.5)
    # Measured: energy drift <= 1.2e-10 of |E| after the settling (the body is rigid: its 275 contact onsets
    # all happen in the settling, none after 0.5 orbit); 1e-8 is a margin of ~100 for round-off. For scale:
    # the constant force feeds the seeded libration of the tests above 8.6e-4 of |E| in 2.3 orbits, and the
    # same body without friction gains 2-5e-5 of |E| per orbit (its elastic contacts keep rattling, and gravity
    # refreshed every dT = 2 periods of a contact's vibration, omega0 dT = 12.6 rad, cannot follow them).
    # Overlap: 3.2815e-4 at the end against 3.2824e-4 settled; 1 % is a margin of ~30 on that breathing, where
    # a creep of the springs or an overlap ratchet would grow steadily.
    figures = check_lifetime(sim, samples, 48, energy_tol=1e-8, overlap_factor=1.01)
    assert figures["spin_error"] < 1e-2  # measured <= 4.9e-4


@pytest.mark.long
def test_aggregate_lifetime_200_orbits():
    """Issue case 8, long version: a 120-particle aggregate (L = 64 m, R_grav = 30 m) for 200 orbits with the
    linear expansion: the same checks as the short version, over 20 times the span (an O(dT^3) secular error or
    a slow leak would show here first)."""
    sim, samples = aggregate_lifetime(120, 64.0, 30.0, 200.0, 1.0)
    # Measured (one run, 12 min on a loaded 2-core machine): energy drift <= 5.4e-10 of |E| over 200 orbits, no
    # onset after the settling (771 in all, max onset speed 2.7e-5 m/s), deepest overlap 5.2144e-4 settled and
    # at most 5.2172e-4 later (+5e-4 relative), spin within 7.9e-4 of synchronous. The short version's bounds,
    # the energy one doubled for the 20 times longer span: 2e-8 is a margin of ~40.
    check_lifetime(sim, samples, 120, energy_tol=2e-8, overlap_factor=1.01)


# --------------------------------------------------------------------------------------------------------------------
# 1, long version: the paper's Fig. 13 runs (N = 500 particles drawn by the core, standard case at 140 000 km,
# k_f = 0.1; the presets config/scenes/aggregate_rotation*.yaml)
#
# Protocol. From t = 0 the constant force at dT = 0.005 grows the libration by ~e per orbit in eps^2 at
# 140 000 km (the rate of the default tests scaled by a^3), faster than the forming clumps settle: in a trial
# run (seed 0) the largest clump reached 0.97 N once, at 14.5 orbits, and fell apart at once, so a delay
# "formation to instability" measured from t = 0 is ill-conditioned. The paper's statement (the instability
# time ~ 1/dT) is about a formed aggregate, so the runs split: the preset aggregate_rotation.yaml at
# dT = 0.005 (linear) forms the body (trial run: >= 0.9 N from 6 orbits on, 0.99 N by 10.5 orbits, spin within
# +-5 % of 1), and at T0 ~ 20 orbits its state continues (a) with the linear expansion and (b) with the constant
# force at dT = 0.005 and at 0.0025 (preset aggregate_rotation_constant.yaml). Every continuation restarts with
# set_state at t = 0 (contact history restarted the same way for all); T0 is the step nearest 20 orbits at
# which the shear offset s(T0) = 1.5 Omega L T0 mod L nearly vanishes (< 1e-3 m), so the images of the
# restarted state at t = 0 (s = 0) are those of the original one.
#
# Checked with a shortened run (seed 0, not the full lengths): at T0 = 20 orbits the largest clump held all
# 500 particles; from there the constant force reached the onset after 4.5 orbits at dT = 0.005 (spin 1.66,
# then 0.84 N left in the body by 7 orbits) and after 8.0 orbits at dT = 0.0025 (spin 1.63; still intact 4
# orbits later, where the shortened run stopped): ratio 1.78. The linear continuation kept all members with
# the spin within +-7 % (the formation's libration) over the 10 orbits run.

FORM_ORBITS = 20.0
ONSET_SPIN = 0.5  # |omega_z/Omega - 1| that marks the large oscillation (Fig. 13: the const curves reach ~1)
INTACT = 0.75  # fraction of N below which the largest clump counts as broken up


@dataclass
class Fig13:
    """One continuation: sample times (orbits from the restart), largest-clump fraction of N, its mean member
    spin ω_z/Ω, and the onset time (first sample with |ω_z/Ω - 1| > ONSET_SPIN or a largest clump below INTACT
    of N; inf if not reached)."""

    t: np.ndarray
    fraction: np.ndarray
    spin: np.ndarray
    onset: float


def preset(name: str, **values: object) -> Scene:
    return load_scene(str(SCENES / f"{name}.yaml"), []).with_values(values)


def formed_state(form_orbits: float = FORM_ORBITS) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The preset's particles run with the linear expansion at dT = 0.005 up to the step T0 >= form_orbits
    (within one orbit) with the smallest shear offset; returns positions, velocities, spins and the largest
    clump's fraction of N at T0."""
    scene = preset("aggregate_rotation", **{"gravity.dt_orbits": 0.005})
    sim = Simulation(scene)
    d = sim.derived
    steps_per_orbit = int(d["steps_per_orbit"])
    first = int(round(form_orbits * steps_per_orbit))
    steps = np.arange(first, first + steps_per_orbit, dtype=np.float64)
    phase = np.mod(1.5 * d["Omega"] * steps * d["dt"], 1.0)  # s(t)/L before the reduction to [-1/2, 1/2)
    best = int(steps[np.argmin(np.minimum(phase, 1.0 - phase))])
    sim.advance(best)
    assert abs(Box.of(sim).shear_offset) < 1e-3, Box.of(sim).shear_offset
    cl = find_clumps(sim.positions, sim.velocities, sim.radii, Box.of(sim))
    fraction = float(cl.sizes[0]) / scene.n_particles if len(cl.sizes) else 0.0
    return np.array(sim.positions), np.array(sim.velocities), np.array(sim.spins), fraction


def continuation(
    state: tuple[np.ndarray, np.ndarray, np.ndarray, float],
    scene: Scene,
    max_orbits: float,
    after_onset: float = 30.0,
    every: float = 0.5,
) -> Fig13:
    """Continues a formed state in `scene` from t = 0, up to max_orbits or `after_onset` orbits past the onset."""
    sim = Simulation(scene)
    sim.set_state(state[0], state[1], state[2])
    n = scene.n_particles
    omega = sim.derived["Omega"]
    t: list[float] = []
    fraction: list[float] = []
    spin: list[float] = []
    onset = math.inf
    while sim.orbits < max_orbits - 1e-9 and sim.orbits < onset + after_onset - 1e-9:
        sim.run(every)
        cl = find_clumps(sim.positions, sim.velocities, sim.radii, Box.of(sim))
        t.append(sim.orbits)
        if len(cl.sizes):
            mem = cl.labels == 0
            props = aggregate_properties(
                cl.unwrapped[mem], cl.unwrapped_velocities[mem], sim.spins[mem], sim.masses[mem], sim.radii[mem],
                omega, use_spins=True,
            )  # fmt: skip
            fraction.append(float(cl.sizes[0]) / n)
            spin.append(props["spin_z_over_omega"])
        else:
            fraction.append(0.0)
            spin.append(math.nan)
        if math.isinf(onset) and (not abs(spin[-1] - 1.0) <= ONSET_SPIN or fraction[-1] < INTACT):
            onset = t[-1]
    return Fig13(np.array(t), np.array(fraction), np.array(spin), onset)


@functools.cache
def fig13_formed() -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    return formed_state()


@pytest.mark.long
def test_fig13_linear_expansion_stays_synchronous():
    """Fig. 13 "linear", the paper's run (preset aggregate_rotation.yaml at the figure's dT = 0.005, N = 500):
    the particles collect into one aggregate within the first 20 orbits, and with the linear expansion it then
    rotates synchronously for 80 more orbits without leaking (the paper: "the aggregate remains in a
    synchronous rotation", with a small secular offset of the time mean at dT = 0.005)."""
    state = fig13_formed()
    assert state[3] >= 0.9, f"no single aggregate after {FORM_ORBITS} orbits: largest clump {state[3]:.2f} N"
    run = continuation(state, preset("aggregate_rotation", **{"gravity.dt_orbits": 0.005}), 80.0, math.inf)
    assert math.isinf(run.onset), f"large oscillation or break-up at {run.onset} orbits"
    assert np.all(run.fraction >= 0.9), "the aggregate leaked particles"
    late = run.t >= run.t[-1] - 30.0
    # The trial runs' libration at formation was +-7 % and slowly decaying; the brief's 5 % for the time mean,
    # and no sample beyond 0.2 (the constant force's oscillations reach ONSET_SPIN = 0.5 and more).
    assert abs(float(np.mean(run.spin[late])) - 1.0) < 0.05
    assert np.all(np.abs(run.spin[late] - 1.0) < 0.2)


@pytest.mark.long
def test_fig13_constant_expansion_instability_time_scales_as_one_over_dt():
    """Fig. 13 "const" (preset aggregate_rotation_constant.yaml): from the same formed, nearly synchronous
    aggregate, the constant force makes the oscillation about synchronous rotation grow until it is large
    (|omega_z/Omega - 1| > 0.5) or the body breaks up, then the rotation is chaotic or retrograde or the body
    leaks; the delay to that onset roughly doubles when dT is halved (exponential growth at a rate ∝ dT,
    eq. A.7, from the same amplitude). The linear expansion from the same state shows no onset (test above)."""
    state = fig13_formed()
    assert state[3] >= 0.9, f"no single aggregate after {FORM_ORBITS} orbits: largest clump {state[3]:.2f} N"
    fast = continuation(state, preset("aggregate_rotation_constant"), 150.0)
    slow = continuation(state, preset("aggregate_rotation_constant", **{"gravity.dt_orbits": 0.0025}), 300.0)
    for run in (fast, slow):
        assert math.isfinite(run.onset), "the constant force left the aggregate synchronous"
        after = run.t >= run.onset
        # The state after the onset (the paper: chaotic tumbling with particles leaking, or retrograde rotation
        # with omega_z ~ -(1-2) Omega): retrograde at some sample, or the body loses a tenth of its particles.
        retrograde = bool(np.nanmin(run.spin[after]) < 0.0)
        leaking = bool(np.min(run.fraction[after]) < 0.9)
        assert retrograde or leaking, (run.onset, np.nanmin(run.spin[after]), np.min(run.fraction[after]))
    # Expected: at 140 000 km the rate of eq. (A.7) is ~1 per orbit in eps^2 at dT = 0.005, so from the
    # formation's +-7 % libration to 0.5 takes ~4-5 orbits, ~8-10 at dT = 0.0025: ratio 2 if dissipation is
    # negligible, larger if friction and impacts take out a rate d (ratio (k - d)/(k/2 - d)); the 0.5-orbit
    # sampling adds +-15 %. Measured in the shortened run: 4.5 and 8.0 orbits, ratio 1.78. "Roughly ∝ 1/dT":
    # 1.3-4.
    ratio = slow.onset / fast.onset
    assert 1.3 < ratio < 4.0, (fast.onset, slow.onset)
