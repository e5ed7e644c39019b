"""Hard cases of stability (issue cases 5 and 9): a dense layer (τ = 0.75) with hundreds of simultaneous contacts
whose energy budget closes, scenes that would be unstable refused before any work, blow-ups caught during a run
(by the core and by `ringsim run`, which keeps its last checkpoint), and bit-for-bit determinism, repeated and
across a checkpoint, under many simultaneous contacts and with friction.

The dense run's energy budget. The energy integral (A.1) is not conserved in a shearing box: it changes by
dissipation in the impacts and by the work of the shear stress across the radial boundary (viscous heating), in
three channels: particles crossing x = ±L/2 (their vy jumps by 3/2 Ω L), contact forces and self-gravity acting
between a particle and the sheared image of another (the image moves at 3/2 Ω L: power -n (3/2) Ω L F_y for the
image at x + nL). With the pair potential shifted to zero at R_grav (the core's force is cut off there, the energy
integral's potential is not) and the spring energy of the overlaps added, E + U_spring - W_heating - E(0) = -D.
The test measures every heating term, so D is measured, and compares it with the dissipation of the contact
onsets, D_imp = Σ ½ μ v_n² (1 - ε_n(v_n)²) (exact for a free two-body impact of the clipped dashpot, whose
realised ε_n is the target). Without gravity the budget closes to 0.2 %; in the dense self-gravitating layer
D exceeds D_imp by 2-6 %: enduring and many-body contacts in the aggregate dissipate beyond the free-impact
value.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import xarray as xr
import yaml

import ringsim
from ringsim import Friction, Gravity, Impacts, Scene, Simulation
from ringsim.diagnostics.measures import Box, velocity_dispersions
from ringsim.run.runner import RunError, RunSettings, checkpoint_path, load_checkpoint, run, run_identity

PRESET = Path(__file__).resolve().parents[1] / "config" / "scenes" / "dense_packing.yaml"

# The default-suite dense scene: the standard scene at τ = 0.75 with N = 200, which gives L = 28.94 m and
# D_clump = 13.87 m, so eq. (11) admits 13.87 < R_grav < L/2 = 14.47 m (N = 150 admits none: D_clump > L/2).
# Paper mode: the reference scheme, whose runs repeat bit for bit however they are paused (fast mode's dense case
# is in test_fast_mode.py).
DENSE = Scene(n_particles=200, tau=0.75, gravity=Gravity(r_grav=14.2), stepping="paper")
DENSE_ORBITS = 5.0

CONTACT_PROBE = 10  # steps between probes of the contacts: ≥ 40 probes per impact (~1/800 orbit = 50 steps)
GRAVITY_PROBE = 200  # steps between probes of the image gravity: it changes over the shear time ~ 0.1 orbit
SAMPLE = 0.1  # orbits between samples of the budget and the state


def free_impact_peak_overlap(v_n: float, omega0: float) -> float:
    """Deepest ξ (m) of a free impact at normal speed v_n under the Bridges law: the clipped dashpot with damping
    ratio g < 1 has ξ(t) = v_n e^(-gω0t) sin(wω0t)/(wω0), w = sqrt(1 - g²), deepest where tan(wω0t) = w/g."""
    g = ringsim.damping_for_restitution(ringsim.bridges_eps(v_n))
    w = math.sqrt(1.0 - g * g)
    t = math.atan2(w, g) / w
    return v_n / omega0 * math.exp(-g * t) * math.sin(w * t) / w


def bridges_eps(v_n: np.ndarray, law: Impacts) -> np.ndarray:
    """Eq. (19), written out independently of the core: ε = max((v/v_c)^exponent, floor) above v_c, 1 below."""
    v = np.asarray(v_n, dtype=float)
    ratio = np.maximum(v / law.v_c, 1.0)
    return np.where(v > law.v_c, np.maximum(ratio**law.exponent, law.floor), 1.0)


def nearest_image(
    pos: np.ndarray, vel: np.ndarray | None, i: np.ndarray, j: np.ndarray, L: float, s: float, shear_v: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Separation R_i - R_j(image) (k, 3), the image index n (j's image at x_j + nL, y_j - n s) and, with `vel`,
    the relative velocity to the image (whose vy is vy_j - n (3/2) Ω L), as in core/box.hpp."""
    sep = pos[i] - pos[j]
    n = (sep[:, 0] > 0.5 * L).astype(float) - (sep[:, 0] < -0.5 * L)
    sep[:, 0] -= n * L
    sep[:, 1] += n * s
    sep[:, 1] -= L * ((sep[:, 1] > 0.5 * L).astype(float) - (sep[:, 1] < -0.5 * L))
    if vel is None:
        return sep, n, None
    rel = vel[i] - vel[j]
    rel[:, 1] += n * shear_v
    return sep, n, rel


@dataclass
class DenseRun:
    """Samples of a dense run every SAMPLE orbits (index 0: the start); energies in J, cumulative from the start."""

    scene: Scene
    n: int
    orbits: list[float] = field(default_factory=list)
    c_total: list[float] = field(default_factory=list)  # m/s
    energy: list[float] = field(default_factory=list)  # energy integral with the pair potential shifted at R_grav
    spring: list[float] = field(default_factory=list)  # Σ ½ μ ω0² ξ² of the overlaps
    heat_crossings: list[float] = field(default_factory=list)  # boundary crossings
    heat_contacts: list[float] = field(default_factory=list)  # contact forces through the sheared images
    heat_gravity: list[float] = field(default_factory=list)  # gravity through the sheared images
    dissipated_onsets: list[float] = field(default_factory=list)  # D_imp
    contacts: list[int] = field(default_factory=list)  # overlapping pairs found by brute force at the sample
    states: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    counters: list[dict[str, float]] = field(default_factory=list)
    finite_in_box: bool = True
    missed_contacts: int = 0  # overlapping pairs absent from the core's contact list at a sample
    deepest_sampled: float = 0.0  # ξ/(r_i + r_j), brute force at the samples
    probes: int = 0
    contacts_probed: int = 0  # Σ over probes of the contacts in the core's list that overlap
    max_simultaneous: int = 0
    max_degree: int = 0
    checkpoint: dict[str, Any] | None = None  # in [2, 3] orbits: most contacts, a pending onset preferred
    checkpoint_key: tuple[bool, int] = (False, -1)

    def dissipated(self) -> np.ndarray:
        """D measured by the budget: E(0) + W_heating - E - U_spring."""
        e = np.asarray(self.energy) + np.asarray(self.spring)
        heat = np.asarray(self.heat_crossings) + np.asarray(self.heat_contacts) + np.asarray(self.heat_gravity)
        return e[0] + heat - e


def simulate_dense(scene: Scene, orbits: float) -> DenseRun:
    """Runs `scene` with the energy budget, the contact census and the state recorded (see DenseRun)."""
    sim = Simulation(scene)
    d = sim.derived
    L, om, omega0, dt, G = d["L"], d["Omega"], d["omega0"], d["dt"], ringsim.G
    shear_v = 1.5 * om * L
    m, r = sim.masses.copy(), sim.radii.copy()
    n = len(m)
    r_grav = scene.gravity.r_grav if scene.gravity.law == "direct" else 0.0
    iu, ju = np.triu_indices(n, 1)
    out = DenseRun(scene, n)

    def offset() -> float:
        return Box.of(sim).shear_offset

    def contact_terms() -> tuple[float, float, np.ndarray, np.ndarray, dict[str, Any]]:
        """(U_spring, image contact power, i, j of the overlapping listed pairs, checkpoint)."""
        ck = sim.checkpoint()
        i, j = ck["contact_pairs"][:, 0].astype(np.int64), ck["contact_pairs"][:, 1].astype(np.int64)
        sep, nn, rel = nearest_image(sim.positions, sim.velocities, i, j, L, offset(), shear_v)
        assert rel is not None
        dist = np.sqrt(np.einsum("ij,ij->i", sep, sep))
        xi = r[i] + r[j] - dist
        k = xi > 0
        c = sep[k] / dist[k, None]
        vn = np.einsum("ij,ij->i", rel[k], c)
        mu = m[i[k]] * m[j[k]] / (m[i[k]] + m[j[k]])
        fn = mu * np.maximum(0.0, omega0**2 * xi[k] - 2.0 * ck["contact_gamma"][k] * vn)  # core/contacts.hpp
        power = -float(np.sum(nn[k] * shear_v * fn * c[:, 1]))
        return float(np.sum(0.5 * mu * omega0**2 * xi[k] ** 2)), power, i[k], j[k], ck

    def gravity_terms() -> tuple[float, float]:
        """(shift Σ G m m'/R_grav of the pairs within R_grav, image gravity power), all pairs by brute force."""
        if not r_grav:
            return 0.0, 0.0
        sep, nn, _ = nearest_image(sim.positions, None, iu, ju, L, offset(), shear_v)
        r2 = np.einsum("ij,ij->i", sep, sep)
        k = r2 < r_grav**2
        gi, gj, sep, nn, r2 = iu[k], ju[k], sep[k], nn[k], r2[k]
        dist, reach, gmm = np.sqrt(r2), r[gi] + r[gj], G * m[gi] * m[gj]
        f = np.where(dist < reach, gmm * dist / reach**3, gmm / r2)  # attraction, linear inside contact
        return float(np.sum(gmm)) / r_grav, float(np.sum(nn * shear_v * f * sep[:, 1] / dist))

    heat = {"crossings": 0.0, "contacts": 0.0, "gravity": 0.0, "onsets": 0.0}

    def sample() -> None:
        u, _, ci, cj, _ = contact_terms()
        pos, vel = sim.positions.copy(), sim.velocities.copy()
        out.orbits.append(sim.orbits)
        out.c_total.append(velocity_dispersions(pos, vel, om)["c_total"])
        out.energy.append(sim.energy() + gravity_terms()[0])
        out.spring.append(u)
        out.heat_crossings.append(heat["crossings"])
        out.heat_contacts.append(heat["contacts"])
        out.heat_gravity.append(heat["gravity"])
        out.dissipated_onsets.append(heat["onsets"])
        out.states.append((pos, vel))
        out.counters.append(sim.counters)
        half = 0.5 * L
        inside = (pos[:, :2] >= -half).all() and (pos[:, :2] < half).all()
        out.finite_in_box &= bool(np.isfinite(pos).all() and np.isfinite(vel).all() and inside)
        # Every overlapping pair (brute force through the sheared images) must be in the core's contact list.
        sep, _, _ = nearest_image(pos, None, iu, ju, L, offset(), shear_v)
        overlap = (r[iu] + r[ju] - np.sqrt(np.einsum("ij,ij->i", sep, sep))) / (r[iu] + r[ju])
        touching = set(zip(iu[overlap > 0].tolist(), ju[overlap > 0].tolist(), strict=True))
        out.contacts.append(len(touching))
        out.missed_contacts += len(touching - set(zip(ci.tolist(), cj.tolist(), strict=True)))
        out.deepest_sampled = max(out.deepest_sampled, float(overlap.max()))

    sample()
    _, contact_power, _, _, _ = contact_terms()
    gravity_power = gravity_terms()[1]
    x_old = sim.positions[:, 0].copy()
    steps_per_sample = round(SAMPLE * d["steps_per_orbit"])
    assert steps_per_sample % GRAVITY_PROBE == 0 and GRAVITY_PROBE % CONTACT_PROBE == 0
    law = scene.impacts
    for _ in range(round(orbits / SAMPLE)):
        for k in range(steps_per_sample // CONTACT_PROBE):
            sim.advance(CONTACT_PROBE)
            pos, vel = sim.positions, sim.velocities
            x = pos[:, 0]
            # A crossing at +L/2 re-enters at x - L with vy + 3/2 Ω L; its energy jump, from the state after it.
            for moved, sign in ((x - x_old < -0.5 * L, 1.0), (x - x_old > 0.5 * L, -1.0)):
                if moved.any():
                    xx, vy, mm = x[moved], vel[moved, 1], m[moved]
                    before = 0.5 * (vy - sign * shear_v) ** 2 - 1.5 * om**2 * (xx + sign * L) ** 2
                    heat["crossings"] += float(np.sum(mm * (0.5 * vy**2 - 1.5 * om**2 * xx**2 - before)))
            x_old = x.copy()
            onsets = sim.drain_impacts()
            i, j, v_n = onsets.i, onsets.j, onsets.speed
            mu = m[i] * m[j] / (m[i] + m[j])
            heat["onsets"] += float(np.sum(0.5 * mu * v_n**2 * (1.0 - bridges_eps(v_n, law) ** 2)))
            _, power, ci, cj, ck = contact_terms()
            heat["contacts"] += 0.5 * (power + contact_power) * CONTACT_PROBE * dt  # trapezoid rule
            contact_power = power
            if (k + 1) % (GRAVITY_PROBE // CONTACT_PROBE) == 0:
                power = gravity_terms()[1]
                heat["gravity"] += 0.5 * (power + gravity_power) * GRAVITY_PROBE * dt
                gravity_power = power
            out.probes += 1
            out.contacts_probed += len(ci)
            out.max_simultaneous = max(out.max_simultaneous, len(ci))
            if len(ci):
                out.max_degree = max(out.max_degree, int(np.bincount(np.concatenate([ci, cj])).max()))
            if 2.0 <= sim.orbits <= 3.0:
                key = (bool(ck["contact_flags"][:, 1].any()), int(ck["contact_flags"][:, 0].sum()))
                if key > out.checkpoint_key:
                    out.checkpoint, out.checkpoint_key = ck, key
        sample()
    return out


@pytest.fixture(scope="module")
def dense() -> DenseRun:
    return simulate_dense(DENSE, DENSE_ORBITS)


def check_overlaps(run_: DenseRun, absolute: float) -> tuple[float, float]:
    """The deepest overlap is the free-impact response to the fastest impact (within 0.85-1.1 of its peak), so no
    contact is caught late or squeezed in by its neighbours, and it stays below `absolute`. Returns (overlap,
    peak) as fractions of r_i + r_j. The deepest sampled overlap (brute force, every 0.1 orbit) is below it."""
    c = run_.counters[-1]
    peak = free_impact_peak_overlap(c["max_onset_speed"], run_.scene.derived["omega0"]) / 2.0  # r_i + r_j = 2 m
    # Measured 1.00 (N = 200, 46 rΩ) and 0.97 (N = 500, 79 rΩ) of the peak: a free impact at the fastest speed.
    # A many-body squeeze or a late onset would exceed the peak; 1.1 lets the aggregate's gravity and neighbours
    # press a little (10 %); below 0.85 the counter would have missed the deepest moment of the fastest impact.
    assert 0.85 * peak <= c["max_overlap"] <= 1.1 * peak
    assert c["max_overlap"] < absolute
    assert run_.deepest_sampled <= c["max_overlap"] * (1 + 1e-12)
    return c["max_overlap"], peak


def check_energy_budget(run_: DenseRun) -> float:
    """The budget closes: the dissipation D measured by the energy integral and every heating term agrees with
    the onsets' D_imp to within -3 %/+10 % from 0.5 orbit on; D never decreases; each heating channel feeds
    energy in. Returns D/D_imp at the end."""
    D = run_.dissipated()
    D_imp = np.asarray(run_.dissipated_onsets)
    late = np.asarray(run_.orbits) >= 0.5
    ratio = D[late] / D_imp[late]
    # Gravity-free, the budget closes to 0.2 % (probe sampling of the image contacts); enduring and many-body
    # contacts in the aggregate dissipate more than free impacts (measured +2 % at N = 200, +4-6 % at N = 500).
    # An energy gain of 3 % of the dissipation fails the lower bound; omitting any one heating channel (each is
    # 15-40 % of D) or an exponential blow-up fails the budget by far more than the band.
    assert np.all(ratio >= 0.97) and np.all(ratio <= 1.10), ratio
    # Dissipation is positive: D is non-decreasing from sample to sample (measured increments 0.4-2 % of the final D
    # per sample; the probe sampling error is < 1e-3 of it).
    steps = np.diff(D)
    assert np.all(steps >= -1e-3 * D[-1]), steps.min()
    # Angular momentum flows outward in each channel, so each heats the layer over the run.
    for name in ("heat_crossings", "heat_contacts", "heat_gravity"):
        assert getattr(run_, name)[-1] > 0.05 * D[-1], name
    return float(D[-1] / D_imp[-1])


def check_dispersion(run_: DenseRun) -> tuple[float, float, float]:
    """The velocity dispersion stays within a bounded factor of its first-orbit mean c0: at most 5 c0 at any
    sample, and its last-orbit mean between c0/2 and 3 c0. Returns (c0, max/c0, last/c0)."""
    t, c = np.asarray(run_.orbits), np.asarray(run_.c_total)
    first = c[(t > 0) & (t <= 1.0 + 1e-9)].mean()
    last = c[t > t[-1] - 1.0 + 1e-9].mean()
    # The box-scale collapse cycles of the aggregate heat the layer to 1.8-2.9 c0 at their peaks (measured, N = 200
    # and 500) and 1.1-2 c0 on average; a blow-up grows without bound (an e-fold per orbit exceeds 5 c0 within
    # 5 orbits), a layer that lost its heating would cool below c0/2 within an orbit (~100 impacts per particle).
    assert c.max() <= 5.0 * first
    assert 0.5 * first <= last <= 3.0 * first
    return float(first), float(c.max() / first), float(last / first)


def check_contacts(run_: DenseRun) -> tuple[float, int, int]:
    """Many simultaneous contacts, every one of them known to the core, and a finite state in the box. Returns
    (mean contacts per particle over all probes, most contacts at once, most contacts of one particle)."""
    assert run_.finite_in_box
    assert run_.missed_contacts == 0
    per_particle = 2.0 * run_.contacts_probed / run_.probes / run_.n
    # Measured: 0.31 (N = 200) and 0.59 (N = 500) contacts per particle on average, up to 1-1.7 per particle
    # (102 and 425 pairs at once) when the box collapses into one aggregate, and particles with 8-10 neighbours
    # pressing at once.
    assert run_.max_simultaneous >= run_.n // 4
    assert run_.max_degree >= 4
    assert per_particle >= 0.1
    return per_particle, run_.max_simultaneous, run_.max_degree


def test_dense_packing_overlaps_stay_at_the_fastest_impact(dense: DenseRun) -> None:
    """τ = 0.75, N = 200, 5 orbits with gravity (eq. 11 met: 13.87 < R_grav = 14.2 < 14.47 m). A naive contact
    scheme in a packed layer (contacts found late, pairs missed by the neighbour list across the sheared boundary,
    an impact squeezed by its neighbours) lets particles sink in: the deepest overlap would exceed the free-impact
    peak of the fastest impact. Proves it equals that peak (0.85-1.1) and stays below 5 % of r_i + r_j, the
    limit of the linear spring of eq. (12) (ξ ≪ r + r')."""
    overlap, peak = check_overlaps(dense, absolute=0.05)
    assert overlap > 0.01  # the case is hard: impacts at tens of rΩ (an overlap of 1 % is ~14 rΩ)


def test_dense_packing_energy_budget_closes(dense: DenseRun) -> None:
    """The energy integral changes only by the measured viscous heating and the impacts' dissipation (see the
    module docstring): an energy blow-up, a spurious energy gain at contacts (e.g. RK4 across the damping jump at
    an onset, which misses up to ~15 % of ε_n) or a heating channel handled wrongly breaks the budget."""
    ratio = check_energy_budget(dense)
    assert ratio == pytest.approx(1.0, abs=0.1)


def test_dense_packing_velocity_dispersion_stays_bounded(dense: DenseRun) -> None:
    """No runaway heating: c_total stays within a bounded factor of its first-orbit value, and the layer does not
    freeze either (see check_dispersion)."""
    first, peak, last = check_dispersion(dense)
    omega = DENSE.derived["Omega"]
    assert 2.0 <= first / omega <= 20.0  # rΩ units, r = 1 m: the cold start (2 rΩ) heated by the collapse


def test_dense_packing_handles_many_simultaneous_contacts(dense: DenseRun) -> None:
    """About 100 onsets per particle per orbit and up to ~100 simultaneous contacts, some particles pressed by 4
    or more at once: every overlapping pair at every sample is in the core's contact list (none missed through
    the sheared images), the state stays finite and in the box, and onsets inside a step are caught up at its
    end."""
    check_contacts(dense)
    c = dense.counters[-1]
    assert c["contacts"] >= 100 * dense.n  # measured 535 onsets per particle in 5 orbits
    # caught up from the touch (core/onset.hpp) unless the stages did not meet the overlap
    assert c["onset_catch_ups"] >= 0.9 * c["contacts"] and c["onset_splits"] == 0
    assert c["steps"] == round(DENSE_ORBITS * DENSE.derived["steps_per_orbit"])


def _state(sim: Simulation) -> np.ndarray:
    return np.concatenate([sim.positions, sim.velocities, sim.spins])


def _work(counters: dict[str, float]) -> dict[str, float]:
    return {k: v for k, v in counters.items() if k != "wall_seconds"}


def _events(counters: dict[str, float]) -> dict[str, float]:
    """The counters of what happened (a restore rebuilds the neighbour list once more, which changes its later
    rebuilds, refreshes and pair evaluations but no force)."""
    bookkeeping = ("neighbour_rebuilds", "neighbour_refreshes", "contact_pair_evaluations")
    return {k: v for k, v in _work(counters).items() if k not in bookkeeping}


def test_dense_run_repeats_bit_for_bit(dense: DenseRun) -> None:
    """The dense run repeated in one call (no probes, no checkpoints taken) gives the bit-identical state and work
    counters after an orbit: neither the order of the many simultaneous contacts, the onset catch-ups, nor reading
    checkpoints every 10 steps changes a bit."""
    sim = Simulation(DENSE)
    sim.run(1.0)
    k = dense.orbits.index(min(dense.orbits, key=lambda t: abs(t - 1.0)))
    pos, vel = dense.states[k]
    assert np.array_equal(sim.positions, pos) and np.array_equal(sim.velocities, vel)
    assert _work(sim.counters) == _work(dense.counters[k])


def test_dense_run_continues_bit_for_bit_from_a_checkpoint(dense: DenseRun) -> None:
    """A checkpoint taken in the aggregate (tens of active contacts and a pending onset at that step end), restored
    into a fresh simulation, continues bit for bit for half an orbit: the contact history (γ fixed at each onset,
    pending flags) and the gravity expansion are carried whole; a restore that dropped them would differ."""
    ck = dense.checkpoint
    assert ck is not None
    pending, active = dense.checkpoint_key
    assert pending and active >= 30  # the hard case: measured ~100 active contacts
    steps_per_sample = round(SAMPLE * DENSE.derived["steps_per_orbit"])
    k = -(-(int(ck["step"]) + 20_000) // steps_per_sample)  # the first sample half an orbit on
    sim = Simulation(DENSE)
    sim.restore(ck)
    sim.advance(k * steps_per_sample - int(ck["step"]))
    pos, vel = dense.states[k]
    assert sim.step == k * steps_per_sample
    assert np.array_equal(sim.positions, pos) and np.array_equal(sim.velocities, vel)
    assert _events(sim.counters) == _events(dense.counters[k])


def test_friction_run_repeats_and_resumes_bit_for_bit() -> None:
    """The dense scene with friction k_f = 0.5 (spins integrated, tangential forces in every contact): two runs of
    half an orbit, and a third restored from the first's checkpoint at a quarter orbit, are bit-identical in
    positions, velocities and spins, and friction did act (spins far from the initial zero)."""
    scene = Scene(**{**DENSE.__dict__, "friction": Friction(law="coulomb", k_f=0.5)})
    a, b, c = Simulation(scene), Simulation(scene), Simulation(scene)
    a.run(0.25)
    ck = a.checkpoint()
    a.run(0.25)
    b.run(0.5)
    c.restore(ck)
    c.run(0.25)
    assert np.array_equal(_state(a), _state(b))
    assert np.array_equal(_state(a), _state(c))
    assert _work(a.counters) == _work(b.counters)
    assert _events(a.counters) == _events(c.counters)
    assert a.counters["impacts"] > 5 * scene.n_particles
    # Spins start at zero; an impact at ~5 rΩ with k_f = 0.5 spins a 1 m particle up by ~ rΩ / r = Ω and more.
    assert np.abs(a.spins).max() > DENSE.derived["Omega"]


@pytest.mark.long
def test_dense_packing_preset_for_five_orbits() -> None:
    """The preset config/scenes/dense_packing.yaml (N = 500, τ = 0.75, R_grav = 21 m) for 5 orbits, with all the
    checks of the default N = 200 run (overlaps, energy budget, dispersion, contacts). The fastest impacts of
    the 500-particle collapse reach ~80 rΩ, whose free-impact peak is 5.6 % of r_i + r_j (measured 5.4 %), so
    the absolute bound is the run driver's validity limit RunSettings().max_overlap (0.25)."""
    scene = Scene.from_dict(yaml.safe_load(PRESET.read_text(encoding="utf-8")))
    assert scene == Scene.standard(tau=0.75, gravity=Gravity(r_grav=21.0))
    long_run = simulate_dense(scene, 5.0)
    check_overlaps(long_run, absolute=RunSettings().max_overlap)
    check_energy_budget(long_run)
    check_dispersion(long_run)
    check_contacts(long_run)


# --------------------------------------------------------------------------------------------------------------------
# Refused at validation


def _g(x: float) -> str:
    """A number as the core's messages write it (six significant digits)."""
    return re.escape(f"{x:.6g}")


def test_dense_preset_meets_eq_11() -> None:
    """The preset is a valid scene whose R_grav = 21 m lies inside eq. (11) for its smaller box: D_clump = 18.82 m
    < 21 < min(L/2, L - D_clump) = 22.88 m, L = sqrt(500 π / 0.75) = 45.76 m."""
    scene = Scene.from_dict(yaml.safe_load(PRESET.read_text(encoding="utf-8")))
    d = scene.derived
    assert d["L"] == pytest.approx(math.sqrt(500 * math.pi / 0.75), rel=1e-12)
    assert d["D_clump"] == pytest.approx(2 * (500 / 0.6) ** (1 / 3), rel=1e-12)
    assert d["D_clump"] < scene.gravity.r_grav < min(d["L"] / 2, d["L"] - d["D_clump"])


@pytest.mark.parametrize(
    ("overrides", "name", "allowed"),
    [
        (dict(steps_per_impact=9.99), "steps_per_impact", "10 <= steps_per_impact <= 100000"),
        (dict(impacts=Impacts(omega0_over_omega=9.99)), "impacts.omega0_over_omega", "10 <= impacts.omega0_over_omega"),
    ],
)
def test_unresolved_impacts_are_refused_with_the_allowed_range(overrides: dict, name: str, allowed: str) -> None:
    """Fewer than 10 steps per impact, or an impact not short against the orbit (ω0/Ω < 10), would be unstable or
    meaningless: refused with ValueError naming the parameter, the value and the allowed range, while the boundary
    value 10 itself is accepted."""
    scene = Scene(n_particles=50, gravity=Gravity(law="none"), **overrides)
    allowed = re.escape(allowed)
    pattern = rf"scene parameter '{re.escape(name)}' = 9\.99 is not allowed: must be a finite number with {allowed}"
    with pytest.raises(ValueError, match=pattern):
        Simulation(scene)
    ok = scene.with_values({name: 10.0})
    d = ok.derived
    if name == "steps_per_impact":
        assert d["dt"] <= d["impact_duration"] / 10 * (1 + 1e-12)
    else:
        assert d["omega0"] == pytest.approx(10 * d["Omega"], rel=1e-14)


@pytest.mark.parametrize(("r_grav", "accepted"), [(13.5, False), (13.9, True), (14.4, True), (14.5, False)])
def test_eq_11_bounds_r_grav_on_both_sides(r_grav: float, accepted: bool) -> None:
    """Eq. (11) for the dense N = 200 box, D_clump = 13.87 m < R_grav < L/2 = 14.47 m: below D_clump a forming
    aggregate would not feel all its members, above L/2 it would feel its own image. Values just inside are
    accepted, just outside refused, with a message naming gravity.r_grav, its value and both bounds in numbers."""
    scene = Scene(**{**DENSE.__dict__, "gravity": Gravity(r_grav=r_grav)})
    if accepted:
        assert scene.derived["D_clump"] < r_grav
        return
    d = Scene(**{**DENSE.__dict__, "gravity": Gravity(law="none")}).derived
    hi = min(d["L"] / 2, d["L"] - d["D_clump"])
    pattern = (
        rf"'gravity\.r_grav' = {_g(r_grav)} m is not allowed: eq\. \(11\) requires D_clump = {_g(d['D_clump'])} m < "
        rf"r_grav < min\(L/2, L - D_clump\) = {_g(hi)} m \(L = {_g(d['L'])} m\)"
    )
    with pytest.raises(ValueError, match=pattern):
        _ = scene.derived
    with pytest.raises(ValueError, match=pattern):
        Simulation(scene)


def test_eq_11_cannot_be_met_in_a_box_smaller_than_twice_d_clump() -> None:
    """τ = 0.75 with N = 150: D_clump = 12.60 m exceeds L/2 = 12.53 m, so the upper bound is L - D_clump = 12.47 m
    < D_clump and no R_grav is accepted (which is why the default dense run uses N = 200). The message gives the
    binding upper bound L - D_clump."""
    base = Scene(n_particles=150, tau=0.75, gravity=Gravity(law="none"))
    d = base.derived
    assert d["D_clump"] > d["L"] / 2
    for r_grav in np.linspace(1.0, d["L"], 60):
        with pytest.raises(ValueError, match=r"'gravity\.r_grav'"):
            _ = Scene(n_particles=150, tau=0.75, gravity=Gravity(r_grav=float(r_grav))).derived
    with pytest.raises(ValueError, match=rf"min\(L/2, L - D_clump\) = {_g(d['L'] - d['D_clump'])} m"):
        _ = Scene(n_particles=150, tau=0.75, gravity=Gravity(r_grav=12.7)).derived


# Two 1 m particles in a box of L = 20 m (τ = 2π/400) at x = ±(L/2 - 0.5) = ±9.5: 19 m apart in the box, but the
# image of the second one at x + L lies 1 m away in x; plus the y (and z) offsets below.
IMAGE_BOX = Scene(n_particles=2, tau=2 * math.pi / 400, gravity=Gravity(law="none"))
IMAGE_CASES = {
    "x image, dy = 1": ([[9.5, 0.5, 0.0], [-9.5, -0.5, 0.0]], math.sqrt(2.0)),
    "x and y images (corner)": ([[9.5, 9.5, 0.0], [-9.5, -9.5, 0.0]], math.sqrt(2.0)),
    "x image, dy = 1.8": ([[9.5, 0.9, 0.0], [-9.5, -0.9, 0.0]], None),
    "x image, dz = 1.8": ([[9.5, 0.0, 0.9], [-9.5, 0.0, -0.9]], None),
}


@pytest.mark.parametrize("case", list(IMAGE_CASES))
def test_initial_overlap_through_the_periodic_image_is_refused(case: str) -> None:
    """Two particles 19 m apart in the box overlap through the (sheared, at t = 0 unshifted) periodic image: a
    check on the plain distance would accept them and the first step would fire a spring compressed by 0.6 m.
    Refused with ValueError naming 'positions', the pair and the image distance; the images 2.06 m apart (just
    clear of r_i + r_j = 2 m) are accepted."""
    positions, distance = IMAGE_CASES[case]
    p = np.asarray(positions)
    assert np.linalg.norm(p[0] - p[1]) > 18.0  # the plain distance would pass
    kwargs = dict(positions=p, velocities=np.zeros((2, 3)), radii=[1.0, 1.0])
    assert IMAGE_BOX.derived["L"] == pytest.approx(20.0, rel=1e-12)
    if distance is None:
        sim = Simulation(IMAGE_BOX, **kwargs)
        assert np.array_equal(sim.positions, p)
        return
    pattern = (
        rf"scene parameter 'positions' = particles 0 and 1 is not allowed: initial particles must not overlap "
        rf"\(centre distance {_g(distance)} m < r_i \+ r_j = 2 m\)"
    )
    with pytest.raises(ValueError, match=pattern):
        Simulation(IMAGE_BOX, **kwargs)


@pytest.mark.parametrize(("tau", "accepted"), [(0.1, False), (0.095, True)])
def test_box_smaller_than_8_r_max_is_refused(tau: float, accepted: bool) -> None:
    """Two 1 m particles at τ = 0.1 give L = sqrt(2π/τ) = 7.93 m ≤ 8 r_max, where a contact could see two images of
    one particle: refused naming 'tau', its value, the box side and 8 r_max, for drawn and for given particles;
    τ = 0.095 (L = 8.13 m) is accepted."""
    scene = Scene(n_particles=2, tau=tau, gravity=Gravity(law="none"))
    given = dict(positions=[[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]], velocities=np.zeros((2, 3)), radii=[1.0, 1.0])
    L = math.sqrt(2 * math.pi / tau)
    if accepted:
        assert scene.derived["L"] == pytest.approx(L, rel=1e-12) and L > 8.0
        Simulation(scene, **given)
        return
    pattern = rf"'tau' = {_g(tau)} is not allowed: gives a box side L = {_g(L)} m, which must exceed 8 r_max = 8 m"
    with pytest.raises(ValueError, match=pattern):
        _ = scene.derived
    with pytest.raises(ValueError, match=pattern):
        Simulation(scene, **given)


# --------------------------------------------------------------------------------------------------------------------
# Caught during a run

# Five 1 m particles in a box of L = 39.6 m, 8 m apart; with gravity, eq. (11) holds: D_clump = 4.05 m < 10 < 19.8 m.
FIVE_POSITIONS = np.array([[0.0, -16.0 + 8.0 * k, 0.0] for k in range(5)])


@pytest.mark.parametrize("gravity", [False, "double", "mixed"], ids=["no gravity", "gravity", "mixed gravity"])
@pytest.mark.parametrize("culprit", [0, 3, 4])
def test_overflow_in_a_run_stops_naming_the_particle_and_the_time(culprit: int, gravity: bool | str) -> None:
    """A velocity of 1e308 m/s is finite and accepted, but RK4 sums six stage velocities and overflows to inf in
    the first step. A naive run would go on for the whole 0.1 orbit (4000 steps) with NaN; the run stops with
    RuntimeError naming the particle that blew up and the time in orbits, within the finite-check interval
    (256 steps, 0.0064 orbit), and the simulation stands at that step. With gravity the NaN reaches every
    particle at the next refresh (40 steps): the message must still name the particle that blew up, not merely
    the first of the contaminated ones, also where the single-precision copy of mixed precision cannot hold 1e308."""
    gravity_on = Gravity(r_grav=10.0, precision=gravity) if gravity else Gravity(law="none")
    scene = Scene(n_particles=5, tau=0.01, gravity=gravity_on, stepping="paper")
    v = np.zeros((5, 3))
    v[culprit, 0] = 1e308
    sim = Simulation(scene, positions=FIVE_POSITIONS, velocities=v, radii=np.ones(5))
    with pytest.raises(RuntimeError, match=r"non-finite by t = ([0-9.]+) orbits \(step (\d+)\): particle") as err:
        sim.run(0.1)
    found = re.search(r"non-finite by t = ([0-9.]+) orbits \(step (\d+)\): particle (\d+);", str(err.value))
    assert found, str(err.value)
    orbits, step, named = float(found.group(1)), int(found.group(2)), int(found.group(3))
    assert 1 <= step <= 256 and sim.step == step
    assert orbits == pytest.approx(step / scene.derived["steps_per_orbit"], abs=1e-6)  # printed to 6 decimals
    assert not np.isfinite(sim.velocities[culprit]).all()
    if not gravity:  # nothing couples the culprit to the others
        assert np.isfinite(np.delete(_state(sim), [culprit, 5 + culprit, 10 + culprit], axis=0)).all()
    assert named == culprit, str(err.value)


SMALL = Scene(n_particles=60, gravity=Gravity(law="none"), seed=0)
FAIL_SETTINGS = RunSettings(orbits=0.5, sample_every=0.05, snapshot_every=0.25, checkpoint_every=0.1, n_min=10)


def test_overlap_failure_keeps_the_last_checkpoint(tmp_path: Path) -> None:
    """`ringsim run` with an overlap bound that the run first exceeds at 0.22 orbit (after the checkpoint at
    0.2): it stops with RunError naming the pair and the time of the deepest overlap (both equal to an independent
    simulation's counters), writes no output and no temporary file, and keeps the checkpoint at 0.2 orbit, whose
    state is bit-identical to the simulation there; resuming from it fails again with the same message (the
    failure is a property of the run, not of the interruption)."""
    settings = dataclasses.replace(FAIL_SETTINGS, max_overlap=0.008)
    ref = Simulation(SMALL)
    ref.run(0.2)
    at_checkpoint = _state(ref).copy()
    assert ref.counters["max_overlap"] < settings.max_overlap  # the bound holds up to the checkpoint
    ref.run(0.05)
    c = ref.counters
    assert c["max_overlap"] > settings.max_overlap  # and fails at the next sample
    when = c["max_overlap_step"] / SMALL.derived["steps_per_orbit"]
    message = rf"particles {c['max_overlap_i']} and {c['max_overlap_j']} at t = {when:.4f} orbits exceeds the bound"

    out = tmp_path / "dense.nc"
    with pytest.raises(RunError, match=message):
        run(SMALL, out, settings)
    ckpt = checkpoint_path(out)
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == [ckpt.name]
    core, _, sample_index = load_checkpoint(ckpt, run_identity(SMALL, settings))
    assert sample_index == 4 and core["step"] == round(0.2 * SMALL.derived["steps_per_orbit"])
    restored = Simulation(SMALL)
    restored.restore(core)
    assert np.array_equal(_state(restored), at_checkpoint)
    with pytest.raises(RunError, match=message):
        run(SMALL, out, settings, resume=True)
    assert not out.exists() and ckpt.exists()


class _PoisonedSimulation(Simulation):
    """A simulation whose particle 7 is given vx = 1e308 m/s at the first advance from step 10 000 (0.25 orbit) on.
    `ringsim run` takes a scene, not particles, and no valid scene was found to reach a non-finite state
    (c_init <= 1 m/s, omega0/Omega >= 10, >= 10 steps per impact; springs too soft trip the overlap bound first)."""

    def advance(self, steps: int) -> None:
        if self.step >= 10_000 and not getattr(self, "_poisoned", False):
            v = self.velocities.copy()
            v[7, 0] = 1e308
            self.set_state(self.positions, v, self.spins)
            self._poisoned = True
        super().advance(steps)


def test_non_finite_state_in_a_run_writes_nothing_and_keeps_a_resumable_checkpoint(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`ringsim run` meeting the core's non-finite error stops with RunError naming the particle and the time,
    writes no output and no temporary file, and leaves its checkpoint (0.2 orbit) intact: resumed with a sound
    simulation it finishes with data bit-identical to an uninterrupted run."""
    import ringsim.run.runner as run_module

    settings = FAIL_SETTINGS
    out = tmp_path / "poisoned.nc"
    monkeypatch.setattr(run_module, "Simulation", _PoisonedSimulation)
    with pytest.raises(RunError, match=r"non-finite by t = (0\.2[5-9]\d*|0\.30*) orbits \(step \d+\): particle 7;"):
        run(SMALL, out, settings)
    monkeypatch.undo()
    ckpt = checkpoint_path(out)
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == [ckpt.name]
    assert load_checkpoint(ckpt, run_identity(SMALL, settings))[2] == 4
    run(SMALL, out, settings, resume=True)
    assert not ckpt.exists()
    whole = run(SMALL, tmp_path / "whole.nc", settings)
    a, b = xr.open_dataset(whole), xr.open_dataset(out)
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
