# Generated from core/parameters.hpp by `python -m ringsim.parameters --write`: do not edit.
"""The scene parameters as dataclass fields: a class per group and the scene's own fields (SceneFields, the
base of ringsim.Scene). Each attribute's docstring: unit, allowed values, the switch that makes it live."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Sizes:
    """Particle radii: identical, or a power law (eq. 22)."""

    law: str = "identical"
    """'identical' | 'power_law': identical radii, or a power law dN/dr ∝ r^-q on [r_min, r_max] (eq. 22)"""

    radius: float = 1.0
    """m; [0.001, 10000]; live when sizes.law = 'identical': radius of identical particles"""

    r_min: float = 0.5
    """m; [0.001, 10000]; live when sizes.law = 'power_law': smallest radius of the power law"""

    r_max: float = 5.0
    """m; [0.001, 10000]; live when sizes.law = 'power_law': largest radius of the power law, above r_min"""

    q: float = 3.0
    """[-10, 10]; live when sizes.law = 'power_law': power-law index q of dN/dr ∝ r^-q"""


@dataclass
class Gravity:
    """Self-gravity by direct summation within r_grav, refreshed every dt_orbits (eqs. 10, 11, 21)."""

    law: str = "direct"
    """'direct' | 'none': direct: self-gravity summed over the pairs within r_grav (eq. 10); none: no
    self-gravity"""

    r_grav: float = 30.0
    """m; (0, 10000000]; live when gravity.law = 'direct': direct-summation cut-off radius, within eq. (11)'s bounds
    D_clump < r_grav < min(L/2, L - D_clump)"""

    dt_orbits: float = 0.001
    """orbits; (0, 0.05]: ΔT, orbital periods between gravity refreshes; the RK4 step divides it, with gravity on or
    off"""

    expansion: str = "linear"
    """'linear' | 'constant'; live when gravity.law = 'direct': gravity between refreshes: linear F + Ḟ (t - t0)
    (eq. 21, Appendix A) or constant F"""

    precision: str = "double"
    """'double' | 'mixed'; live when gravity.law = 'direct': mixed: pair terms in single precision, partial sums in
    double (relative force error < 2e-5)"""


@dataclass
class Impacts:
    """Spring-dashpot impacts (eqs. 14-15, 19): stiffness ω0/Ω and the restitution law."""

    omega0_over_omega: float = 400.0
    """[10, 1000000]: ω0/Ω, spring frequency of eqs. (14)-(15); an impact must be short against the orbital
    period"""

    restitution: str = "bridges"
    """'bridges' | 'constant': coefficient of restitution: Bridges' ε_n(v_n) (eq. 19) or constant"""

    eps_n: float = 0.5
    """[0.01, 1]; live when impacts.restitution = 'constant': constant ε_n"""

    v_c: float = 7.7e-05
    """m s^-1; (0, 1]; live when impacts.restitution = 'bridges': velocity scale of Bridges' law (0.0077 cm/s)"""

    exponent: float = -0.234
    """[-5, 0); live when impacts.restitution = 'bridges': exponent of Bridges' law"""

    floor: float = 0.25
    """[0.01, 1]; live when impacts.restitution = 'bridges': lower bound of Bridges' ε_n"""


@dataclass
class Friction:
    """Surface friction with particle spins (eqs. 16-18)."""

    law: str = "none"
    """'none' | 'coulomb': coulomb: surface friction F_t = -k_f F_n with particle spins (eqs. 16-18); none: no
    friction, spins not integrated"""

    k_f: float = 0.0
    """[0, 2]; live when friction.law = 'coulomb': friction coefficient k_f of eq. (16)"""


@dataclass
class SceneFields:
    """One local shearing-box simulation; the defaults are the paper's standard case."""

    a_km: float = 130000.0
    """km; (60268, 10000000]: distance of the box from the planet's centre: outside Saturn's equatorial radius, and
    within 10^7 km where its tide still dominates a local box"""

    n_particles: int = 500
    """[2, 1000000]: number of particles in the box"""

    density: float = 900.0
    """kg m^-3; [1, 100000]: internal density of the particles"""

    tau: float = 0.25
    """(0, 2]: dynamical optical depth Σπr²/L²; fixes the box side L (denser layers cannot be placed)"""

    seed: int = 0
    """[0, 2^63 - 1]: seed of the initial conditions' random numbers"""

    c_init: float | None = None
    """m s^-1; [0, 1]: initial velocity dispersion per axis; unset: 2 r_max Ω"""

    planet_gm: float = 3.7931187e16
    """m^3 s^-2; (0, 1e+22]: the planet's GM (Saturn's)"""

    frame: str = "hill"
    """'hill' | 'inertial': hill: Hill's equations (7-9) in the rotating frame; inertial: free space, a plain
    periodic box"""

    steps_per_impact: float = 50.0
    """[10, 100000]: RK4 steps per impact duration π/ω0 (fewer than 10 cannot resolve an impact)"""

    stepping: str = "fast"
    """'fast' | 'paper': fast: particles that cannot touch anything move in one exact step per ΔT; paper: every
    particle every RK4 step"""

    integrator: str = "rk4_onset"
    """'rk4_onset' | 'rk4_split' | 'rk4': rk4_onset: a contact begun inside a step caught up at its end; rk4_split:
    steps split at damped onsets; rk4: plain, the dashpot switched on inside the step"""

    sizes: Sizes = field(default_factory=Sizes)
    gravity: Gravity = field(default_factory=Gravity)
    impacts: Impacts = field(default_factory=Impacts)
    friction: Friction = field(default_factory=Friction)
