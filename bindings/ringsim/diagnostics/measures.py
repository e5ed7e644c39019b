"""Diagnostics of a shearing-box state (Karjalainen & Salo 2004, Section 3; docs/model.md).

All quantities are SI (m, s, kg) in the rotating frame of the box: x radial, y along the orbit, z vertical,
the box ``[-L/2, L/2)²`` shear-periodic in x and periodic in y (see :class:`Box`). Times of sample series
(tracking, accretion summary) are in orbital periods.

* Renyi entropy H_q of the particle counts on a grid (eq. 25): :func:`renyi_entropy`, :func:`renyi_table`.
* Velocity dispersions about the shear flow, globally, by size and among nearest neighbours, and Toomre's Q
  (eq. 23): :func:`velocity_dispersions`, :func:`dispersions_by_size`, :func:`local_dispersion`, :func:`toomre_q`.
* Clumps (friends-of-friends through the shear-periodic images), their tracking across samples and the three
  accretion measures of Section 3 with T_acc and N_acc (eqs. 32-33): :func:`find_clumps`, :func:`track_clumps`,
  :func:`accretion_summary`; spin and ellipsoid shape of one aggregate: :func:`aggregate_properties`.
* Impact counts as the paper counts them (every pair impact once for each of its two particles):
  :func:`impacts_per_particle`; impact speeds by size bin: :func:`size_bin_edges`, :func:`impact_speed_table`.

Image convention (as in core/box.hpp): the image of a particle at x + L sits at y - s(t) and has vy - 1.5 Ω L.
Image translations are labelled by integers (n, m): T(n, m) maps (x, y, vy) to
(x + n L, y - n s + m L, vy - n 1.5 Ω L). The peculiar velocity v + 1.5 Ω x (0, 1.5 Ω x, 0 added) is the same for
all images of a particle.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components
from scipy.spatial import cKDTree

from ringsim._core import IMPACT_CAPTURE_GAP, G

if TYPE_CHECKING:
    from ringsim.simulation import Simulation

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

TOOMRE_CONSTANT = 3.36  # eq. (23)
_TIME_TOLERANCE = 1e-9  # orbits: sample times are sums of float steps; durations compare with this slack


# --------------------------------------------------------------------------------------------------------------------
# The box


@dataclass(frozen=True)
class Box:
    """Geometry of the shearing box at one instant.

    ``L`` (m) box side; ``omega`` (s⁻¹) orbital frequency; ``shear_offset`` (m) s(t) = 1.5 Ω L t reduced to
    [-L/2, L/2): the image at x + L sits at y - s(t); ``shear`` False for a plain periodic box (frame "inertial":
    no y or vy shift of the images).
    """

    L: float
    omega: float
    shear_offset: float
    shear: bool = True

    @property
    def shear_velocity(self) -> float:
        """m/s: 1.5 Ω L (0 without shear); the image at x + L has vy minus this."""
        return 1.5 * self.omega * self.L if self.shear else 0.0

    @classmethod
    def of(cls, sim: Simulation) -> Box:
        """The box of a simulation at its current time (same offset as the core's ShearingBox::offset)."""
        d = sim.derived
        return cls.at(float(d["L"]), float(d["Omega"]), sim.time, sim.scene.frame == "hill")

    @classmethod
    def at(cls, L: float, omega: float, time: float, shear: bool = True) -> Box:
        """The box of side L (m) and orbital frequency omega (s⁻¹) at `time` (s), e.g. of a stored snapshot."""
        s = 0.0
        if shear:
            s = math.fmod(1.5 * omega * L * time, L)
            if s >= 0.5 * L:
                s -= L
            if s < -0.5 * L:
                s += L
        return cls(L=L, omega=omega, shear_offset=s, shear=shear)

    @property
    def _s(self) -> float:
        return self.shear_offset if self.shear else 0.0


def _translate(
    pos: FloatArray, vel: FloatArray | None, n: IntArray, m: IntArray, box: Box
) -> tuple[FloatArray, FloatArray | None]:
    """Applies the image translations T(n, m) particle by particle (copies)."""
    p = pos.copy()
    p[:, 0] += n * box.L
    p[:, 1] += -n * box._s + m * box.L
    if vel is None:
        return p, None
    v = vel.copy()
    v[:, 1] -= n * box.shear_velocity
    return p, v


def _wrap_shifts(pos: FloatArray, box: Box) -> tuple[IntArray, IntArray]:
    """(n, m) of the translation that brings each position into [-L/2, L/2)² (first x, then y)."""
    L = box.L
    n = -np.floor((pos[:, 0] + 0.5 * L) / L).astype(np.int64)
    y = pos[:, 1] - n * box._s
    m = -np.floor((y + 0.5 * L) / L).astype(np.int64)
    return n, m


def _wrapped(pos: FloatArray, vel: FloatArray, box: Box) -> tuple[FloatArray, FloatArray]:
    """Positions and velocities of the images in the box."""
    n, m = _wrap_shifts(pos, box)
    if not (n.any() or m.any()):
        return pos, vel
    p, v = _translate(pos, vel, n, m, box)
    assert v is not None
    return p, v


def _extended(pos: FloatArray, box: Box, margin: float) -> tuple[FloatArray, IntArray, IntArray, IntArray]:
    """The particles (in the box, first, in order) plus their images within `margin` of the box in x and y.

    Returns (points (M, 3), source particle (M,), n (M,), m (M,)) with point = T(n, m) source. Any margin up to L
    is complete: for each x shift the wrapped y and its ±L copies cover [-3L/2, 3L/2)."""
    L, half, s = box.L, 0.5 * box.L, box._s
    x, y = pos[:, 0], pos[:, 1]
    idx = np.arange(len(pos))
    pts, src, ns, ms = [pos], [idx], [np.zeros(len(pos), np.int64)], [np.zeros(len(pos), np.int64)]
    for n in (-1, 0, 1):
        if n == 0:
            sel = idx
        else:
            sel = idx[(x + n * L < half + margin) & (x + n * L >= -half - margin)]
        if not len(sel):
            continue
        yn = y[sel] - n * s
        m0 = -np.floor((yn + half) / L).astype(np.int64)
        yn = yn + m0 * L
        for dm in (-1, 0, 1):
            if n == 0 and dm == 0:
                continue
            yy = yn + dm * L
            keep = (yy < half + margin) & (yy >= -half - margin)
            if not keep.any():
                continue
            k = sel[keep]
            p = pos[k].copy()
            p[:, 0] += n * L
            p[:, 1] = yy[keep]
            pts.append(p)
            src.append(k)
            ns.append(np.full(len(k), n, np.int64))
            ms.append(m0[keep] + dm)
    return np.concatenate(pts), np.concatenate(src), np.concatenate(ns), np.concatenate(ms)


def _nearest_shift(pi: FloatArray, pj: FloatArray, box: Box) -> tuple[IntArray, IntArray]:
    """(n, m) such that T(n, m) pj is the nearest image of pj to pi (both in the box; as core/box.hpp)."""
    L = box.L
    n = np.rint((pi[:, 0] - pj[:, 0]) / L).astype(np.int64)
    dy = pi[:, 1] - pj[:, 1] + n * box._s
    m = np.rint(dy / L).astype(np.int64)
    return n, m


# --------------------------------------------------------------------------------------------------------------------
# Renyi entropy (eq. 25)


def _cell_counts(x: FloatArray, y: FloatArray, L: float, m_x: int, m_y: int) -> npt.NDArray[np.int64]:
    half = 0.5 * L
    xw = x - L * np.floor((x + half) / L)
    yw = y - L * np.floor((y + half) / L)
    ix = np.clip(np.floor((xw + half) * (m_x / L)).astype(np.int64), 0, m_x - 1)
    iy = np.clip(np.floor((yw + half) * (m_y / L)).astype(np.int64), 0, m_y - 1)
    return np.bincount(ix * m_y + iy, minlength=m_x * m_y)


def _renyi_from_counts(counts: npt.NDArray[np.int64], q: float) -> float:
    c = counts[counts > 0].astype(np.float64)
    p = c / c.sum()
    pmax = p.max()
    log_sum = q * math.log(pmax) + math.log(float(np.sum((p / pmax) ** q)))  # log Σ p^q without underflow
    return log_sum / ((1.0 - q) * math.log(counts.size))


def _check_renyi(n: int, m_x: int, m_y: int, q: float) -> None:
    if not q > 1.0:
        raise ValueError(f"q = {q!r} is not allowed: the Renyi exponent must be > 1")
    if m_x < 1 or m_y < 1 or m_x * m_y < 2:
        raise ValueError(f"grid {m_x} x {m_y} is not allowed: needs m_x, m_y >= 1 and at least 2 cells")
    if n == 0:
        raise ValueError("no particles")


def renyi_entropy(x: npt.ArrayLike, y: npt.ArrayLike, L: float, m_x: int, m_y: int, q: float) -> float:
    """Normalised Renyi entropy H_q of eq. (25), dimensionless in [0, 1].

    H_q = log(Σ_l p_l^q) / ((1 - q) log m), m = m_x m_y, p_l the fraction of particles in cell l of an m_x × m_y
    grid over [-L/2, L/2)² (x, y in m; L in m). q > 1. Positions outside the box are wrapped into it by plain
    periodicity (the core keeps particles in the box, so at most rounding is involved)."""
    xa, ya = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    _check_renyi(len(xa), m_x, m_y, q)
    return _renyi_from_counts(_cell_counts(xa, ya, L, m_x, m_y), q)


def renyi_table(x: npt.ArrayLike, y: npt.ArrayLike, L: float, grids: Sequence[int], qs: Sequence[float]) -> FloatArray:
    """H_q (eq. 25) for square grids m_x = m_y = g in `grids` (rows) and exponents `qs` (columns)."""
    xa, ya = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    out = np.empty((len(grids), len(qs)))
    for a, g in enumerate(grids):
        for q in qs:
            _check_renyi(len(xa), int(g), int(g), float(q))
        counts = _cell_counts(xa, ya, L, int(g), int(g))
        for b, q in enumerate(qs):
            out[a, b] = _renyi_from_counts(counts, float(q))
    return out


def default_renyi_grid(n: int) -> int:
    """m_x = m_y giving about 5 particles per cell: round(sqrt(n/5)), at least 1 (10 for n = 500)."""
    return max(1, int(round(math.sqrt(n / 5.0))))


# --------------------------------------------------------------------------------------------------------------------
# Velocity dispersions


def _peculiar(positions: FloatArray, velocities: FloatArray, omega: float, shear: bool) -> FloatArray:
    u = np.array(velocities, dtype=np.float64, copy=True)
    if shear:
        u[:, 1] += 1.5 * omega * positions[:, 0]
    return u


def velocity_dispersions(
    positions: npt.ArrayLike, velocities: npt.ArrayLike, omega: float, shear: bool = True
) -> dict[str, float]:
    """Velocity dispersions about the mean, m/s: "c_r" of vx, "c_theta" of vy + 1.5 Ω x (vy alone without
    shear), "c_z" of vz (population standard deviations), "c_total" = sqrt(c_r² + c_θ² + c_z²). NaN if empty."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    u = _peculiar(pos, np.asarray(velocities, dtype=np.float64).reshape(-1, 3), omega, shear)
    if len(u) == 0:
        return {"c_r": math.nan, "c_theta": math.nan, "c_z": math.nan, "c_total": math.nan}
    c = u.std(axis=0)
    return {
        "c_r": float(c[0]),
        "c_theta": float(c[1]),
        "c_z": float(c[2]),
        "c_total": float(math.sqrt(float(c @ c))),
    }


def toomre_q(c_r: float, omega: float, sigma: float) -> float:
    """Toomre's Q of eq. (23): c_r Ω / (3.36 G Σ), with c_r in m/s, Ω in s⁻¹, Σ in kg/m²."""
    return c_r * omega / (TOOMRE_CONSTANT * G * sigma)


def _knn(pos: FloatArray, box: Box, k: int) -> IntArray:
    """Indices (N, k+1) of each particle's k+1 nearest particles through the images (itself included), 3-D;
    positions in the box."""
    n = len(pos)
    L, half = box.L, 0.5 * box.L
    edge = np.minimum(half - np.abs(pos[:, 0]), half - np.abs(pos[:, 1]))  # distance to the box edge in x, y
    margin = min(L, 2.0 * math.sqrt((k + 1) * L * L / (math.pi * n)))  # twice the mean 2-D k+1 radius
    ext, src, _, _ = _extended(pos, box, margin)
    dist, idx = cKDTree(ext).query(pos, k=k + 1)
    out = src[idx]
    # a query ball reaching past the images gathered (clumpy state): the found distance bounds the true one, so
    # gathering images that far out is complete; only those particles are queried again
    bad = np.flatnonzero(dist[:, -1] > margin + edge)
    if len(bad):
        margin = min(L, float(np.max(dist[bad, -1] - edge[bad])) * (1 + 1e-9) + 1e-9 * L)
        ext, src, _, _ = _extended(pos, box, margin)
        tree = cKDTree(ext)
        dist[bad], idx_bad = tree.query(pos[bad], k=k + 1)
        out[bad] = src[idx_bad]
        far = np.flatnonzero(dist[:, -1] >= half)
        if len(far):  # two images of one particle are >= L apart: repeats only when reaching as far as L/2
            out[far] = _unique_knn(tree, src, pos[far], k)
    return np.asarray(out, dtype=np.int64)


def _unique_knn(tree: cKDTree, src: IntArray, pos: FloatArray, k: int) -> IntArray:
    """k+1 nearest distinct particles (each by its nearest image) from a tree of images (up to 9 per particle)."""
    kq = min(tree.n, 9 * (k + 1))
    _, idx = tree.query(pos, k=kq)
    s = src[idx]
    order = np.argsort(s, axis=1, kind="stable")  # stable: the nearest image first among repeats
    ss = np.take_along_axis(s, order, axis=1)
    repeat_sorted = np.zeros_like(ss, dtype=bool)
    repeat_sorted[:, 1:] = ss[:, 1:] == ss[:, :-1]
    repeat = np.empty_like(repeat_sorted)
    np.put_along_axis(repeat, order, repeat_sorted, axis=1)
    chosen = ~repeat & (np.cumsum(~repeat, axis=1) <= k + 1)
    return np.asarray(s[chosen].reshape(len(pos), k + 1), dtype=np.int64)


def local_dispersion(positions: npt.ArrayLike, velocities: npt.ArrayLike, box: Box, k: int = 10) -> float:
    """Local velocity dispersion c_local, m/s.

    For each particle i, the group of i and its k nearest neighbours (3-D distance, through the shear-periodic
    images); u = v + 1.5 Ω x is each member's peculiar velocity (the same for all images of a particle, so
    image-consistent by construction; u = v without shear). c_local = sqrt(mean over all i and group members of
    |u - ū_group|²), 3-D like c_total. Uncorrelated noise of σ per axis gives σ sqrt(3 k/(k + 1)); a pure shear
    flow gives 0. Needs k < N."""
    return float(math.sqrt(float(np.mean(local_dispersion_by_particle(positions, velocities, box, k) ** 2))))


def local_dispersion_by_particle(
    positions: npt.ArrayLike, velocities: npt.ArrayLike, box: Box, k: int = 10
) -> FloatArray:
    """Per particle i, the rms deviation (m/s) of its group (i and its k nearest neighbours) from the group's mean
    peculiar velocity: :func:`local_dispersion` is the rms of these over all particles (Table 4 bins them by size)."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    vel = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
    if not 1 <= k < len(pos):
        raise ValueError(f"k = {k!r} is not allowed: needs 1 <= k < N = {len(pos)}")
    pos, vel = _wrapped(pos, vel, box)
    u = _peculiar(pos, vel, box.omega, box.shear)
    group = u[_knn(pos, box, k)]  # (N, k+1, 3)
    dev = group - group.mean(axis=1, keepdims=True)
    return np.sqrt(np.mean(np.einsum("ijk,ijk->ij", dev, dev), axis=1))


def size_bin_edges(r_min: float, r_max: float, bins: int = 3) -> FloatArray:
    """Logarithmically spaced radius bin edges (m), bins + 1 values from r_min to r_max (exact end points)."""
    if not (0.0 < r_min < r_max) or bins < 1:
        raise ValueError(f"size bins need 0 < r_min < r_max and bins >= 1, got {r_min!r}, {r_max!r}, {bins!r}")
    return np.geomspace(r_min, r_max, bins + 1)


def _size_bin(radii: FloatArray, edges: FloatArray) -> IntArray:
    """Bin index of each radius in [edges[k], edges[k+1]) (last bin closed); -1 outside."""
    b = np.searchsorted(edges, radii, side="right") - 1
    b = np.where(radii == edges[-1], len(edges) - 2, b)
    return np.where((b >= 0) & (b < len(edges) - 1), b, -1)


def dispersions_by_size(
    positions: npt.ArrayLike,
    velocities: npt.ArrayLike,
    radii: npt.ArrayLike,
    omega: float,
    edges: npt.ArrayLike,
    shear: bool = True,
) -> dict[str, FloatArray]:
    """:func:`velocity_dispersions` (m/s) within each radius bin [edges[k], edges[k+1]) (last bin closed):
    arrays "c_r", "c_theta", "c_z", "c_total" (NaN for an empty bin) and "n" (members per bin)."""
    pos = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    vel = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
    e = np.asarray(edges, dtype=np.float64)
    b = _size_bin(np.asarray(radii, dtype=np.float64), e)
    out = {key: np.full(len(e) - 1, math.nan) for key in ("c_r", "c_theta", "c_z", "c_total")}
    out["n"] = np.bincount(b[b >= 0], minlength=len(e) - 1).astype(np.float64)
    for k in range(len(e) - 1):
        sel = b == k
        if sel.any():
            for key, value in velocity_dispersions(pos[sel], vel[sel], omega, shear).items():
                out[key][k] = value
    return out


# What an impact is, for the variables' long names (the definition: ringsim.simulation.ContactOnsets).
IMPACT = (
    "impacts (one per approach: a pair that parts with negative Hill energy and comes back within "
    f"{IMPACT_CAPTURE_GAP:g} of the smaller radius makes no new one)"
)
# The by-size impact speeds of a run file and of the gathered results: name -> (units, long_name)
IMPACT_SPEEDS_BY_SIZE: dict[str, tuple[str, str]] = {
    "impact_speed_by_size": (
        "m s-1",
        "rms normal approach speed of impacts between size bins after the discarded start",
    ),
    "impact_relative_speed_by_size": (
        "m s-1",
        "rms relative speed |v_i - v_j| of impacts between size bins after the discarded start (Table 4's v_imp)",
    ),
}


def impacts_per_particle(pair_impacts: float, n: int) -> float:
    """Impacts per particle of `pair_impacts` impacts among `n` particles, the paper's convention ("impacts per
    particle", Table 3 and N_acc of eq. 33): each impact between two particles is one impact of each of them, so
    one pair impact among n particles is 2/n impacts per particle."""
    return 2.0 * pair_impacts / n


def impact_speed_table(
    i: npt.ArrayLike, j: npt.ArrayLike, speed: npt.ArrayLike, radii: npt.ArrayLike, edges: npt.ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """(rms normal impact speed in m/s, number of impacts), both (bins, bins) and symmetric, of the impact log
    (i, j, speed) of :meth:`Simulation.drain_impacts`, by the radius bins of the two particles (NaN where none).
    Entry [a, b] counts each impact between a particle of bin a and one of bin b once (so does [b, a])."""
    e = np.asarray(edges, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    bins = len(e) - 1
    bi = _size_bin(r[np.asarray(i, dtype=np.int64)], e)
    bj = _size_bin(r[np.asarray(j, dtype=np.int64)], e)
    v2 = np.asarray(speed, dtype=np.float64) ** 2
    ok = (bi >= 0) & (bj >= 0)
    bi, bj, v2 = bi[ok], bj[ok], v2[ok]
    lo, hi = np.minimum(bi, bj), np.maximum(bi, bj)
    key = lo * bins + hi
    count = np.bincount(key, minlength=bins * bins).reshape(bins, bins).astype(np.float64)
    sum_sq = np.bincount(key, weights=v2, minlength=bins * bins).reshape(bins, bins)
    count = count + np.triu(count, 1).T
    sum_sq = sum_sq + np.triu(sum_sq, 1).T
    with np.errstate(invalid="ignore", divide="ignore"):
        rms = np.where(count > 0, np.sqrt(sum_sq / np.where(count > 0, count, 1.0)), math.nan)
    return rms, count


# --------------------------------------------------------------------------------------------------------------------
# Clumps


@dataclass
class Clumps:
    """Friends-of-friends clumps of one state (see :func:`find_clumps`).

    ``labels`` (N,) clump index 0..K-1 by decreasing member count (ties: smallest member index first), -1 outside
    clumps; ``sizes`` (K,) member counts; ``unwrapped`` (N, 3) m, positions made image-consistent within each clump
    (each member moved by the image translations along the links, the clump's mean then translated into the box;
    other particles: their given positions); ``unwrapped_velocities`` (N, 3) m/s, with the matching image vy
    shifts; ``max_overlap`` largest ξ/(r_i + r_j) of all overlapping pairs (0 if none)."""

    labels: npt.NDArray[np.int64]
    sizes: npt.NDArray[np.int64]
    unwrapped: FloatArray
    unwrapped_velocities: FloatArray
    max_overlap: float


def _close_pairs(pos: FloatArray, box: Box, cutoff: float) -> tuple[IntArray, IntArray, FloatArray]:
    """Unordered pairs (i < j) whose nearest-image 3-D distance is at most `cutoff` (< L/2), with the
    separation vectors p_i - image(p_j). Positions in the box."""
    n = len(pos)
    ext, src, _, _ = _extended(pos, box, cutoff * (1.0 + 1e-9) + 1e-12 * box.L)
    pairs = cKDTree(ext).query_pairs(cutoff, output_type="ndarray")
    a, b = pairs[:, 0], pairs[:, 1]  # a < b: a is a particle itself (originals come first) or both are images
    keep = a < n  # a pair of two images repeats a pair of a particle and an image
    a, b = a[keep], b[keep]
    i, j = a, src[b]
    sep = ext[a] - ext[b]
    keep = i != j
    i, j, sep = i[keep], j[keep], sep[keep]
    flip = i > j
    i, j = np.where(flip, j, i), np.where(flip, i, j)
    sep = np.where(flip[:, None], -sep, sep)
    _, first = np.unique(i * n + j, return_index=True)
    return i[first], j[first], sep[first]


def find_clumps(
    positions: npt.ArrayLike,
    velocities: npt.ArrayLike,
    radii: npt.ArrayLike,
    box: Box,
    link_fraction: float = 0.05,
    n_min: int = 20,
) -> Clumps:
    """Friends-of-friends clumps (positions m, velocities m/s, radii m).

    Particles i and j are linked when their nearest-image gap d - (r_i + r_j) < link_fraction (r_i + r_j), through
    the shear-periodic images (so a clump across x = ±L/2 at any shear offset, or across y = ±L/2, is one clump);
    a clump is a connected component of at least n_min members. Also reports the deepest overlap ξ/(r_i + r_j)."""
    pos0 = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    vel0 = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
    r = np.asarray(radii, dtype=np.float64)
    n = len(r)
    empty = Clumps(np.full(n, -1, np.int64), np.zeros(0, np.int64), pos0.copy(), vel0.copy(), 0.0)
    if n == 0:
        return empty
    wn, wm = _wrap_shifts(pos0, box)
    pos, _ = _translate(pos0, None, wn, wm, box)
    cutoff = 2.0 * float(r.max()) * (1.0 + link_fraction)
    if cutoff >= 0.5 * box.L:
        raise ValueError(f"link distance {cutoff!r} m is not below L/2 = {0.5 * box.L!r} m")
    i, j, sep = _close_pairs(pos, box, cutoff)
    d = np.sqrt(np.einsum("ij,ij->i", sep, sep))
    rsum = r[i] + r[j]
    max_overlap = float(max(0.0, float(np.max((rsum - d) / rsum)))) if len(d) else 0.0
    link = d < (1.0 + link_fraction) * rsum
    i, j = i[link], j[link]
    graph = coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n)).tocsr()
    _, comp = connected_components(graph, directed=False)
    _, first, sizes = np.unique(comp, return_index=True, return_counts=True)  # first: smallest member index
    big = np.flatnonzero(sizes >= n_min)
    if not len(big):
        empty.max_overlap = max_overlap
        return empty
    big = big[np.lexsort((first[big], -sizes[big]))]
    new_label = np.full(len(sizes), -1, np.int64)
    new_label[big] = np.arange(len(big))
    labels = new_label[comp]
    roots = first[big]

    # Spanning tree of each clump by breadth-first search from a virtual node n linked to the roots; the image
    # shift of each member is the sum of the nearest-image shifts along its tree path (pointer jumping).
    tree_rows = np.concatenate([i, np.full(len(roots), n)])
    tree_cols = np.concatenate([j, roots])
    g = coo_matrix((np.ones(len(tree_rows)), (tree_rows, tree_cols)), shape=(n + 1, n + 1)).tocsr()
    _, pred = breadth_first_order(g, n, directed=False, return_predecessors=True)
    pred = pred[:n]
    member = labels >= 0
    anc = np.where(member & (pred >= 0) & (pred < n), pred, -1)
    child = np.flatnonzero(anc >= 0)
    acc = np.zeros((n, 2), np.int64)
    en, em = _nearest_shift(pos[anc[child]], pos[child], box)
    acc[child, 0], acc[child, 1] = en, em
    while True:
        live = np.flatnonzero(anc >= 0)
        if not len(live):
            break
        up = anc[live]
        acc[live] += acc[up]
        anc[live] = anc[up]
    # translate each clump so that its mean position lies in the box
    K = len(big)
    lab = labels[member]
    xu = pos[member, 0] + acc[member, 0] * box.L
    yu = pos[member, 1] - acc[member, 0] * box._s + acc[member, 1] * box.L
    xc = np.bincount(lab, weights=xu, minlength=K) / sizes[big]
    yc = np.bincount(lab, weights=yu, minlength=K) / sizes[big]
    cn = -np.floor((xc + 0.5 * box.L) / box.L).astype(np.int64)
    cm = -np.floor((yc - cn * box._s + 0.5 * box.L) / box.L).astype(np.int64)
    acc[member, 0] += cn[lab]
    acc[member, 1] += cm[lab]
    shift_n = np.where(member, wn + acc[:, 0], 0)
    shift_m = np.where(member, wm + acc[:, 1], 0)
    up, uv = _translate(pos0, vel0, shift_n, shift_m, box)
    assert uv is not None
    return Clumps(labels, sizes[big].astype(np.int64), up, uv, max_overlap)


# --------------------------------------------------------------------------------------------------------------------
# Tracking and accretion


@dataclass
class Track:
    """One clump followed across samples: ``start``, ``end`` (orbits) first and last sample time, ``samples``
    the sample indices, ``labels`` the clump label at each of them, ``max_size`` the largest member count."""

    start: float
    end: float
    samples: npt.NDArray[np.int64]
    labels: npt.NDArray[np.int64]
    max_size: int

    @property
    def duration(self) -> float:
        """Orbits, end - start."""
        return self.end - self.start


def track_clumps(labels: npt.ArrayLike, times: npt.ArrayLike, overlap: float = 0.5) -> list[Track]:
    """Tracks of clumps through a series of labels (T, N) (as :attr:`Clumps.labels`) at times (T,) in orbits.

    Between consecutive samples, candidate continuations are the pairs (clump at k, clump at k+1) sharing at least
    overlap × min(size_k, size_{k+1}) members; they are accepted greedily by decreasing shared count (ties by the
    smallest member index of the earlier, then the later clump, so the result does not depend on the label
    numbering), each clump continuing at most one track and each track at most one clump. On a merge the track
    contributing most members continues, on a split the piece keeping most members does; other clumps start new
    tracks, and a clump with no continuation ends its track. Tracks are ordered by start sample, then by the
    smallest member index of their first clump."""
    lab = np.asarray(labels, dtype=np.int64)
    t = np.asarray(times, dtype=np.float64)
    if lab.ndim != 2 or len(t) != len(lab):
        raise ValueError("labels must be (T, N) with times (T,)")
    T, n = lab.shape
    idx = np.arange(n)
    # per sample: label values present, their sizes and smallest member index
    info: list[tuple[IntArray, IntArray, IntArray]] = []
    for k in range(T):
        sel = lab[k] >= 0
        values, first, sizes = np.unique(lab[k][sel], return_index=True, return_counts=True)
        info.append((values, sizes, idx[sel][first]))
    tracks: list[dict[str, list[int]]] = []
    open_track: dict[int, int] = {}  # label at the previous sample -> index into tracks
    for k in range(T):
        values, sizes, firsts = info[k]
        new_open: dict[int, int] = {}
        if k > 0 and open_track and len(values):
            pv, ps, pf = info[k - 1]
            both = (lab[k - 1] >= 0) & (lab[k] >= 0)
            a_pos = np.searchsorted(pv, lab[k - 1][both])
            b_pos = np.searchsorted(values, lab[k][both])
            key, shared = np.unique(a_pos * len(values) + b_pos, return_counts=True)
            a_i, b_i = key // len(values), key % len(values)
            ok = shared >= overlap * np.minimum(ps[a_i], sizes[b_i])
            a_i, b_i, shared = a_i[ok], b_i[ok], shared[ok]
            order = np.lexsort((firsts[b_i], pf[a_i], -shared))
            taken_a: set[int] = set()
            taken_b: set[int] = set()
            for q in order:
                a, b = int(a_i[q]), int(b_i[q])
                if a in taken_a or b in taken_b:
                    continue
                taken_a.add(a)
                taken_b.add(b)
                tr = open_track[int(pv[a])]
                tracks[tr]["samples"].append(k)
                tracks[tr]["labels"].append(int(values[b]))
                tracks[tr]["sizes"].append(int(sizes[b]))
                new_open[int(values[b])] = tr
        for b in np.argsort(firsts, kind="stable"):
            v = int(values[b])
            if v in new_open:
                continue
            tracks.append({"samples": [k], "labels": [v], "sizes": [int(sizes[b])], "first": [int(firsts[b])]})
            new_open[v] = len(tracks) - 1
        open_track = new_open
    tracks.sort(key=lambda tr: (tr["samples"][0], tr["first"][0]))
    return [
        Track(
            start=float(t[tr["samples"][0]]),
            end=float(t[tr["samples"][-1]]),
            samples=np.asarray(tr["samples"], np.int64),
            labels=np.asarray(tr["labels"], np.int64),
            max_size=max(tr["sizes"]),
        )
        for tr in tracks
    ]


def clump_survival(
    labels: npt.ArrayLike, times: npt.ArrayLike, n_min: int = 20, keep: float = 0.5, horizon: float = 8.0
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """How long a clump keeps its particles: for each sample k, the longest time (orbits, up to `horizon`) for
    which some clump at k keeps at least max(n_min, keep × its size) of its members together in one clump at every
    later sample; and the sample index where that ends. (survival (T,), end (T,); 0 and k where no clump.)

    This is what tells an aggregate from a wake: both are dense groups in contact, but a wake exchanges its
    particles within about an orbit, while an aggregate keeps them; following tracks by a step-to-step overlap
    alone would let a track drift through successive wakes."""
    lab = np.asarray(labels, dtype=np.int64)
    t = np.asarray(times, dtype=np.float64)
    survival = np.zeros(len(t))
    end = np.arange(len(t), dtype=np.int64)
    for k in range(len(t)):
        for c in np.unique(lab[k][lab[k] >= 0]):
            core = np.flatnonzero(lab[k] == c)
            need = max(n_min, keep * len(core))
            last = k
            for k2 in range(k + 1, len(t)):
                held = lab[k2, core]
                held = held[held >= 0]
                if len(held) < need:
                    break
                values, counts = np.unique(held, return_counts=True)
                if counts.max() < need:
                    break
                core = core[lab[k2, core] == values[counts.argmax()]]
                last = k2
                if t[last] - t[k] >= horizon - _TIME_TOLERANCE:
                    break
            if t[last] - t[k] > survival[k]:
                survival[k], end[k] = t[last] - t[k], last
    return survival, end


def first_lasting_clump(
    labels: npt.ArrayLike, times: npt.ArrayLike, n_min: int = 20, survival: float = 2.0
) -> tuple[int | None, int]:
    """The first sample whose clump keeps its members `survival` orbits (as :func:`clump_survival` judges it)
    among the samples seen so far, and the number of samples already decided (those with `survival` orbits after
    them): (its index or None, decided). A run watching for its accretion calls it as samples arrive, on the
    samples not yet decided: what it finds is what the whole run gives, since a decided sample's survival cannot
    change."""
    t = np.asarray(times, dtype=np.float64)
    life, _ = clump_survival(labels, t, n_min, horizon=survival)
    decided = t <= t[-1] - survival + _TIME_TOLERANCE
    lasting = np.flatnonzero(decided & (life >= survival - _TIME_TOLERANCE))
    if len(lasting):
        return int(lasting[0]), int(lasting[0])
    return None, int(decided.sum())


def accretion_summary(
    times: npt.ArrayLike,
    labels: npt.ArrayLike,
    h_q: npt.ArrayLike,
    impacts_per_particle: npt.ArrayLike,
    discard: float,
    survival: tuple[float, float] = (2.0, 8.0),
    n_min: int = 20,
) -> dict[str, float]:
    """The accretion measures of Section 3 for one run, from samples at `times` (T,) in orbits.

    labels (T, N) clump labels; h_q (T,) the default Renyi entropy; impacts_per_particle (T,) cumulative impacts
    per particle; discard (orbits) the discarded start. An aggregate is a clump that keeps at least half of its
    members (and n_min) together for survival[0] orbits (:func:`clump_survival`). Returns
    "accreted_<s>" for s in survival ("accreted_2", "accreted_8"; 1.0 or 0.0): a clump seen at t ≥ discard keeps
    its members ≥ s orbits (method 1); "aggregate_time_fraction": fraction of the samples with t ≥ discard covered
    by such aggregates of ≥ survival[0] orbits (method 2; NaN without samples); "mean_H_q": mean h_q over those
    samples (method 3; NaN without samples); "T_acc" (orbits from t = 0, discard not applied): the first sample of
    the first aggregate (inf if none), "N_acc": impacts per particle at that sample (inf if none).
    Durations are compared with a slack of 1e-9 orbits for the rounding of sample times."""
    t = np.asarray(times, dtype=np.float64)
    hq = np.asarray(h_q, dtype=np.float64)
    imp = np.asarray(impacts_per_particle, dtype=np.float64)
    life, end = clump_survival(labels, t, n_min, horizon=max(survival))
    post = t >= discard - _TIME_TOLERANCE
    out: dict[str, float] = {}
    for s in survival:
        out[f"accreted_{s:g}"] = 1.0 if np.any(life[post] >= s - _TIME_TOLERANCE) else 0.0
    lasting = np.flatnonzero(life >= survival[0] - _TIME_TOLERANCE)
    present = np.zeros(len(t), bool)
    for k in lasting:
        present[k : end[k] + 1] = True
    n_post = int(post.sum())
    out["aggregate_time_fraction"] = float(present[post].sum()) / n_post if n_post else math.nan
    out["mean_H_q"] = float(np.mean(hq[post])) if n_post else math.nan
    if len(lasting):
        out["T_acc"] = float(t[lasting[0]])
        out["N_acc"] = float(imp[lasting[0]])
    else:
        out["T_acc"] = math.inf
        out["N_acc"] = math.inf
    return out


# --------------------------------------------------------------------------------------------------------------------
# One aggregate


def aggregate_properties(
    positions: npt.ArrayLike,
    velocities: npt.ArrayLike,
    spins: npt.ArrayLike,
    masses: npt.ArrayLike,
    radii: npt.ArrayLike,
    omega: float,
    use_spins: bool,
) -> dict[str, float]:
    """Spin and ellipsoid shape of one clump, from its members' image-consistent positions (m) and velocities (m/s)
    in the rotating frame (:attr:`Clumps.unwrapped`, :attr:`Clumps.unwrapped_velocities`), spins (rad/s, inertial),
    masses (kg), radii (m); omega (s⁻¹).

    "n_members"; "mass" (kg); "spin_z_over_omega": with use_spins, the mean of the members' spin_z over Ω;
    otherwise (ω_z + Ω)/Ω with ω the rigid rotation in the rotating frame from the angular momentum about the centre
    of mass, L = Σ m (r - r_c) × (v - v_c) = I ω. The members are taken to co-rotate, so their own angular momentum
    (2/5) m r² ω sits on both sides and cancels: I is the point-mass tensor Σ m (|d|² 1 - d dᵀ). An aggregate keeping
    its orientation in the rotating frame gives 1 (synchronous rotation).
    Shape as a homogeneous ellipsoid with the same second-moment tensor Σ m d dᵀ + Σ (1/5) m r² 1: semi-axes
    a ≥ b ≥ c = sqrt(5 λ / M): "a" (m), "b_over_a", "c_over_a", and "long_axis_angle_deg", the angle of the long
    axis projected on the x-y plane from the radial (x) direction, in (-90, 90]."""
    r = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    v = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
    w = np.asarray(spins, dtype=np.float64).reshape(-1, 3)
    m = np.asarray(masses, dtype=np.float64)
    rad = np.asarray(radii, dtype=np.float64)
    M = float(m.sum())
    d = r - (m @ r) / M
    u = v - (m @ v) / M
    if use_spins:
        spin = float(np.mean(w[:, 2])) / omega
    else:
        ang = (m[:, None] * np.cross(d, u)).sum(axis=0)
        md = m[:, None] * d
        inertia = np.eye(3) * float(np.einsum("ij,ij->", md, d)) - md.T @ d
        try:
            rot = np.linalg.solve(inertia, ang)
        except np.linalg.LinAlgError:
            rot = np.linalg.lstsq(inertia, ang, rcond=None)[0]
        spin = (float(rot[2]) + omega) / omega
    second = (m[:, None] * d).T @ d + np.eye(3) * float(np.sum(m * rad**2)) / 5.0
    lam, vec = np.linalg.eigh(second)  # ascending
    axes = np.sqrt(5.0 * np.clip(lam[::-1], 0.0, None) / M)
    long_axis = vec[:, -1]
    angle = math.degrees(math.atan2(float(long_axis[1]), float(long_axis[0])))
    if angle <= -90.0:
        angle += 180.0
    elif angle > 90.0:
        angle -= 180.0
    return {
        "n_members": float(len(m)),
        "mass": M,
        "spin_z_over_omega": spin,
        "a": float(axes[0]),
        "b_over_a": float(axes[1] / axes[0]),
        "c_over_a": float(axes[2] / axes[0]),
        "long_axis_angle_deg": angle,
    }
