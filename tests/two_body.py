"""Two particles in free space and the impact model's closed forms, shared by the contact tests.

The impact helpers themselves (pair set-up, the run through one impact, touch and separation on the free flight)
live in ringsim.studies.accuracy, which the accuracy-versus-cost study (ringsim bench --study accuracy) uses too;
they are
re-exported here under their old names."""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from ringsim import Friction, Gravity, Impacts, Scene
from ringsim.studies.accuracy import Impact, flight_roots, impact, pair_state, run_through_impact, sphere_masses

__all__ = [
    "V_IMPACT",
    "Impact",
    "dashpot_ode",
    "flight_roots",
    "free_scene",
    "impact",
    "oblique_ode",
    "pair_state",
    "peak_overlap",
    "run_through_impact",
    "sphere_masses",
]

V_IMPACT = 1e-3  # m/s, a typical ring impact speed


def free_scene(
    omega0_over_omega: float = 400.0,
    restitution: str = "constant",
    eps_n: float | None = None,
    tau: float = 1e-4,
    k_f: float | None = None,
    gravity: Gravity | None = None,
) -> Scene:
    """Two particles with no tidal/Coriolis terms in a big plain periodic box; gravity and friction off unless
    given (k_f None: friction off); eps_n (constant law only) defaults to the scene's 0.5."""
    eps = {} if eps_n is None else {"eps_n": eps_n}
    return Scene(
        n_particles=2,
        frame="inertial",
        tau=tau,
        gravity=gravity or Gravity(law="none"),
        impacts=Impacts(omega0_over_omega=omega0_over_omega, restitution=restitution, **eps),
        friction=Friction() if k_f is None else Friction(law="coulomb", k_f=k_f),
    )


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
