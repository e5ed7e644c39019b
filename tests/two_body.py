"""Two particles in free space, shared by the impact and friction tests."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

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
