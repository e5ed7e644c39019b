"""How accurate a numerical setting is: the error measures of the accuracy-versus-cost study
(``ringsim bench --study accuracy``, :func:`ringsim.studies.effect_costs.accuracy_cost`), and the two-body impact
helpers the
contact tests share (tests/two_body.py imports them from here).

* Two-body impacts (:func:`impact`, :func:`restitution_errors`): two spheres alone in a big box, touching at a
  chosen normal speed; touch and separation are located on the exact free flight on either side of the contact,
  so the realised normal restitution ε_n is measured without any sampling error of the step. In the Hill frame
  the tidal and Coriolis accelerations act during the contact too, which moves the realised ε_n away from the
  restitution law's value by O(Ω/ω0): physics of a soft contact, which vanishes as the springs stiffen.
* A prepared aggregate (:func:`aggregate_run`): a small, strongly bound body of identical spheres in synchronous
  rotation with a seeded libration (Appendix A, Fig. 13), gravity on, friction off: its spin ω_z/Ω (Fig. 13's
  measure) shows the libration growth of the constant force. It is no energy check: the elastic contacts of
  the settled body open and close thousands of times per orbit, and the RK4 error across each opening (~3e-5
  of |E| per orbit at 50 steps per impact) hides the gravity expansion's; hence the cluster below.
* A contact-free gravitating cluster (:func:`energy_error`): moons on retrograde epicycles about a big body, no
  impact, no boundary crossing, nothing dissipates: the drift of the energy integral (A.1) is the integration
  error of gravity alone (eq. A.7: ∝ ΔT with the constant force, ∝ ΔT² with the linear expansion).

SI units throughout; positions and velocities in the rotating frame (x radial, y along the orbit, z vertical).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ringsim._core import bridges_eps
from ringsim.diagnostics.measures import aggregate_properties
from ringsim.initial import into_box, packed_aggregate, tau_for_box_side
from ringsim.scene import Friction, Scene, Sizes
from ringsim.simulation import Simulation

FloatArray = npt.NDArray[np.float64]

AXES = ("x", "y", "z")
_UNIT = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}
# The impact parameter b lies along the next axis, cyclically (x -> y, y -> z, z -> x).
_SIDE = {"x": "y", "y": "z", "z": "x"}


# --------------------------------------------------------------------------------------------------------------------
# Two bodies


def sphere_masses(radii: npt.ArrayLike, density: float = 900.0) -> FloatArray:
    """kg, homogeneous spheres of the given radii (m) and density (kg/m³)."""
    return density * (4.0 / 3.0) * math.pi * np.asarray(radii, dtype=float) ** 3


def pair_state(
    radii: npt.ArrayLike, r_rel: FloatArray, v_rel: FloatArray, density: float = 900.0
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(positions, velocities, masses) of a pair with relative position/velocity r_rel, v_rel (i minus j) and
    its centre of mass at rest at the origin (an equilibrium of Hill's equations, so it stays there)."""
    m = sphere_masses(radii, density)
    f_i, f_j = m[1] / m.sum(), m[0] / m.sum()
    return np.array([f_i * r_rel, -f_j * r_rel]), np.array([f_i * v_rel, -f_j * v_rel]), m


def run_through_impact(
    sim: Simulation, on_step: Callable[[Simulation], None] | None = None, max_steps: int = 1000
) -> int:
    """Advances one step at a time, calling on_step(sim) after each, until the pair has touched and is again
    apart and separating; returns the steps taken."""
    reach = float(sim.radii.sum())
    touched = False
    for k in range(1, max_steps + 1):
        sim.advance(1)
        if on_step is not None:
            on_step(sim)
        p, u = sim.positions, sim.velocities
        r, v = p[0] - p[1], u[0] - u[1]
        if r @ r < reach * reach:
            touched = True
        elif touched and r @ v > 0.0:
            return k
    raise RuntimeError(f"the impact did not end within {max_steps} steps (touched: {touched})")


def flight_roots(r: FloatArray, v: FloatArray, reach: float) -> FloatArray:
    """Times s (ascending) at which |r + v s| = reach on a straight line."""
    a, b, c = v @ v, 2.0 * (r @ v), r @ r - reach * reach
    disc = math.sqrt(b * b - 4.0 * a * c)
    q = -0.5 * (b + math.copysign(disc, b))  # stable quadratic roots
    return np.sort([q / a, c / q])


@dataclass(frozen=True)
class FreeFlight:
    """The exact force-free relative motion of a pair: a straight line in the inertial frame, Hill's equations
    (linear, so the separation obeys them too) in the rotating one, with Ω = omega (s⁻¹)."""

    omega: float
    rotating: bool

    @classmethod
    def of(cls, sim: Simulation) -> FreeFlight:
        return cls(float(sim.derived["Omega"]), sim.scene.frame == "hill")

    def at(self, r: FloatArray, v: FloatArray, s: float) -> tuple[FloatArray, FloatArray]:
        """(separation, relative velocity) s seconds later (s < 0: earlier)."""
        if not self.rotating:
            return r + v * s, v
        # Clohessy-Wiltshire solution of x'' = 2 Ω y' + 3 Ω² x, y'' = -2 Ω x', z'' = -Ω² z
        n = self.omega
        c, sn = math.cos(n * s), math.sin(n * s)
        x0, y0, z0 = r
        vx0, vy0, vz0 = v
        pos = np.array(
            [
                (4.0 - 3.0 * c) * x0 + sn / n * vx0 + 2.0 / n * (1.0 - c) * vy0,
                6.0 * (sn - n * s) * x0 + y0 - 2.0 / n * (1.0 - c) * vx0 + (4.0 * sn - 3.0 * n * s) / n * vy0,
                c * z0 + sn / n * vz0,
            ]
        )
        vel = np.array(
            [
                3.0 * n * sn * x0 + c * vx0 + 2.0 * sn * vy0,
                -6.0 * n * (1.0 - c) * x0 - 2.0 * sn * vx0 + (4.0 * c - 3.0) * vy0,
                -n * sn * z0 + c * vz0,
            ]
        )
        return pos, vel

    def contact_time(self, r: FloatArray, v: FloatArray, reach: float, which: int) -> float:
        """The time s at which |r(s)| = reach: which = 0 the first crossing of the straight line through (r, v),
        1 the second; on the Hill flight refined from it by Newton's method (the flights here last a few steps,
        ~1e-4 of an orbit, so the straight line is within (Ω s)² of the answer)."""
        s = float(flight_roots(r, v, reach)[which])
        if not self.rotating:
            return s
        tol = 1e-13 * reach / float(np.linalg.norm(v))  # of the time to cross the contact distance
        for _ in range(50):
            rs, vs = self.at(r, v, s)
            step = float(rs @ rs - reach * reach) / (2.0 * float(rs @ vs))
            s -= step
            if abs(step) <= tol:
                return s
        raise RuntimeError("the touch or separation time on the Hill flight did not converge")


class Impact:
    """Result of one two-body impact: touch and separation from the free flight on either side."""

    def __init__(
        self,
        sim: Simulation,
        r_touch: FloatArray,
        v_in: FloatArray,
        t_touch: float,
        steps: int,
        flight: FreeFlight | None = None,
    ) -> None:
        self.sim = sim
        self.reach = float(sim.radii.sum())
        flight = flight or FreeFlight.of(sim)
        p, u = sim.positions, sim.velocities
        r_end, v_end = p[0] - p[1], u[0] - u[1]
        # The last contact step ends with the pair apart and separating: since then (and since the force
        # vanished, before the geometric separation) it has moved freely, so follow the free flight back.
        s_off = flight.contact_time(r_end, v_end, self.reach, 1)
        if s_off > 0.0:
            raise RuntimeError(f"the separation lies {s_off:g} s after the end of the run through the impact")
        r_off, self.v_out = flight.at(r_end, v_end, s_off)
        self.t_separation = sim.time + s_off
        self.c_in = r_touch / self.reach
        self.c_out = r_off / self.reach
        self.v_in = v_in
        self.t_touch = t_touch
        self.steps = steps

    @property
    def vn_in(self) -> float:
        return -float(self.v_in @ self.c_in)

    @property
    def vn_out(self) -> float:
        return float(self.v_out @ self.c_out)

    @property
    def eps(self) -> float:
        """Realised normal restitution: post/pre normal relative speed at separation/touch."""
        return self.vn_out / self.vn_in

    @property
    def duration(self) -> float:
        return self.t_separation - self.t_touch


def impact(
    scene: Scene,
    radii: tuple[float, float] = (1.0, 1.0),
    speed: float = 1e-3,
    b: float = 0.0,
    lead_steps: float = 3.5,
    on_step: Callable[[Simulation], None] | None = None,
    max_steps: int = 1000,
    axis: str = "x",
) -> Impact:
    """Runs one impact approaching along -`axis` at `speed` (m/s) with impact parameter b (m, along the next axis:
    x -> y -> z -> x); touch `lead_steps` steps after the start, on the scene's free flight.

    Advances one step at a time until the centres are farther apart than r1 + r2 and separating, calling
    on_step(sim) at the start and after each step."""
    if axis not in _UNIT:
        raise ValueError(f"axis = {axis!r} is not allowed: one of {', '.join(AXES)}")
    radii_a = np.asarray(radii, dtype=float)
    reach = float(radii_a.sum())
    d = scene.derived
    flight = FreeFlight(float(d["Omega"]), scene.frame == "hill")
    normal, side = _UNIT[axis], _UNIT[_SIDE[axis]]
    v_rel = -speed * normal
    r_touch = math.sqrt(reach * reach - b * b) * normal + b * side
    r_start, v_start = flight.at(r_touch, v_rel, -lead_steps * d["dt"])
    pos, vel, _ = pair_state(radii_a, r_start, v_start, scene.density)
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii_a)
    # Touch time from the start on the free flight, recomputed from the state as the core holds it.
    p, u = sim.positions, sim.velocities
    r0, v0 = p[0] - p[1], u[0] - u[1]
    s_touch = flight.contact_time(r0, v0, reach, 0)
    r_in, v_in = flight.at(r0, v0, s_touch)
    if on_step is not None:
        on_step(sim)
    steps = run_through_impact(sim, on_step, max_steps)
    return Impact(sim, r_in, v_in, s_touch, steps, flight)


def two_body_scene(base: Scene, tau: float = 1e-4) -> Scene:
    """Two of the base scene's particles alone in its frame (distance, springs, restitution law, steps per impact,
    stepping, ΔT, which sets dt, all kept), in a box made big by a small tau (L = 250 m for 1 m spheres), with
    gravity and friction off: the contact integration alone, under Hill's tidal and Coriolis terms."""
    return dataclasses.replace(
        base,
        n_particles=2,
        tau=tau,
        sizes=Sizes(law="identical", radius=base.sizes.radius),
        gravity=dataclasses.replace(base.gravity, law="none"),
        friction=Friction(),
    )


def restitution_target(scene: Scene, normal_speed: float) -> float:
    """The ε_n the scene's restitution law asks for at this normal approach speed (m/s)."""
    law = scene.impacts
    if law.restitution == "constant":
        return float(law.eps_n)
    return float(bridges_eps(normal_speed, law.v_c, law.exponent, law.floor))


def restitution_errors(scene: Scene, speeds: Sequence[float], axes: Sequence[str] = AXES) -> dict[str, Any]:
    """|realised ε_n - target| of head-on two-body impacts of :func:`two_body_scene` (scene) at each speed (m/s),
    approaching along each axis; the target is the restitution law at the exact normal speed of the touch.
    Returns {"max_error", "impacts": [{axis, speed, eps, target, error, steps}]}."""
    pair = two_body_scene(scene)
    rows: list[dict[str, Any]] = []
    for axis in axes:
        for speed in speeds:
            hit = impact(pair, radii=(pair.sizes.radius,) * 2, speed=float(speed), axis=axis)
            if hit.sim.counters["contacts"] != 1:
                raise RuntimeError(
                    f"the two-body impact at {speed} m/s along {axis} made {hit.sim.counters['contacts']} contacts"
                )
            target = restitution_target(pair, hit.vn_in)
            rows.append(
                {
                    "axis": axis,
                    "speed": float(speed),
                    "eps": hit.eps,
                    "target": target,
                    "error": abs(hit.eps - target),
                    "steps": hit.steps,
                }
            )
    return {"max_error": max(r["error"] for r in rows), "impacts": rows}


# --------------------------------------------------------------------------------------------------------------------
# A prepared aggregate


@dataclass(frozen=True)
class AggregateSetup:
    """A pre-assembled aggregate (:func:`ringsim.initial.packed_aggregate`) of n identical spheres of the base
    scene's radius, on an fcc lattice cut to an ellipsoid `shape` with its long axis radial, in a box of side L
    (m, tau from L) with gravity cut-off r_grav (m, eq. 11 must hold), at a_km (km) where it is strongly bound;
    it starts rotating at spin0 = ω_z/Ω (1 is synchronous: a seed above 1 starts a libration about the radial
    alignment) and runs `orbits`, sampled every `every` orbit."""

    n: int = 40
    L: float = 48.0
    r_grav: float = 20.0
    a_km: float = 180_000.0
    shape: tuple[float, float, float] = (1.3, 1.0, 0.9)
    spin0: float = 1.02
    orbits: float = 1.0
    every: float = 0.05


def aggregate_scene(base: Scene, setup: AggregateSetup) -> Scene:
    """The base scene (its springs, restitution law, steps per impact, stepping and gravity settings) for the
    aggregate's particles and box, friction off."""
    radius = base.sizes.radius
    return dataclasses.replace(
        base,
        a_km=setup.a_km,
        n_particles=setup.n,
        tau=tau_for_box_side(setup.n, radius, setup.L),
        sizes=Sizes(law="identical", radius=radius),
        gravity=dataclasses.replace(base.gravity, law="direct", r_grav=setup.r_grav),
        friction=Friction(),
    )


@dataclass
class AggregateRun:
    """Samples of an aggregate run: orbits and spin ω_z/Ω (from the angular momentum about the centre of mass,
    :func:`ringsim.diagnostics.measures.aggregate_properties`); and the run's core counters."""

    orbits: FloatArray
    spin: FloatArray
    counters: dict[str, float]

    @property
    def spin_deviation(self) -> float:
        """max |ω_z/Ω - 1| over the samples: Fig. 13's departure from synchronous rotation."""
        return float(np.max(np.abs(self.spin - 1.0)))


def aggregate_run(scene: Scene, setup: AggregateSetup) -> AggregateRun:
    """Runs the prepared aggregate of `setup` under `scene` (from :func:`aggregate_scene`)."""
    d = scene.derived
    omega, L = d["Omega"], d["L"]
    pos, vel, radii = packed_aggregate(
        setup.n,
        scene.sizes.radius,
        omega=omega,
        density=scene.density,
        shape=setup.shape,
        spin_z_over_omega=setup.spin0,
    )
    pos, vel = into_box(pos, vel, L, omega)
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii)
    samples = max(1, int(round(setup.orbits / setup.every)))
    chunk = int(round(setup.every * d["period"] / d["dt"]))
    times, spins = [], []
    for k in range(samples + 1):
        if k:
            sim.advance(chunk)
        p, v, m = np.array(sim.positions), np.array(sim.velocities), np.array(sim.masses)
        centre = (m @ p) / m.sum()
        if float(np.max(np.linalg.norm(p - centre, axis=1))) > 0.25 * L:
            # the body sits in the middle of the box: a member this far out has left it (or wrapped)
            raise RuntimeError(f"the prepared aggregate came apart at {sim.orbits:.3f} orbits")
        props = aggregate_properties(p, v, np.array(sim.spins), m, np.array(sim.radii), omega, use_spins=False)
        times.append(sim.orbits)
        spins.append(props["spin_z_over_omega"])
    return AggregateRun(np.array(times), np.array(spins), sim.counters)


# --------------------------------------------------------------------------------------------------------------------
# A contact-free gravitating cluster


@dataclass(frozen=True)
class ClusterSetup:
    """A big sphere (radius `big`, m) with small moons (radius `moon`, m) on free retrograde epicycles about it of
    amplitudes `epicycles` (in units of the big body's Hill radius), at a_km (km, far out so that the big body's
    Hill radius is tens of metres), run `orbits` and sampled every `every` orbit. The moons pass within ~3.5 Hill
    radii of the big body twice per orbit, so gravity does real work, yet nothing touches and nothing nears the
    box boundary: the energy integral (A.1) is conserved but for the integration error."""

    a_km: float = 450_000.0
    big: float = 5.0
    moon: float = 0.5
    epicycles: tuple[float, ...] = (3.5, 4.5, 5.5)
    orbits: float = 2.0
    every: float = 0.05


def epicycle_cluster(
    setup: ClusterSetup, density: float, planet_gm: float
) -> tuple[FloatArray, FloatArray, FloatArray, float]:
    """(positions, velocities, radii, r_grav) of the cluster, centre of mass at rest at the origin; r_grav (m)
    covers every pair with a margin of 1.5 over the largest separation the epicycles reach."""
    from ringsim._core import G

    n = 1 + len(setup.epicycles)
    radii = np.array([setup.big] + [setup.moon] * (n - 1))
    masses = sphere_masses(radii, density)
    a_m = setup.a_km * 1e3
    omega = math.sqrt(planet_gm / a_m**3)
    r_hill = a_m * (G * masses[0] / (3.0 * planet_gm)) ** (1.0 / 3.0)
    pos, vel = np.zeros((n, 3)), np.zeros((n, 3))
    phases = 0.3 + 2.0 * math.pi * np.arange(n - 1) / (n - 1)
    for k, (size, phi) in enumerate(zip(setup.epicycles, phases, strict=True), start=1):
        amp = size * r_hill  # x = A cos(φ), y = -2 A sin(φ): the free epicycle about a guiding centre at x = 0
        pos[k] = [amp * math.cos(phi), -2.0 * amp * math.sin(phi), 0.0]
        vel[k] = [-amp * omega * math.sin(phi), -2.0 * amp * omega * math.cos(phi), 0.0]
    pos -= (masses @ pos) / masses.sum()
    vel -= (masses @ vel) / masses.sum()
    r_grav = 1.5 * 4.0 * max(setup.epicycles) * r_hill
    return pos, vel, radii, r_grav


def cluster_scene(base: Scene, setup: ClusterSetup, r_grav: float, radii: FloatArray) -> Scene:
    """The base scene (springs, steps per impact, stepping, gravity expansion, ΔT and precision) for the cluster: its
    particles in a box of side 2.2 r_grav, friction off."""
    L = 2.2 * r_grav
    return dataclasses.replace(
        base,
        a_km=setup.a_km,
        n_particles=len(radii),
        tau=math.pi * float(np.sum(radii**2)) / L**2,
        gravity=dataclasses.replace(base.gravity, law="direct", r_grav=r_grav),
        friction=Friction(),
    )


def energy_error(base: Scene, setup: ClusterSetup) -> dict[str, float]:
    """The epicycle cluster under the base scene's settings: "error", the largest |E(t) - E(0)| of the energy
    integral (A.1) over the run relative to S = |kinetic| + |tidal| + |pair potential| at the start (E(0) sums a
    positive epicyclic part and the negative binding energy, so it is no natural scale; S is), per orbit of run;
    "final" (E(T) - E(0))/S; "scale" S (J); "impacts" (0, or the measure is void)."""
    pos, vel, radii, r_grav = epicycle_cluster(setup, base.density, base.planet_gm)
    scene = cluster_scene(base, setup, r_grav, radii)
    # The scene's own radii (drawn from its size law) do not matter: the core takes the given ones, and the
    # simulation's derived quantities (L, eq. 11) are those of the given particles.
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii)
    d = sim.derived
    omega = d["Omega"]
    m = np.array(sim.masses)

    def kinetic_and_tidal() -> tuple[float, float]:
        p, v = sim.positions, sim.velocities
        kin = 0.5 * float(np.sum(m * np.sum(v * v, axis=1)))
        tidal = float(np.sum(m * (-1.5 * omega**2 * p[:, 0] ** 2 + 0.5 * omega**2 * p[:, 2] ** 2)))
        return kin, tidal

    e0 = sim.energy()
    kin, tidal = kinetic_and_tidal()
    scale = abs(kin) + abs(tidal) + abs(e0 - kin - tidal)
    chunk = int(round(setup.every * d["period"] / d["dt"]))
    samples = max(1, int(round(setup.orbits / setup.every)))
    worst = 0.0
    for _ in range(samples):
        sim.advance(chunk)
        worst = max(worst, abs(sim.energy() - e0))
    impacts = float(sim.counters["contacts"])
    if impacts:
        raise RuntimeError(f"the contact-free cluster had {impacts:g} contacts: its energy is no integration check")
    return {
        "error": worst / scale / sim.orbits,
        "final": (sim.energy() - e0) / scale,
        "scale": scale,
        "orbits": sim.orbits,
        "impacts": impacts,
    }
