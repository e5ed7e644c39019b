"""Diagnostics (ringsim.diagnostics.measures) against hand-computed values, closed forms, statistics of known random
fields
and independent brute-force implementations.

The brute-force references here enumerate the shear-periodic images explicitly: image (n, m) of particle j is at
(x_j + n L, y_j - n s + m L) with vy_j - n 1.5 Ω L (core/box.hpp), n in {-1, 0, 1}, m in {-2..2}, and the pair
uses the image at the smallest 3-D distance; velocities of an image are computed from that image's own x and vy
(no reliance on the invariance of the peculiar velocity that the module uses).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

import ringsim
from ringsim import Gravity, Scene, Simulation
from ringsim.diagnostics import measures as D

OMEGA = 1.3139631580455198e-4  # s^-1, a = 130000 km


# --------------------------------------------------------------------------------------------------------------------
# helpers


def brute_images(pos: np.ndarray, box: D.Box) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(N, N) minimum image distance, and the (n, m) of the image of j nearest to i, by enumeration."""
    best = np.full((len(pos), len(pos)), np.inf)
    bn = np.zeros(best.shape, int)
    bm = np.zeros(best.shape, int)
    s = box.shear_offset if box.shear else 0.0
    for n in (-1, 0, 1):
        for m in range(-2, 3):
            img = pos + np.array([n * box.L, -n * s + m * box.L, 0.0])
            d = np.linalg.norm(pos[:, None, :] - img[None, :, :], axis=2)
            better = d < best
            best[better], bn[better], bm[better] = d[better], n, m
    return best, bn, bm


def brute_local(pos: np.ndarray, vel: np.ndarray, box: D.Box, k: int, image_vy_shift: bool = True) -> float:
    """c_local by enumeration; image_vy_shift=False gives the wrong variant that forgets the image's vy shift."""
    dist, bn, _ = brute_images(pos, box)
    total, count = 0.0, 0
    for i in range(len(pos)):
        group = np.argsort(dist[i], kind="stable")[: k + 1]
        n = bn[i, group]
        u = vel[group].copy()
        u[:, 1] += -n * box.shear_velocity * image_vy_shift + (
            1.5 * box.omega * (pos[group, 0] + n * box.L) if box.shear else 0.0
        )
        dev = u - u.mean(axis=0)
        total += float(np.sum(dev * dev))
        count += k + 1
    return math.sqrt(total / count)


def brute_components(pos: np.ndarray, radii: np.ndarray, box: D.Box, fraction: float) -> list[set[int]]:
    dist, _, _ = brute_images(pos, box)
    rsum = radii[:, None] + radii[None, :]
    link = (dist < (1 + fraction) * rsum) & ~np.eye(len(pos), dtype=bool)
    _, comp = connected_components(coo_matrix(link), directed=False)
    return [set(np.flatnonzero(comp == c).tolist()) for c in np.unique(comp)]


def wrap_into_box(pos: np.ndarray, vel: np.ndarray, box: D.Box) -> tuple[np.ndarray, np.ndarray]:
    """The core's wrap rule (core/box.hpp): x >= L/2 -> x - L, y + s, vy + 1.5 Ω L; x < -L/2 the reverse; y periodic."""
    p, v = pos.copy(), vel.copy()
    s = box.shear_offset if box.shear else 0.0
    hi, lo = p[:, 0] >= box.L / 2, p[:, 0] < -box.L / 2
    p[hi, 0] -= box.L
    p[hi, 1] += s
    v[hi, 1] += box.shear_velocity
    p[lo, 0] += box.L
    p[lo, 1] -= s
    v[lo, 1] -= box.shear_velocity
    p[:, 1] -= box.L * np.floor((p[:, 1] + box.L / 2) / box.L)
    return p, v


def lattice_ball(count: int, centre: np.ndarray, spacing: float) -> np.ndarray:
    """The `count` points of a simple cubic lattice (through `centre`) nearest to it: a connected compact ball."""
    g = np.arange(-4, 5)
    pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3).astype(float)
    order = np.lexsort((pts[:, 2], pts[:, 1], pts[:, 0], np.round((pts**2).sum(axis=1), 9)))
    return centre + spacing * pts[order[:count]]


# --------------------------------------------------------------------------------------------------------------------
# Renyi entropy


@pytest.mark.parametrize("per_cell", [1, 3])
@pytest.mark.parametrize("q", [1.5, 5.0, 9.0])
def test_renyi_uniform_lattice_is_one(per_cell: int, q: float):
    """Equal counts in every cell give H_q = 1 (eq. 25: Σ p^q = m^(1-q)), for any q and occupancy."""
    L, g = 50.0, 10
    c = (np.arange(g) + 0.5) / g * L - L / 2
    x, y = (a.ravel() for a in np.meshgrid(c, c))
    x, y = np.repeat(x, per_cell), np.repeat(y, per_cell)
    assert abs(D.renyi_entropy(x, y, L, g, g, q) - 1.0) < 1e-12


def test_renyi_one_cell_is_zero():
    """All particles in one cell give H_q = 0; so does a particle set slightly outside the box that wraps in."""
    rng = np.random.default_rng(1)
    L = 40.0
    x = rng.uniform(-L / 2, -L / 2 + 3.9, 300)
    y = rng.uniform(8.1, 11.9, 300)
    assert abs(D.renyi_entropy(x, y, L, 10, 10, 5.0)) < 1e-12
    # the same cell reached through periodicity: x + L is just outside the right edge
    assert abs(D.renyi_entropy(x + L, y - L, L, 10, 10, 5.0)) < 1e-12


@pytest.mark.parametrize("q", [2.0, 5.0, 7.5])
def test_renyi_hand_computed(q: float):
    """Half the particles in one cell and one in each of the other 99 cells: p_0 = 1/2, p_l = 1/198, so
    H_q = log(2^-q + 99 * 198^-q) / ((1 - q) log 100) exactly."""
    L, g = 10.0, 10
    c = (np.arange(g) + 0.5) / g * L - L / 2
    x, y = (a.ravel() for a in np.meshgrid(c, c))
    x = np.concatenate([np.full(98, x[0]), x])  # cell 0 gets 99 particles, the others 1
    y = np.concatenate([np.full(98, y[0]), y])
    expected = math.log(0.5**q + 99 * (1 / 198) ** q) / ((1 - q) * math.log(100))
    assert abs(D.renyi_entropy(x, y, L, g, g, q) - expected) < 1e-12
    assert 0.0 < expected < 1.0


def test_renyi_rectangular_grid_and_table():
    """An m_x × m_y grid counts x and y in the right cells (a row of particles along y fills one x column:
    H = log(m_y)/log(m) exactly for any q), and renyi_table equals renyi_entropy entry by entry."""
    L = 30.0
    y = (np.arange(6) + 0.5) / 6 * L - L / 2
    x = np.full(6, 0.1)
    assert abs(D.renyi_entropy(x, y, L, 4, 6, 3.0) - math.log(6) / math.log(24)) < 1e-12
    rng = np.random.default_rng(2)
    x, y = rng.uniform(-L / 2, L / 2, (2, 500))
    grids, qs = [4, 6, 10, 16], [1.5, 2.0, 5.0, 9.0]
    table = D.renyi_table(x, y, L, grids, qs)
    assert table.shape == (4, 4)
    for a, g in enumerate(grids):
        for b, q in enumerate(qs):
            assert table[a, b] == D.renyi_entropy(x, y, L, g, g, q)


@pytest.mark.parametrize("q", [1.0, 0.5, -2.0])
def test_renyi_rejects_q_at_most_one(q: float):
    """q <= 1 is outside eq. (25)'s range: ValueError."""
    with pytest.raises(ValueError, match="q"):
        D.renyi_entropy(np.zeros(3), np.zeros(3), 1.0, 2, 2, q)


@pytest.mark.parametrize(("n", "grid"), [(500, 10), (1000, 14), (2000, 20), (5000, 32), (3, 1), (0, 1)])
def test_default_renyi_grid(n: int, grid: int):
    """About 5 particles per cell: round(sqrt(n/5)), at least 1 (the paper's 10 × 10 for N = 500)."""
    assert D.default_renyi_grid(n) == grid


# --------------------------------------------------------------------------------------------------------------------
# velocity dispersions


def test_pure_shear_flow_has_no_dispersion():
    """vy = -1.5 Ω x at random positions: c_r, c_theta, c_z, c_total and c_local all vanish to 1e-12 of the
    shear speed 1.5 Ω L (rounding of v + 1.5 Ω x), also at a nonzero shear offset."""
    rng = np.random.default_rng(3)
    box = D.Box(L=100.0, omega=OMEGA, shear_offset=31.7)
    pos = np.column_stack([rng.uniform(-50, 50, (1000, 2)), rng.normal(0, 1, 1000)])
    vel = np.zeros_like(pos)
    vel[:, 1] = -1.5 * OMEGA * pos[:, 0]
    c = D.velocity_dispersions(pos, vel, OMEGA)
    for key in ("c_r", "c_theta", "c_z", "c_total"):
        assert c[key] < 1e-12 * box.shear_velocity
    assert D.local_dispersion(pos, vel, box) < 1e-12 * box.shear_velocity


@pytest.mark.parametrize("shear", [True, False])
def test_gaussian_velocity_field(shear: bool):
    """A Gaussian field with σ = (2, 1, 0.5) mm/s per axis (about the shear flow when shear is on) gives each c
    within 3 standard errors: SE(σ̂) = σ/sqrt(2N) per axis and SE(c_total) = sqrt(Σ 2σ⁴/N)/(2 c_total)."""
    rng = np.random.default_rng(4)
    n, sigma = 20000, np.array([2e-3, 1e-3, 0.5e-3])
    pos = np.column_stack([rng.uniform(-50, 50, (n, 2)), np.zeros(n)])
    vel = rng.normal(0.0, 1.0, (n, 3)) * sigma + np.array([1e-3, -2e-3, 3e-4])  # plus a mean flow
    if shear:
        vel[:, 1] -= 1.5 * OMEGA * pos[:, 0]
    c = D.velocity_dispersions(pos, vel, OMEGA, shear=shear)
    for key, s in zip(("c_r", "c_theta", "c_z"), sigma, strict=True):
        assert abs(c[key] - s) < 3 * s / math.sqrt(2 * n), key
    total = math.sqrt(float(sigma @ sigma))
    se_total = math.sqrt(float(np.sum(2 * sigma**4)) / n) / (2 * total)
    assert abs(c["c_total"] - total) < 3 * se_total
    assert abs(c["c_total"] ** 2 - (c["c_r"] ** 2 + c["c_theta"] ** 2 + c["c_z"] ** 2)) < 1e-18


def test_dispersions_hand_computed():
    """Four particles with vx = ±a (twice each), vy - shear = b, b, -b, -b, vz = 0, 0, 0, 2c: population
    standard deviations (about the mean) a, b and c sqrt(3)/2; c_total the root of their squared sum."""
    a, b, c = 1e-3, 2e-3, 4e-3
    pos = np.array([[1.0, 0, 0], [-3.0, 1, 0], [7.0, 2, 0], [0.5, 3, 0]])
    vel = np.array([[a, b, 0], [-a, b, 0], [a, -b, 0], [-a, -b, 2 * c]])
    vel[:, 1] -= 1.5 * OMEGA * pos[:, 0]
    out = D.velocity_dispersions(pos, vel, OMEGA)
    assert out["c_r"] == pytest.approx(a, rel=1e-12) and out["c_theta"] == pytest.approx(b, rel=1e-9)
    assert out["c_z"] == pytest.approx(c * math.sqrt(3) / 2, rel=1e-12)
    assert out["c_total"] == pytest.approx(math.sqrt(a * a + b * b + 0.75 * c * c), rel=1e-9)


def test_toomre_q_standard_case():
    """Eq. (23) for the standard scene (a = 130000 km, τ = 0.25, r = 1 m, ρ = 900 kg/m³): Σ = 4/3 τ ρ r = 300
    kg/m², Ω = sqrt(GM/a³) = 1.31396e-4 s⁻¹; c_r = 1 mm/s gives Q = 1e-3 Ω / (3.36 G Σ) = 1.9531."""
    d = Scene.standard().derived
    assert abs(d["Sigma"] - 300.0) < 1e-9
    omega = math.sqrt(ringsim.SATURN_GM / (130000e3) ** 3)
    assert abs(d["Omega"] / omega - 1) < 1e-12
    q = D.toomre_q(1e-3, d["Omega"], d["Sigma"])
    assert abs(q - 1e-3 * omega / (3.36 * 6.6743e-11 * 300.0)) < 1e-12 * q
    assert abs(q - 1.9531) < 1e-4
    assert D.toomre_q(2e-3, d["Omega"], d["Sigma"]) == pytest.approx(2 * q, rel=1e-15)  # linear in c_r


def test_local_dispersion_of_noise():
    """Shear flow plus isotropic noise σ: E[c_local²] = 3 σ² k/(k+1) (each group of k+1 independent vectors loses
    one degree of freedom per axis to its mean). The mean of c_local² over 20 noise draws on fixed positions
    (N = 2000, k = 10) is within 4 standard errors of the mean of that value (SE from the 20 draws)."""
    rng = np.random.default_rng(5)
    n, sigma, k = 2000, 1e-3, 10
    box = D.Box(L=90.0, omega=OMEGA, shear_offset=-17.3)
    pos = np.column_stack([rng.uniform(-45, 45, (n, 2)), rng.normal(0, 1, n)])
    draws = []
    for _ in range(20):
        vel = rng.normal(0, sigma, (n, 3))
        vel[:, 1] -= 1.5 * OMEGA * pos[:, 0]
        draws.append(D.local_dispersion(pos, vel, box, k) ** 2)
    expected = 3 * sigma**2 * k / (k + 1)
    mean, se = np.mean(draws), np.std(draws, ddof=1) / math.sqrt(len(draws))
    assert abs(mean - expected) < 4 * se
    assert abs(mean / expected - 1) < 0.01  # and the statistical error itself is small


@pytest.mark.parametrize("shear", [True, False])
def test_local_dispersion_matches_brute_force(shear: bool):
    """local_dispersion equals the brute-force nearest-image implementation (image velocities from the image's own
    x and vy) to 1e-12, for k = 3 and 10, with particles crowding the x and y edges at a nonzero offset."""
    rng = np.random.default_rng(6)
    box = D.Box(L=40.0, omega=OMEGA, shear_offset=13.1, shear=shear)
    n = 300
    x = np.concatenate([rng.uniform(-20, 20, 150), rng.uniform(17, 20, 75), rng.uniform(-20, -17, 75)])
    pos = np.column_stack([x, rng.uniform(-20, 20, n), rng.normal(0, 0.5, n)])
    vel = rng.normal(0, 1e-3, (n, 3))
    if shear:
        vel[:, 1] -= 1.5 * OMEGA * pos[:, 0]
    for k in (3, 10):
        ref = brute_local(pos, vel, box, k)
        assert abs(D.local_dispersion(pos, vel, box, k) - ref) < 1e-12 * ref


def test_local_dispersion_pairs_across_the_sheared_boundary():
    """Pairs straddling x = ±L/2 at shear offset s = 0.3 L, in a pure shear flow: particle A at (L/2 - δ, y),
    B at (-L/2 + δ, y + s), whose x + L image lies 2δ from A (3 m from anything else), so with k = 1 every group
    is such a pair. Through the images c_local = 0 (< 1e-12 of 1.5 Ω L), whereas forgetting the image's vy shift
    gives |Δu| = 1.5 Ω L in each pair, i.e. c_local = 0.75 Ω L (brute force with that mistake)."""
    L, delta = 60.0, 0.2
    box = D.Box(L=L, omega=OMEGA, shear_offset=0.3 * L)
    ya = np.arange(-L / 2 + 1, L / 2, 3.0)  # 3 m apart along y, far more than 2δ
    a = np.column_stack([np.full(len(ya), L / 2 - delta), ya, np.zeros(len(ya))])
    b = np.column_stack([np.full(len(ya), -L / 2 + delta), ya + box.shear_offset, np.zeros(len(ya))])
    b[:, 1] -= L * np.floor((b[:, 1] + L / 2) / L)
    pos = np.concatenate([a, b])
    vel = np.zeros_like(pos)
    vel[:, 1] = -1.5 * OMEGA * pos[:, 0]
    c = D.local_dispersion(pos, vel, box, k=1)
    assert c < 1e-12 * box.shear_velocity
    wrong = brute_local(pos, vel, box, 1, image_vy_shift=False)
    assert wrong == pytest.approx(0.75 * OMEGA * L, rel=1e-12)
    # with noise σ each pair gives c_local² → 3σ²/2: the brute force agrees exactly
    rng = np.random.default_rng(7)
    vel += rng.normal(0, 1e-3, vel.shape)
    assert D.local_dispersion(pos, vel, box, k=1) == pytest.approx(brute_local(pos, vel, box, 1), rel=1e-12)


def test_local_dispersion_sparse_edge_particles():
    """Neighbours far beyond the first search margin: 390 particles in a small ball at the centre and 10 spread
    along y at x = L/2 - 1, whose 10 nearest neighbours are the other strip particles (through the y images) and
    the ball, some as far as L/2. The search must widen for those and count each particle once, by its nearest
    image: equal to the brute force to 1e-12."""
    rng = np.random.default_rng(12)
    box = D.Box(L=100.0, omega=OMEGA, shear_offset=37.0)
    ball = rng.normal(0, 1.0, (390, 3))
    strip = np.column_stack([np.full(10, 49.0), np.arange(10) * 10.0 - 45.0 + rng.uniform(0, 1, 10), np.zeros(10)])
    pos = np.concatenate([ball, strip])
    vel = rng.normal(0, 1e-3, pos.shape)
    vel[:, 1] -= 1.5 * OMEGA * pos[:, 0]
    ref = brute_local(pos, vel, box, 10)
    assert abs(D.local_dispersion(pos, vel, box) - ref) < 1e-12 * ref


def test_box_of_simulation_matches_core_images():
    """Box.of(sim) has the core's shear offset: a pair planted 1 % overlapping through the x + L image, by our
    convention, at a nonzero time, feels the core's contact force M ω0² ξ (probe_acceleration, to rounding: 1e-6),
    and find_clumps reports ξ/(r_i + r_j) = 0.01; with the opposite offset it would find no overlap at all."""
    scene = Scene(n_particles=2, tau=0.005, gravity=Gravity(law="none"))
    sim = Simulation(scene, positions=[[-5, 0, 0], [5, 7, 0]], velocities=np.zeros((2, 3)), radii=[1.0, 1.0])
    sim.run(0.3)
    box = D.Box.of(sim)
    L = sim.derived["L"]
    s_ref = (1.5 * sim.derived["Omega"] * L * sim.time + L / 2) % L - L / 2
    assert box.shear and abs(box.shear_offset - s_ref) < 1e-9 * L and abs(box.shear_offset) > 0.05 * L
    pos = np.array([[L / 2 - 0.5, 3.0, 0.0], [L / 2 - 0.5 + 1.98, 3.0, 0.0]])  # the second just outside x = L/2
    vel = np.zeros((2, 3))
    vel[:, 1] = -1.5 * box.omega * pos[:, 0]
    pos, vel = wrap_into_box(pos, vel, box)
    sim.set_state(pos, vel)
    acc, _ = sim.probe_acceleration(frame=False, gravity=False, contacts=True)
    expected = sim.derived["omega0"] ** 2 * 0.02 / 2  # M ω0² ξ / m with M = m/2, ξ = 0.02 m, no approach speed
    assert abs(acc[0, 0] + expected) < 1e-6 * expected and abs(acc[1, 0] - expected) < 1e-6 * expected
    clumps = D.find_clumps(sim.positions, sim.velocities, sim.radii, box, n_min=2)
    assert abs(clumps.max_overlap - 0.01) < 1e-12
    assert list(clumps.sizes) == [2]
    flipped = D.Box(box.L, box.omega, -box.shear_offset)
    assert D.find_clumps(sim.positions, sim.velocities, sim.radii, flipped, n_min=2).max_overlap == 0.0


# --------------------------------------------------------------------------------------------------------------------
# clumps


def clump_scene(shear: bool) -> tuple[D.Box, np.ndarray, np.ndarray, np.ndarray, list[np.ndarray], list[np.ndarray]]:
    """Seven lattice balls of touching spheres (r = 1 m, spacing 2.02 m: gaps 0.02 m < 0.05 (r_i + r_j)) of 57,
    44, 38, 31, 20, 19 and 7 members (the last two below n_min = 20), one straddling x = +L/2, one across
    y = -L/2 and one at the corner, each moving with its own common velocity (not the shear flow); 150 scattered
    single particles at least 3 m from everything; one planted pair overlapping by 1.3 %. Positions and velocities
    are then wrapped into the box by the core's rule. Returns (box, positions, velocities, radii, the members of
    each ball in the wrapped arrays, the unwrapped ball positions)."""
    rng = np.random.default_rng(8)
    L = 100.0
    box = D.Box(L=L, omega=OMEGA, shear_offset=23.7 if shear else 0.0, shear=shear)
    specs = [
        (57, (10.0, 5.0, 0.0)),
        (44, (L / 2 - 1.5, 20.0, 0.3)),  # straddles the shear-periodic x boundary
        (38, (-20.0, -L / 2 + 1.0, -0.2)),  # straddles y = ±L/2
        (31, (L / 2 - 1.2, L / 2 - 1.4, 0.0)),  # at a corner
        (20, (-30.0, 25.0, 0.0)),
        (19, (25.0, -25.0, 0.0)),
        (7, (-5.0, -35.0, 0.0)),
    ]
    balls = [lattice_ball(cnt, np.array(c), 2.02) for cnt, c in specs]
    vels = [np.tile(rng.normal(0, 1e-3, 3), (len(b), 1)) for b in balls]
    pos = np.concatenate(balls)
    vel = np.concatenate(vels)
    # planted overlapping pair, 1.3 % of r_i + r_j
    pair = np.array([[-35.0, -10.0, 0.0], [-35.0 + 2.0 * (1 - 0.013), -10.0, 0.0]])
    pos = np.concatenate([pos, pair])
    vel = np.concatenate([vel, np.zeros((2, 3))])
    singles = []
    while len(singles) < 150:
        p = np.array([*rng.uniform(-L / 2, L / 2, 2), rng.normal(0, 0.5)])
        cand = np.concatenate([pos, np.array(singles).reshape(-1, 3), p[None]])
        wp, _ = wrap_into_box(cand, np.zeros_like(cand), box)
        d = np.linalg.norm(
            [
                wp[:-1] - (wp[-1] + np.array([n * L, -n * box.shear_offset + m * L, 0.0]))
                for n in (-1, 0, 1)
                for m in (-2, -1, 0, 1, 2)
            ],
            axis=2,
        ).min()
        if d > 3.0:
            singles.append(p)
    singles_arr = np.array(singles)
    sv = rng.normal(0, 1e-3, (150, 3))
    sv[:, 1] -= 1.5 * OMEGA * singles_arr[:, 0]
    pos = np.concatenate([pos, singles_arr])
    vel = np.concatenate([vel, sv])
    radii = np.ones(len(pos))
    radii[-150:] = rng.uniform(0.5, 1.0, 150)
    # shuffle the particle order so that members are not contiguous
    perm = rng.permutation(len(pos))
    inv = np.argsort(perm)
    wpos, wvel = wrap_into_box(pos[perm], vel[perm], box)
    starts = np.cumsum([0] + [len(b) for b in balls])
    members = [np.sort(inv[starts[c] : starts[c + 1]]) for c in range(len(balls))]
    unwrapped = [pos[perm][m] for m in members]
    return box, wpos, wvel, radii[perm], members, unwrapped


@pytest.mark.parametrize("shear", [True, False])
def test_find_clumps_synthetic(shear: bool):
    """Five balls with at least n_min = 20 members are found as five clumps, labelled by decreasing size, with
    exactly their members, including those across x = ±L/2 (at shear offset 23.7 m), across y = ±L/2 and at the
    corner; the 19- and 7-member balls, the overlapping pair and the singles are not clumps. The unwrapped
    positions reproduce each ball as built (to 1e-9 m; max pairwise distance = the ball's diameter), the unwrapped
    velocities its common velocity (to 1e-12 of 1.5 Ω L), and max_overlap is the planted 0.013."""
    box, pos, vel, radii, members, unwrapped = clump_scene(shear)
    cl = D.find_clumps(pos, vel, radii, box, link_fraction=0.05, n_min=20)
    assert list(cl.sizes) == [57, 44, 38, 31, 20]
    for label in range(5):
        assert np.array_equal(np.flatnonzero(cl.labels == label), members[label])
        got = cl.unwrapped[members[label]]
        assert np.abs(got - unwrapped[label]).max() < 1e-9
        span = np.linalg.norm(got[:, None] - got[None], axis=2).max()
        built = np.linalg.norm(unwrapped[label][:, None] - unwrapped[label][None], axis=2).max()
        assert abs(span - built) < 1e-9 and span < 12.0
        v = cl.unwrapped_velocities[members[label]]
        assert np.abs(v - v[0]).max() < 1e-12 * 1.5 * OMEGA * box.L
    outside = cl.labels < 0
    assert outside.sum() == 19 + 7 + 2 + 150
    assert np.array_equal(cl.unwrapped[outside], pos[outside])
    assert np.array_equal(cl.unwrapped_velocities[outside], vel[outside])
    assert abs(cl.max_overlap - 0.013) < 1e-12
    # the straddling balls really were cut by the boundaries
    for label in (1, 2, 3):
        assert np.ptp(pos[members[label], 0]) > box.L / 2 or np.ptp(pos[members[label], 1]) > box.L / 2
    # the same groups as a brute-force friends-of-friends over all images
    groups = {frozenset(g) for g in brute_components(pos, radii, box, 0.05) if len(g) >= 20}
    assert groups == {frozenset(m.tolist()) for m in members[:5]}


def test_unwrapped_clump_is_recentred_into_the_box():
    """A ball straddling x = +L/2 whose lowest-index member lies across the boundary (wrapped to x ≈ -L/2): the
    unwrapped clump is still the ball as built around x = L/2 - 2 (to 1e-9 m), i.e. translated so that its mean
    lies in the box, and its velocities are the common velocity."""
    box = D.Box(L=80.0, omega=OMEGA, shear_offset=-29.0)
    built = lattice_ball(40, np.array([38.0, 3.0, 0.0]), 2.02)
    order = np.argsort(-built[:, 0], kind="stable")  # the member furthest out (x >= L/2) gets index 0
    built = built[order]
    assert built[0, 0] >= box.L / 2
    common = np.tile([2e-4, -1e-3, 0.0], (40, 1))
    pos, vel = wrap_into_box(built, common, box)
    cl = D.find_clumps(pos, vel, np.ones(40), box)
    assert list(cl.sizes) == [40]
    assert np.abs(cl.unwrapped - built).max() < 1e-9
    assert np.abs(cl.unwrapped_velocities - common).max() < 1e-12 * box.shear_velocity
    assert -box.L / 2 <= cl.unwrapped[:, 0].mean() < box.L / 2


def test_find_clumps_tie_order_and_no_clumps():
    """Equal-sized clumps are labelled by their smallest member index; with none of n_min members all labels are
    -1, sizes empty and the unwrapped arrays are the inputs."""
    box = D.Box(L=80.0, omega=OMEGA, shear_offset=5.0)
    a = lattice_ball(25, np.array([20.0, 0.0, 0.0]), 2.02)
    b = lattice_ball(25, np.array([-20.0, 0.0, 0.0]), 2.02)
    pos = np.concatenate([b[:1], a, b[1:]])  # b's first member has index 0
    vel = np.zeros_like(pos)
    cl = D.find_clumps(pos, vel, np.ones(50), box)
    assert list(cl.sizes) == [25, 25]
    assert cl.labels[0] == 0 and np.all(cl.labels[1:26] == 1) and np.all(cl.labels[26:] == 0)
    none = D.find_clumps(pos, vel, np.ones(50), box, n_min=26)
    assert none.sizes.size == 0 and np.all(none.labels == -1) and np.array_equal(none.unwrapped, pos)


# --------------------------------------------------------------------------------------------------------------------
# tracking


def series(spec: list[list[list[int]]], n: int) -> np.ndarray:
    """Labels (T, n) from, per sample, a list of member lists (clump c gets label c)."""
    lab = np.full((len(spec), n), -1)
    for k, clumps in enumerate(spec):
        for c, m in enumerate(clumps):
            lab[k, m] = c
    return lab


def track_summary(tracks: list[D.Track], labels: np.ndarray) -> list[tuple]:
    """Label-independent description: (start, end, samples, max_size, member sets)."""
    return [
        (
            t.start,
            t.end,
            tuple(t.samples),
            t.max_size,
            tuple(
                frozenset(np.flatnonzero(labels[k] == lab).tolist()) for k, lab in zip(t.samples, t.labels, strict=True)
            ),
        )
        for t in tracks
    ]


def test_tracks_do_not_depend_on_label_numbering():
    """Three clumps drifting in membership (A all along, B from samples 5 to 20, C from 10 to 12 then dissolving)
    give the same three tracks when the labels of each sample are permuted at random."""
    rng = np.random.default_rng(9)
    n, T = 300, 30
    times = np.arange(T) * 0.5
    spec = []
    for k in range(T):
        clumps = [list(range(k, 40 + k))]  # A slides: loses one member and gains one each sample
        if 5 <= k <= 20:
            clumps.append(list(range(100, 130 + (k % 3))))
        if 10 <= k <= 12:
            clumps.append(list(range(200, 225)))
        clumps = [clumps[i] for i in rng.permutation(len(clumps))]
        spec.append(clumps)
    lab = series(spec, n)
    shuffled = lab.copy()
    for k in range(T):
        perm = rng.permutation(10)
        shuffled[k] = np.where(lab[k] >= 0, perm[np.maximum(lab[k], 0)], -1)
    ref = track_summary(D.track_clumps(lab, times), lab)
    assert ref == track_summary(D.track_clumps(shuffled, times), shuffled)
    assert [(s, e, m) for s, e, _, m, _ in ref] == [(0.0, 14.5, 40), (2.5, 10.0, 32), (5.0, 6.0, 25)]
    tr = D.track_clumps(lab, times)
    assert tr[0].duration == 14.5 and len(tr[2].samples) == 3


def test_track_merge_larger_continues():
    """A (30) and B (20) merge into one clump of 50 at sample 5: A's track continues (shared 30 > 20), B's ends at
    sample 4, whichever labels they carry."""
    a, b = list(range(0, 30)), list(range(50, 70))
    spec = [[b, a]] * 5 + [[a + b]] * 5
    lab = series(spec, 100)
    tracks = D.track_clumps(lab, np.arange(10.0))
    assert [(t.start, t.end, t.max_size) for t in tracks] == [(0.0, 9.0, 50), (0.0, 4.0, 20)]
    assert set(np.flatnonzero(lab[0] == tracks[0].labels[0])) == set(a)


def test_track_split_larger_piece_continues():
    """A clump of 50 splits at sample 5 into 35 and 15 members: the 35 continue the track, the 15 start a new one."""
    big, piece = list(range(0, 35)), list(range(35, 50))
    spec = [[big + piece]] * 5 + [[piece, big]] * 5
    lab = series(spec, 60)
    tracks = D.track_clumps(lab, np.arange(10.0) / 10)
    assert [(t.start, t.end, t.max_size, len(t.samples)) for t in tracks] == [(0.0, 0.9, 50, 10), (0.5, 0.9, 15, 5)]
    assert set(np.flatnonzero(lab[9] == tracks[0].labels[-1])) == set(big)


def test_track_dissolve_and_reform_are_two_tracks():
    """A clump absent for two samples ends its track; the same members reforming later start a new one."""
    a = list(range(20))
    spec = [[a]] * 5 + [[]] * 2 + [[a]] * 3
    tracks = D.track_clumps(series(spec, 30), np.arange(10.0))
    assert [(t.start, t.end, t.duration) for t in tracks] == [(0.0, 4.0, 4.0), (7.0, 9.0, 2.0)]


@pytest.mark.parametrize("swap", [False, True])
def test_track_equal_split_goes_to_lowest_member_index(swap: bool):
    """A 50-member clump splitting into two halves of 25 (a tie in shared count) continues into the half holding
    the lowest particle index, whatever labels the halves carry."""
    low, high = list(range(10, 35)), list(range(35, 60))
    halves = [high, low] if swap else [low, high]
    lab = series([[low + high]] * 3 + [halves] * 3, 70)
    tracks = D.track_clumps(lab, np.arange(6.0))
    assert [(t.start, t.end) for t in tracks] == [(0.0, 5.0), (3.0, 5.0)]
    assert set(np.flatnonzero(lab[5] == tracks[0].labels[-1])) == set(low)


@pytest.mark.parametrize(("shared", "continues"), [(19, False), (20, True)])
def test_track_overlap_threshold(shared: int, continues: bool):
    """A 40-member clump replaced by a 40-member clump sharing `shared` members continues its track only if
    shared >= 0.5 × min(40, 40) = 20."""
    first = list(range(40))
    second = list(range(40 - shared, 80 - shared))
    tracks = D.track_clumps(series([[first]] * 3 + [[second]] * 3, 100), np.arange(6.0))
    assert len(tracks) == (1 if continues else 2)
    assert tracks[0].end == (5.0 if continues else 2.0)


# --------------------------------------------------------------------------------------------------------------------
# accretion summary


def accretion_series(intervals: list[tuple[float, float]], n: int = 100) -> tuple[np.ndarray, ...]:
    """Samples every 0.1 orbit over 0-30 orbits; clump c (25 members, its own) present for t in [t0, t1];
    impacts per particle 0.37 t; h_q = 0.9 - 0.001 t."""
    times = np.arange(301) * 0.1
    lab = np.full((len(times), n), -1)
    for c, (t0, t1) in enumerate(intervals):
        on = (times >= t0 - 1e-9) & (times <= t1 + 1e-9)
        lab[np.ix_(on, np.arange(25 * c, 25 * c + 25))] = c
    return times, lab, 0.9 - 0.001 * times, 0.37 * times


def test_accretion_summary_clump_after_discard():
    """A clump present from t = 12 to 15 with discard = 10: lives 3 orbits after the discard, so accreted_2 = 1,
    accreted_8 = 0; present at 31 of the 201 samples with t >= 10; T_acc = 12, N_acc = 0.37 × 12; mean H_q over
    t >= 10 is 0.9 - 0.001 × 20 (a linear series)."""
    times, lab, hq, imp = accretion_series([(12.0, 15.0)])
    s = D.accretion_summary(times, lab, hq, imp, discard=10.0)
    assert s["accreted_2"] == 1.0 and s["accreted_8"] == 0.0
    assert s["aggregate_time_fraction"] == pytest.approx(31 / 201, abs=1e-15)
    assert s["T_acc"] == pytest.approx(12.0, abs=1e-12)
    assert s["N_acc"] == pytest.approx(0.37 * 12.0, rel=1e-12)
    assert s["mean_H_q"] == pytest.approx(0.9 - 0.001 * 20.0, abs=1e-12)


def test_accretion_summary_discard_window():
    """A clump living from t = 3 to 6 (inside the discarded 10 orbits): no method-1 accretion and no post-discard
    presence, but it is the first aggregate (≥ 2 orbits): T_acc = 3, N_acc = 0.37 × 3. A clump from 9 to 11.5
    (2.5 orbits, 1.5 after the discard) counts for method 2 (16 samples: 10.0 ... 11.5) but not method 1."""
    times, lab, hq, imp = accretion_series([(3.0, 6.0)])
    s = D.accretion_summary(times, lab, hq, imp, discard=10.0)
    assert (s["accreted_2"], s["accreted_8"], s["aggregate_time_fraction"]) == (0.0, 0.0, 0.0)
    assert s["T_acc"] == pytest.approx(3.0, abs=1e-12) and s["N_acc"] == pytest.approx(1.11, rel=1e-12)
    times, lab, hq, imp = accretion_series([(9.0, 11.5)])
    s = D.accretion_summary(times, lab, hq, imp, discard=10.0)
    assert s["accreted_2"] == 0.0
    assert s["aggregate_time_fraction"] == pytest.approx(16 / 201, abs=1e-15)
    assert s["T_acc"] == pytest.approx(9.0, abs=1e-12)


def test_accretion_summary_short_and_long_clumps():
    """A 1-orbit clump (12-13) is no aggregate for any method; a later one from 14 to 24 (10 orbits) gives
    accreted_2 = accreted_8 = 1, time fraction 101/201 and T_acc = 14 (not 12); with discard = 16 (τ <= 0.1) the
    same clump lives 8 orbits after the discard, still accreted_8, and the fraction is 81/141."""
    times, lab, hq, imp = accretion_series([(12.0, 13.0), (14.0, 24.0)])
    s = D.accretion_summary(times, lab, hq, imp, discard=10.0)
    assert (s["accreted_2"], s["accreted_8"]) == (1.0, 1.0)
    assert s["aggregate_time_fraction"] == pytest.approx(101 / 201, abs=1e-15)
    assert s["T_acc"] == pytest.approx(14.0, abs=1e-12) and s["N_acc"] == pytest.approx(0.37 * 14, rel=1e-12)
    s = D.accretion_summary(times, lab, hq, imp, discard=16.0)
    assert s["accreted_8"] == 1.0
    assert s["aggregate_time_fraction"] == pytest.approx(81 / 141, abs=1e-15)


def test_accretion_summary_tells_aggregates_from_wakes():
    """A wake-like group that is always there but exchanges a tenth of its 40 members every 0.1 orbit keeps a
    step-to-step overlap of 90 % (a track following it lasts the whole run), yet after 0.6 orbit fewer than half of
    any sample's members are still in it: no aggregate by any method. The same group with fixed members is one."""
    times = np.arange(301) * 0.1
    n = 400
    drifting = np.full((len(times), n), -1)
    fixed = np.full((len(times), n), -1)
    for k in range(len(times)):
        drifting[k, (np.arange(40) + 4 * k) % n] = 0
        fixed[k, :40] = 0
    hq, imp = 0.9 - 0.001 * times, 0.37 * times
    assert max(tr.duration for tr in D.track_clumps(drifting, times)) == pytest.approx(30.0)
    life, _ = D.clump_survival(drifting, times)
    assert life.max() == pytest.approx(0.5, abs=1e-9)  # 40 - 4·5 = 20 kept at 0.5 orbit, 16 < 20 at 0.6
    s = D.accretion_summary(times, drifting, hq, imp, discard=10.0)
    assert (s["accreted_2"], s["aggregate_time_fraction"], s["T_acc"]) == (0.0, 0.0, math.inf)
    s = D.accretion_summary(times, fixed, hq, imp, discard=10.0)
    assert (s["accreted_2"], s["accreted_8"], s["aggregate_time_fraction"], s["T_acc"]) == (1.0, 1.0, 1.0, 0.0)


def test_accretion_summary_without_clumps_or_samples():
    """No clumps: T_acc = N_acc = inf, no accretion, fraction 0; a run shorter than the discard: mean_H_q and the
    fraction are NaN."""
    times, lab, hq, imp = accretion_series([])
    s = D.accretion_summary(times, lab, hq, imp, discard=10.0)
    assert s["T_acc"] == math.inf and s["N_acc"] == math.inf
    assert (s["accreted_2"], s["accreted_8"], s["aggregate_time_fraction"]) == (0.0, 0.0, 0.0)
    s = D.accretion_summary(times[:50], lab[:50], hq[:50], imp[:50], discard=10.0)
    assert math.isnan(s["mean_H_q"]) and math.isnan(s["aggregate_time_fraction"])


def watched_stop(times: np.ndarray, lab: np.ndarray, discard: float) -> float | None:
    """Where a run watching for its accretion (ringsim.run.runner.AccretionWatch, looked for every orbit) stops: the
    time of the confirming clump's sample, or None."""
    from ringsim.run.runner import AccretionWatch

    watch = AccretionWatch(discard, n_min=20)
    for k in range(10, len(times) + 1, 10):
        seen = watch.confirmed({"time": list(times[:k]), "clump_label": list(lab[:k])})
        if seen is not None:
            return seen
    return None


@pytest.mark.parametrize(
    ("intervals", "confirmed"),
    [
        ([(12.0, 15.0)], 12.0),  # seen after the discard, kept 3 orbits
        ([(3.0, 6.0)], None),  # only inside the discarded start
        ([(3.0, 14.0)], 10.0),  # from inside the discard on: the first post-discard sample confirms it
        ([(12.0, 13.0), (14.0, 24.0)], 14.0),  # a 1-orbit clump first
        ([(9.0, 11.5)], None),  # 1.5 orbits after the discard
        ([(27.0, 30.0)], 27.0),  # confirmed at the last sample
        ([], None),
    ],
)
def test_a_watched_run_stops_where_the_whole_run_accretes(intervals, confirmed):
    """As samples arrive, the watch finds the first clump after the discarded start that keeps its members 2
    orbits, exactly when the whole run's accretion_summary says it accreted; on the samples up to where it stops,
    the summary's accreted_2, T_acc and N_acc are those of the whole run."""
    times, lab, hq, imp = accretion_series(intervals)
    whole = D.accretion_summary(times, lab, hq, imp, discard=10.0)
    seen = watched_stop(times, lab, 10.0)
    assert seen == (pytest.approx(confirmed) if confirmed is not None else None)
    assert whole["accreted_2"] == (1.0 if confirmed is not None else 0.0)
    if confirmed is not None:
        stop = int(np.searchsorted(times, confirmed + 2.0 - 1e-9)) + 1  # the samples a stopped run keeps (at least)
        stop = min(len(times), int(math.ceil(stop / 10.0)) * 10 + 1)
        part = D.accretion_summary(times[:stop], lab[:stop], hq[:stop], imp[:stop], discard=10.0)
        for key in ("accreted_2", "T_acc", "N_acc"):
            assert part[key] == whole[key]


def test_a_watched_run_agrees_with_the_whole_run_on_random_clumps():
    """Random clumps of random lives and members (some drifting like wakes) over 200 draws: the watch stops iff
    the whole run accretes, at its first post-discard aggregate."""
    rng = np.random.default_rng(11)
    times = np.arange(201) * 0.1
    for _ in range(200):
        lab = np.full((len(times), 60), -1)
        for c in range(rng.integers(0, 4)):
            t0 = rng.uniform(0, 19)
            life = rng.exponential(1.5)
            drift = int(rng.integers(0, 4))
            for k in np.flatnonzero((times >= t0) & (times <= t0 + life)):
                lab[k, (np.arange(20 * c, 20 * c + 20) + drift * (k % 7)) % 60] = c
        whole = D.accretion_summary(times, lab, np.zeros(len(times)), times, discard=5.0)
        life, _ = D.clump_survival(lab, times, horizon=2.0)
        post = np.flatnonzero((times >= 5.0 - 1e-9) & (life >= 2.0 - 1e-9))
        seen = watched_stop(times, lab, 5.0)
        assert (seen is not None) == (whole["accreted_2"] == 1.0)
        if seen is not None:
            assert seen == pytest.approx(times[post[0]])


# --------------------------------------------------------------------------------------------------------------------
# one aggregate: shape and spin


def ellipsoid_members(theta_deg: float, a: float = 11.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cubic lattice points (spacing 1 m, spheres r = 0.5 m) inside the ellipsoid a : 0.6 a : 0.5 a, built in its
    body frame and rotated by θ about z, centred at (30, -12, 0.3)."""
    b, c = 0.6 * a, 0.5 * a
    g = np.arange(-math.ceil(a), math.ceil(a) + 1, dtype=float)
    p = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    p = p[(p[:, 0] / a) ** 2 + (p[:, 1] / b) ** 2 + (p[:, 2] / c) ** 2 <= 1.0]
    t = math.radians(theta_deg)
    rot = np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])
    radii = np.full(len(p), 0.5)
    return p @ rot.T + np.array([30.0, -12.0, 0.3]), radii, 900.0 * 4 / 3 * math.pi * radii**3


@pytest.mark.parametrize("theta", [35.0, -70.0, 89.0, 0.0])
def test_aggregate_ellipsoid_shape(theta: float):
    """An ellipsoid of ~1670 lattice spheres with a : b : c = 1 : 0.6 : 0.5 recovers b/a and c/a within 3 %, a
    within 3 % of 11 m (lattice graininess at the surface) and its long-axis angle within 2° (the body-frame
    lattice is symmetric under the axis reflections, so the principal axes are the body axes)."""
    pos, radii, masses = ellipsoid_members(theta)
    assert 1500 < len(pos) < 2000
    out = D.aggregate_properties(pos, np.zeros_like(pos), np.zeros_like(pos), masses, radii, OMEGA, False)
    assert abs(out["b_over_a"] / 0.6 - 1) < 0.03
    assert abs(out["c_over_a"] / 0.5 - 1) < 0.03
    assert abs(out["a"] / 11.0 - 1) < 0.03
    assert abs(out["long_axis_angle_deg"] - theta) < 2.0
    assert -90.0 < out["long_axis_angle_deg"] <= 90.0
    assert out["n_members"] == len(pos) and out["mass"] == pytest.approx(masses.sum(), rel=1e-14)


def test_aggregate_angle_range():
    """A long axis at 120° (equivalently -60°) is reported as -60°, at -100° as 80°: the range (-90, 90]."""
    for theta, expected in ((120.0, -60.0), (-100.0, 80.0)):
        pos, radii, masses = ellipsoid_members(theta, a=6.0)
        out = D.aggregate_properties(pos, np.zeros_like(pos), np.zeros_like(pos), masses, radii, OMEGA, False)
        assert abs(out["long_axis_angle_deg"] - expected) < 1e-6


def test_aggregate_own_sphere_moments():
    """The spheres' own second moments (1/5) m r²: one sphere of radius r is a sphere, a = b = c = r; two touching
    spheres along y give T_yy = 2 m r² + (2/5) m r², T_xx = T_zz = (2/5) m r², so a = sqrt(6) r, b/a = c/a =
    1/sqrt(6), long axis at 90°."""
    r, m = 1.3, np.array([5.0, 5.0])
    one = D.aggregate_properties(np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)), m[:1], [r], OMEGA, True)
    assert one["a"] == pytest.approx(r, rel=1e-12) and one["b_over_a"] == one["c_over_a"] == pytest.approx(1.0)
    pos = np.array([[4.0, 2.0 - r, 1.0], [4.0, 2.0 + r, 1.0]])
    two = D.aggregate_properties(pos, np.zeros((2, 3)), np.zeros((2, 3)), m, [r, r], OMEGA, False)
    assert two["a"] == pytest.approx(math.sqrt(6) * r, rel=1e-12)
    assert two["b_over_a"] == pytest.approx(1 / math.sqrt(6), rel=1e-12)
    assert two["c_over_a"] == pytest.approx(1 / math.sqrt(6), rel=1e-12)
    assert two["long_axis_angle_deg"] == 90.0
    assert two["spin_z_over_omega"] == pytest.approx(1.0, abs=1e-12)  # at rest: synchronous


def test_aggregate_rigid_rotation_spin():
    """Unequal spheres rotating rigidly, v = ω × (r - r_c) + V (r_c the centre of mass) with ω = (2e-6, -1e-6,
    0.7 Ω): without spins (ω_z + Ω)/Ω = 1.7 to 1e-10; a non-rotating aggregate gives exactly synchronous 1; with
    use_spins the mean of the members' spin_z / Ω."""
    rng = np.random.default_rng(10)
    pos = lattice_ball(60, np.array([3.0, -4.0, 0.0]), 2.1) + rng.normal(0, 0.02, (60, 3))
    radii = rng.uniform(0.8, 1.05, 60)
    masses = 900 * 4 / 3 * math.pi * radii**3
    rc = masses @ pos / masses.sum()
    w = np.array([2e-6, -1e-6, 0.7 * OMEGA])
    common = np.array([1e-3, -3e-3, 2e-4])
    vel = np.cross(w, pos - rc) + common
    spins = rng.normal(0, 1e-3, (60, 3))
    out = D.aggregate_properties(pos, vel, spins, masses, radii, OMEGA, use_spins=False)
    assert abs(out["spin_z_over_omega"] - 1.7) < 1e-10
    still = D.aggregate_properties(pos, np.tile(common, (60, 1)), spins, masses, radii, OMEGA, use_spins=False)
    assert abs(still["spin_z_over_omega"] - 1.0) < 1e-12
    with_spins = D.aggregate_properties(pos, vel, spins, masses, radii, OMEGA, use_spins=True)
    assert with_spins["spin_z_over_omega"] == pytest.approx(np.mean(spins[:, 2]) / OMEGA, rel=1e-13)


# --------------------------------------------------------------------------------------------------------------------
# size bins and impact speeds


def test_size_bin_edges_logarithmic():
    """Edges from 0.5 to 5 m in 3 bins: exact end points and a constant ratio 10^(1/3); bad ranges raise."""
    e = D.size_bin_edges(0.5, 5.0, 3)
    assert len(e) == 4 and e[0] == 0.5 and e[-1] == 5.0
    assert np.allclose(e[1:] / e[:-1], 10 ** (1 / 3), rtol=1e-14, atol=0)
    with pytest.raises(ValueError):
        D.size_bin_edges(1.0, 1.0)


def test_impact_speed_table():
    """A hand-made impact log over three bins: bin pair (0, 0) with speeds 3, 4 -> rms sqrt(12.5), 2 impacts;
    (0, 2) with 2 and 6 (one listed as (2, 0)) -> sqrt(20), 2 impacts, on both sides; (1, 2) with 1.5; (1, 1)
    none -> NaN, 0. A radius equal to the last edge falls in the last bin, one equal to edge 1 in bin 1."""
    e = D.size_bin_edges(0.5, 5.0, 3)
    radii = np.array([0.5, 0.7, e[1], 2.0, 5.0, 4.0])  # bins 0, 0, 1, 1, 2, 2
    i = np.array([0, 1, 0, 4, 2, 3])
    j = np.array([1, 0, 5, 1, 5, 3])
    speed = np.array([3.0, 4.0, 2.0, 6.0, 1.5, 9.0])
    rms, count = D.impact_speed_table(i, j, speed, radii, e)
    expected_count = np.array([[2, 0, 2], [0, 1, 1], [2, 1, 0]])
    assert np.array_equal(count, expected_count)
    assert rms[0, 0] == pytest.approx(math.sqrt(12.5), rel=1e-15)
    assert rms[0, 2] == rms[2, 0] == pytest.approx(math.sqrt(20.0), rel=1e-15)
    assert rms[1, 2] == rms[2, 1] == pytest.approx(1.5, rel=1e-15)
    assert rms[1, 1] == pytest.approx(9.0, rel=1e-15)
    assert np.isnan(rms[0, 1]) and np.isnan(rms[2, 2])


def test_dispersions_by_size():
    """Each bin's dispersions equal velocity_dispersions of its members exactly (bins [e_k, e_k+1), last one
    closed), an empty bin is NaN, and "n" counts the members."""
    rng = np.random.default_rng(11)
    e = D.size_bin_edges(0.5, 5.0, 3)
    radii = np.concatenate([rng.uniform(0.5, e[1], 100), rng.uniform(e[2], 5.0, 50), [5.0]])
    pos = rng.uniform(-40, 40, (151, 3))
    vel = rng.normal(0, 1e-3, (151, 3))
    vel[:, 1] -= 1.5 * OMEGA * pos[:, 0]
    out = D.dispersions_by_size(pos, vel, radii, OMEGA, e)
    assert list(out["n"]) == [100, 0, 51]
    for k, sel in ((0, radii < e[1]), (2, radii >= e[2])):
        ref = D.velocity_dispersions(pos[sel], vel[sel], OMEGA)
        for key in ("c_r", "c_theta", "c_z", "c_total"):
            assert out[key][k] == ref[key]
    assert all(math.isnan(out[key][1]) for key in ("c_r", "c_theta", "c_z", "c_total"))


# --------------------------------------------------------------------------------------------------------------------
# a real state


def test_real_state_against_brute_force():
    """On the standard 500-particle state after 0.2 orbits (frame hill, nonzero offset): local_dispersion and the
    friends-of-friends groups (n_min = 2) and deepest overlap equal the brute-force nearest-image versions; H_q
    of the 10 × 10 grid lies in (0.9, 1) (a nearly uniform ring: Poisson counts of mean 5 give about 0.95)."""
    sim = Simulation(Scene(a_km=130000))
    sim.run(0.2)
    box = D.Box.of(sim)
    pos, vel, radii = np.array(sim.positions), np.array(sim.velocities), np.array(sim.radii)
    ref = brute_local(pos, vel, box, 10)
    assert abs(D.local_dispersion(pos, vel, box) - ref) < 1e-12 * ref
    cl = D.find_clumps(pos, vel, radii, box, n_min=2)
    groups = {frozenset(g) for g in brute_components(pos, radii, box, 0.05) if len(g) >= 2}
    assert groups == {frozenset(np.flatnonzero(cl.labels == c).tolist()) for c in range(len(cl.sizes))}
    assert len(groups) > 5
    dist, _, _ = brute_images(pos, box)
    rsum = radii[:, None] + radii[None, :]
    np.fill_diagonal(dist, np.inf)
    assert abs(cl.max_overlap - max(0.0, float(np.max(1 - dist / rsum)))) < 1e-12
    h = D.renyi_entropy(pos[:, 0], pos[:, 1], box.L, 10, 10, 5.0)
    assert 0.9 < h < 1.0
