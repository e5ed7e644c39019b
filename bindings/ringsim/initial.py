"""Prepared initial conditions: a pre-assembled aggregate of identical spheres (SI units, rotating frame).

The core draws its own particles from a scene's seed; the hard cases of an aggregate that already exists (its
long-term spin, its crossing of the shear-periodic boundary) need particles placed by hand and passed as
``Simulation(scene, positions=..., velocities=..., radii=..., spins=...)``.

* :func:`packed_aggregate`: n spheres on a close-packed lattice inside an ellipsoid, moving as one rigid body
  (synchronous or with a chosen spin) on the shear flow at its centre.
* :func:`friction_spins`: the particle spins of members co-rotating with that body (frame with friction).
* :func:`tau_for_box_side`: the optical depth that gives a wanted box side L for n spheres.
* :func:`into_box`: replaces positions outside the box by their shear-periodic images (an aggregate straddling
  x = ±L/2 or y = ±L/2), as the core's constructor takes only positions inside the box.

A scene using these must have ``n_particles = n``, ``sizes.radius = radius`` (the core takes the given radii, but
the scene's derived quantities should describe the same particles), the same ``density``, and a ``tau`` such that
the box side L = sqrt(n π r² / tau) holds the aggregate and satisfies eq. (11) for ``gravity.r_grav``:
D_clump < r_grav < min(L/2, L - D_clump), D_clump = 2 (n r³ / 0.6)^(1/3). :func:`tau_for_box_side` gives that tau.

Conventions (as the core): x radial (outwards), y along the orbit, z vertical; velocities in the rotating frame,
where the shear flow is vy = -1.5 Ω x; spins are inertial angular velocities in rotating axes (rad/s), so a
sphere that does not turn in the rotating frame has spin (0, 0, Ω).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree

FloatArray = npt.NDArray[np.float64]

# Relative widening of the lattice for spacing >= 1: rounding (positions of tens of m, differences of 2 m) could
# otherwise make a touching pair overlap by ~1e-15 m, which the core's constructor refuses. 1e-9 of 2 m is 2 nm,
# six orders below the residual overlaps of self-gravitating contacts (eq. 29, ~1e-3 m).
_TOUCH_PAD = 1e-9
LATTICES = ("fcc", "hcp")


def _lattice(kind: str, extent: float) -> FloatArray:
    """Sites of a close-packed lattice of unit nearest-neighbour distance within |x|, |y|, |z| <= extent, with a
    site at the origin."""
    m = int(math.ceil(extent)) + 2
    if kind == "fcc":
        # simple cubic points of side 1/sqrt(2) with an even index sum: nearest neighbours at distance 1
        i, j, k = np.meshgrid(*(np.arange(-2 * m, 2 * m + 1),) * 3, indexing="ij")
        even = (i + j + k) % 2 == 0
        pts = np.stack([i[even], j[even], k[even]], axis=1).astype(np.float64) / math.sqrt(2.0)
    elif kind == "hcp":
        # triangular layers of unit side, stacked A B A B at height sqrt(2/3); B shifted to the triangle centres
        grid = np.meshgrid(np.arange(-2 * m, 2 * m + 1), np.arange(-2 * m, 2 * m + 1), np.arange(-m, m + 1))
        col, row, layer = (a.ravel().astype(np.float64) for a in grid)
        b = np.mod(layer, 2)
        x = col + 0.5 * row + 0.5 * b
        y = (math.sqrt(3.0) / 2.0) * row + (math.sqrt(3.0) / 6.0) * b
        z = math.sqrt(2.0 / 3.0) * layer
        pts = np.stack([x, y, z], axis=1)
    else:
        raise ValueError(f"lattice = {kind!r} is not allowed: must be one of {', '.join(LATTICES)}")
    keep = np.all(np.abs(pts) <= extent, axis=1)
    return np.asarray(pts[keep], dtype=np.float64)


def packed_aggregate(
    n: int,
    radius: float,
    *,
    omega: float,
    density: float = 900.0,
    spacing: float = 1.0,
    shape: Sequence[float] = (1.0, 1.0, 1.0),
    centre: Sequence[float] = (0.0, 0.0, 0.0),
    spin_z_over_omega: float = 1.0,
    common_velocity: Sequence[float] = (0.0, 0.0, 0.0),
    lattice: str = "fcc",
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """A pre-assembled aggregate: n identical spheres on a close-packed lattice, moving as one rigid body.

    n: number of spheres (>= 1). radius: m. omega: Ω, s⁻¹, the orbital frequency of the scene
    (``scene.derived["Omega"]``). density: kg/m³, the scene's particle density; identical spheres have equal
    masses, so it does not change the returned arrays (it is checked to be positive and keeps the call in step
    with the scene it is meant for). spacing: nearest-neighbour centre distance in diameters 2 r; 1.0 puts the
    neighbours exactly in touch (widened by 1e-9 so that rounding never makes an overlap), a value slightly
    below 1 (e.g. 0.999) compresses the contacts by (1 - spacing) 2 r, which can start the aggregate near the
    residual overlap that self-gravity sets (eq. 29, raised by the weight of the body above a contact) instead
    of letting it fall in by that much. Match it to the settled overlap: a body of 48 spheres at 180 000 km
    (ω0/Ω = 400) settles at 3.3e-4 of 2 r, so 0.999 over-compresses it and it rebounds. The core's constructor
    refuses overlapping particles: build the simulation with spacing 1 and pass the compressed arrays to
    ``sim.set_state`` (same time, same velocities), which takes them. shape: relative semi-axes (x, y, z) of
    the ellipsoid holding the aggregate, e.g. (1.3, 1.0, 0.9) for a radially elongated body; only ratios
    matter. centre: m, the centre of mass; it may lie anywhere (near or across x = ±L/2 too): pass the result
    through :func:`into_box` before the core's constructor. spin_z_over_omega: the body's inertial spin ω_z/Ω;
    1 is synchronous rotation, no rotation in the rotating frame. common_velocity: m/s, added to every member
    (a uniform vx = Ω A gives the whole body a radial epicycle of amplitude A). lattice: "fcc" (cubic axes
    along x, y, z) or "hcp" (close-packed layers in the x-y plane), before the alignment turn below.

    The members are the n lattice sites nearest the centre in the ellipsoidal metric Σ_k (x_k/shape_k)²
    (ties broken deterministically), translated so that their mean is `centre` and, for an anisotropic `shape`,
    turned so that their second-moment principal axes lie along x, y, z in the order of `shape` (a finite cut
    is otherwise tilted by a few degrees, which would start a libration about the radial alignment).

    Returns (positions (n, 3) m, velocities (n, 3) m/s in the rotating frame, radii (n,) m). The velocities are
    the rigid rotation about the z axis through the centre at (spin_z_over_omega - 1) Ω (the rotation relative
    to the frame), plus the shear flow at the centre, (0, -1.5 Ω x_centre, 0), the same for every member (a rigid
    body, not the local shear of each member), plus common_velocity. For the matching particle spins (friction
    on) use :func:`friction_spins`.

    A scene using these must set ``n_particles = n`` and a tau such that the box side
    L = sqrt(n π r² / tau) holds the aggregate and eq. (11) holds: D_clump < r_grav < min(L/2, L - D_clump),
    D_clump = 2 (n r³ / 0.6)^(1/3) (:func:`tau_for_box_side`).
    """
    if not (isinstance(n, int | np.integer) and n >= 1):
        raise ValueError(f"n = {n!r} is not allowed: must be an integer >= 1")
    for name, value in (("radius", radius), ("density", density), ("spacing", spacing), ("omega", omega)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} = {value!r} is not allowed: must be finite and > 0")
    shp = np.asarray(shape, dtype=np.float64).reshape(3)
    if not np.all(np.isfinite(shp) & (shp > 0.0)):
        raise ValueError(f"shape = {tuple(shape)!r} is not allowed: three finite numbers > 0")
    c = np.asarray(centre, dtype=np.float64).reshape(3)
    v0 = np.asarray(common_velocity, dtype=np.float64).reshape(3)
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(v0)) and math.isfinite(spin_z_over_omega)):
        raise ValueError("centre, common_velocity and spin_z_over_omega must be finite")

    # The ellipsoid holding n sites at filling factor ~0.74 has semi-axes ~ shape · (n/0.74)^(1/3) / 2 in units
    # of the site distance (volume per site 1/sqrt(2)); gather sites well beyond that.
    scale = shp / float(np.prod(shp)) ** (1.0 / 3.0)
    extent = float(scale.max()) * (0.5 * (n / 0.74) ** (1.0 / 3.0) + 2.0) * 1.5
    sites = _lattice(lattice, extent)
    metric = np.einsum("ij,ij->i", sites / scale, sites / scale)
    order = np.lexsort((sites[:, 2], sites[:, 1], sites[:, 0], np.round(metric, 9)))
    if len(order) < n:  # cannot happen with the margin above; kept as a guard
        raise RuntimeError(f"lattice of {len(order)} sites is too small for n = {n}")
    chosen = sites[order[:n]]
    chosen = chosen - chosen.mean(axis=0)
    if len(np.unique(shp)) > 1 and n > 2:
        # A finite lattice cut has its principal axes a few degrees off the ellipsoid's (the sites on the last
        # shell are not symmetric): turn the body so its second-moment axes lie along x, y, z, ordered like
        # `shape` (the longest along the largest entry). An aggregate elongated along x then starts at the
        # radial alignment, with no libration from a tilt.
        _, vec = np.linalg.eigh(chosen.T @ chosen)  # eigenvalues ascending
        target = np.argsort(np.argsort(shp, kind="stable"), kind="stable")  # rank of each axis of `shape`
        rot = vec[:, target]  # column k: the principal axis to put along axis k
        if np.linalg.det(rot) < 0.0:
            rot[:, 0] = -rot[:, 0]
        chosen = chosen @ rot

    d = 2.0 * radius * spacing * ((1.0 + _TOUCH_PAD) if spacing >= 1.0 else 1.0)
    rel = chosen * d
    positions = rel + c
    if spacing >= 1.0 and n > 1:
        dmin = float(cKDTree(positions).query(positions, k=2)[0][:, 1].min())
        if dmin < 2.0 * radius:  # guard for the promise to the core's constructor
            raise RuntimeError(f"packing produced a centre distance {dmin!r} m below 2 r = {2 * radius!r} m")

    w_rel = (spin_z_over_omega - 1.0) * omega  # rad/s, rotation relative to the frame
    velocities = np.empty((n, 3))
    velocities[:, 0] = -w_rel * rel[:, 1]
    velocities[:, 1] = w_rel * rel[:, 0] - 1.5 * omega * c[0]
    velocities[:, 2] = 0.0
    velocities += v0
    radii = np.full(n, float(radius))
    return positions, velocities, radii


def friction_spins(n: int, omega: float, spin_z_over_omega: float = 1.0) -> FloatArray:
    """(n, 3) inertial particle spins (rad/s, rotating axes) of members co-rotating with an aggregate of spin
    ω_z = spin_z_over_omega Ω about z: (0, 0, spin_z_over_omega Ω) each, no sliding at their contacts. omega: Ω,
    s⁻¹. Only used with friction on (the core integrates spins only then)."""
    if not (isinstance(n, int | np.integer) and n >= 1):
        raise ValueError(f"n = {n!r} is not allowed: must be an integer >= 1")
    spins = np.zeros((n, 3))
    spins[:, 2] = spin_z_over_omega * omega
    return spins


def tau_for_box_side(n: int, radius: float, L: float) -> float:
    """The optical depth τ = n π r² / L² (dimensionless) that gives the box side L (m) for n spheres of radius r
    (m): the core sets L = sqrt(Σ π r² / τ)."""
    if not (n >= 1 and radius > 0.0 and L > 0.0):
        raise ValueError(f"need n >= 1, radius > 0 and L > 0, got {n!r}, {radius!r}, {L!r}")
    return n * math.pi * radius * radius / (L * L)


def into_box(
    positions: npt.ArrayLike, velocities: npt.ArrayLike, L: float, omega: float, shear_offset: float = 0.0
) -> tuple[FloatArray, FloatArray]:
    """Positions (m) and rotating-frame velocities (m/s) replaced by their images in [-L/2, L/2)² (copies).

    The box convention of the core (core/box.hpp): the image of a particle at x + L sits at y - s and has
    vy - 1.5 Ω L, with s the shear offset at that time (m; 0 at t = 0, the time the core's constructor takes
    the particles). First x, then y (plain periodicity) is reduced. L: box side, m; omega: Ω, s⁻¹."""
    p = np.array(positions, dtype=np.float64, copy=True).reshape(-1, 3)
    v = np.array(velocities, dtype=np.float64, copy=True).reshape(-1, 3)
    half = 0.5 * L
    k = -np.floor((p[:, 0] + half) / L)  # image translation in units of L
    p[:, 0] += k * L
    at_edge = p[:, 0] >= half  # rounding can leave x at exactly +L/2: the core wants [-L/2, L/2)
    k[at_edge] -= 1.0
    p[at_edge, 0] -= L
    p[:, 1] -= k * shear_offset
    v[:, 1] -= k * 1.5 * omega * L
    p[:, 1] -= L * np.floor((p[:, 1] + half) / L)
    p[p[:, 1] >= half, 1] -= L
    return p, v
