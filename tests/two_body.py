"""Two particles in free space and the impact model's closed forms, shared by the contact tests."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ringsim import Friction, Gravity, Impacts, Scene, Simulation

V_IMPACT = 1e-3  # m/s, a typical ring impact speed


def free_scene(
    omega0_over_omega: float = 400.0,
    restitution: str = "constant",
    eps_n: float = 0.5,
    tau: float = 1e-4,
    k_f: float | None = None,
    gravity: Gravity | None = None,
) -> Scene:
    """Two particles with no tidal/Coriolis terms in a big plain periodic box; gravity and friction off unless
    given (k_f None: friction off)."""
    return Scene(
        n_particles=2,
        frame="inertial",
        tau=tau,
        gravity=gravity or Gravity(enabled=False),
        impacts=Impacts(omega0_over_omega=omega0_over_omega, restitution=restitution, eps_n=eps_n),
        friction=Friction(enabled=False) if k_f is None else Friction(enabled=True, k_f=k_f),
    )


def sphere_masses(radii: np.ndarray | tuple[float, ...], density: float = 900.0) -> np.ndarray:
    return density * (4.0 / 3.0) * math.pi * np.asarray(radii, dtype=float) ** 3


def pair_state(
    radii: np.ndarray | tuple[float, ...], r_rel: np.ndarray, v_rel: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions, velocities, masses) of a pair with relative position/velocity r_rel, v_rel (i minus j) and
    its centre of mass at rest at the origin."""
    m = sphere_masses(radii)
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
    raise AssertionError(f"the impact did not end within {max_steps} steps (touched: {touched})")


def flight_roots(r: np.ndarray, v: np.ndarray, reach: float) -> np.ndarray:
    """Times s (ascending) at which |r + v s| = reach on a straight line."""
    a, b, c = v @ v, 2.0 * (r @ v), r @ r - reach * reach
    disc = math.sqrt(b * b - 4.0 * a * c)
    q = -0.5 * (b + math.copysign(disc, b))  # stable quadratic roots
    return np.sort([q / a, c / q])


class Impact:
    """Result of one two-body impact: touch and separation from the free flight on either side."""

    def __init__(self, sim: Simulation, r_touch: np.ndarray, v_in: np.ndarray, t_touch: float, steps: int):
        self.sim = sim
        self.reach = float(sim.radii.sum())
        p, u = sim.positions, sim.velocities
        r_end, self.v_out = p[0] - p[1], u[0] - u[1]
        # The last contact step ends with the pair apart and separating: since then (and since the force
        # vanished, before the geometric separation) it has moved freely, so back-track the straight line.
        s_off = flight_roots(r_end, self.v_out, self.reach)[1]
        assert s_off <= 0.0
        self.t_separation = sim.time + s_off
        self.c_in = r_touch / self.reach
        self.c_out = (r_end + self.v_out * s_off) / self.reach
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
    speed: float = V_IMPACT,
    b: float = 0.0,
    lead_steps: float = 3.5,
    on_step: Callable[[Simulation], None] | None = None,
    max_steps: int = 1000,
) -> Impact:
    """Runs one impact along -x with impact parameter b (m); touch `lead_steps` steps after the start.

    Advances one step at a time until the centres are farther apart than r1 + r2 and separating, calling
    on_step(sim) at the start and after each step."""
    radii_a = np.asarray(radii, dtype=float)
    reach = float(radii_a.sum())
    dt = scene.derived["dt"]
    v_rel = np.array([-speed, 0.0, 0.0])
    r_touch = np.array([math.sqrt(reach * reach - b * b), b, 0.0])
    r_start = r_touch - v_rel * (lead_steps * dt)
    pos, vel, _ = pair_state(radii_a, r_start, v_rel)
    sim = Simulation(scene, positions=pos, velocities=vel, radii=radii_a)
    # Touch time from the start on the straight line, recomputed from the state as the core holds it.
    p, u = sim.positions, sim.velocities
    r0, v0 = p[0] - p[1], u[0] - u[1]
    s_touch = flight_roots(r0, v0, reach)[0]
    if on_step is not None:
        on_step(sim)
    steps = run_through_impact(sim, on_step, max_steps)
    return Impact(sim, r0 + v0 * s_touch, v0, s_touch, steps)


def dashpot_ode(g: float) -> tuple[float, float]:
    """Independent (eps, duration in 1/omega0) of xi'' = -max(0, xi + 2 g xi'), xi(0) = 0, xi'(0) = 1,
    integrated through the clipping to the separation xi = 0."""

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -max(0.0, y[0] + 2.0 * g * y[1])]

    def separation(_t: float, y: np.ndarray) -> float:
        return y[0]

    separation.terminal = True
    separation.direction = -1.0
    sol = solve_ivp(rhs, (0.0, 50.0), [0.0, 1.0], method="DOP853", rtol=1e-13, atol=1e-15, events=separation)
    assert sol.status == 1, "no separation found"
    return -float(sol.y_events[0][0][1]), float(sol.t_events[0][0])


def oblique_ode(omega0: float, gamma: float, reach: float, c_in: np.ndarray, v_in: np.ndarray) -> tuple[float, float]:
    """Independent (eps, duration s) of the same model in 2-D: relative motion under the central force
    F/M = max(0, omega0^2 xi + 2 gamma xi') c from touch to separation (the normal turns during contact)."""
    scale_t, scale_l = 1.0 / omega0, reach  # integrate in units of 1/omega0 and of r1 + r2
    g = gamma / omega0

    def rhs(_t: float, y: np.ndarray) -> np.ndarray:
        r, v = y[:2], y[2:]
        d = math.hypot(r[0], r[1])
        c = r / d
        f = max(0.0, (1.0 - d) - 2.0 * g * (v @ c)) if d < 1.0 else 0.0
        return np.concatenate([v, f * c])

    def separation(_t: float, y: np.ndarray) -> float:
        return math.hypot(y[0], y[1]) - 1.0

    separation.terminal = True
    separation.direction = 1.0
    y0 = np.concatenate([c_in[:2], v_in[:2] * scale_t / scale_l])
    sol = solve_ivp(rhs, (0.0, 50.0), y0, method="DOP853", rtol=1e-12, atol=1e-14, events=separation)
    assert sol.status == 1
    y = sol.y_events[0][0]
    c_out = y[:2] / math.hypot(y[0], y[1])
    eps = float(y[2:] @ c_out) / -float(v_in[:2] @ c_in[:2] * scale_t / scale_l)
    return eps, float(sol.t_events[0][0]) * scale_t


def peak_overlap(g: float) -> float:
    """Analytic maximum of xi(t) for xi'' + 2 g xi' + xi = 0, xi(0) = 0, xi'(0) = 1 (peak at xi' = 0, while
    the force is still positive, so the clipping does not touch it)."""
    if abs(g - 1.0) < 1e-9:
        return math.exp(-1.0)  # xi = t e^-t, peak at t = 1
    if g < 1.0:
        w = math.sqrt(1.0 - g * g)
        t = math.atan2(w, g) / w  # tan(w t) = w / g
        return math.exp(-g * t) * math.sin(w * t) / w
    s = math.sqrt(g * g - 1.0)
    t = math.atanh(s / g) / s  # tanh(s t) = s / g
    return math.exp(-g * t) * math.sinh(s * t) / s
