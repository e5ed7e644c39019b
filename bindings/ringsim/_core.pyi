"""Type stub of the C++ extension ringsim._core (SI units)."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
__git_commit__: str
G: float
SATURN_GM: float

FloatArray = npt.NDArray[np.float64]

def clipped_dashpot(g: float) -> tuple[float, float]: ...
def damping_for_restitution(eps: float) -> float: ...
def bridges_eps(v_n: float, v_c: float = 7.7e-5, exponent: float = -0.234, floor: float = 0.25) -> float: ...
def gravity_instruction_set() -> str: ...
def hill_r_p(planet_gm: float, a_km: float, r1: float, r2: float, density: float) -> float: ...
def overlapping_pairs(
    positions: FloatArray, radii: FloatArray, side: float, shear_offset: float
) -> tuple[npt.NDArray[np.uint32], npt.NDArray[np.uint32]]: ...

class SizeConfig:
    law: str
    radius: float
    r_min: float
    r_max: float
    q: float
    def __init__(self) -> None: ...

class GravityConfig:
    enabled: bool
    r_grav: float
    dt_orbits: float
    expansion: str
    precision: str
    def __init__(self) -> None: ...

class ImpactConfig:
    omega0_over_omega: float
    restitution: str
    eps_n: float
    v_c: float
    exponent: float
    floor: float
    def __init__(self) -> None: ...

class FrictionConfig:
    enabled: bool
    k_f: float
    def __init__(self) -> None: ...

class SceneConfig:
    planet_gm: float
    a_km: float
    n_particles: int
    density: float
    tau: float
    seed: int
    c_init: float | None
    frame: str
    steps_per_impact: float
    stepping: str
    integrator: str
    sizes: SizeConfig
    gravity: GravityConfig
    impacts: ImpactConfig
    friction: FrictionConfig
    def __init__(self) -> None: ...

def derive(config: SceneConfig) -> dict[str, float]: ...

class Simulation:
    def __init__(
        self,
        config: SceneConfig,
        positions: FloatArray | None = None,
        velocities: FloatArray | None = None,
        radii: FloatArray | None = None,
        spins: FloatArray | None = None,
    ) -> None: ...
    def advance(self, steps: int) -> None: ...
    @property
    def positions(self) -> FloatArray: ...
    @property
    def velocities(self) -> FloatArray: ...
    @property
    def spins(self) -> FloatArray: ...
    @property
    def radii(self) -> FloatArray: ...
    @property
    def masses(self) -> FloatArray: ...
    @property
    def time(self) -> float: ...
    @property
    def step(self) -> int: ...
    @property
    def counters(self) -> dict[str, float]: ...
    @property
    def audit(self) -> bool: ...
    @audit.setter
    def audit(self, value: bool) -> None: ...
    @property
    def derived(self) -> dict[str, float]: ...
    def energy(self) -> float: ...
    def checkpoint(self) -> dict[str, Any]: ...
    def restore(self, checkpoint: dict[str, Any]) -> None: ...
    def drain_impacts(self) -> tuple[npt.NDArray[np.uint32], npt.NDArray[np.uint32], FloatArray]: ...
    def set_state(self, positions: FloatArray, velocities: FloatArray, spins: FloatArray | None = None) -> None: ...
    def probe_acceleration(
        self, frame: bool = True, gravity: bool = True, contacts: bool = True
    ) -> tuple[FloatArray, FloatArray]: ...
    def gravity_field(self) -> tuple[FloatArray, FloatArray]: ...
    def time_gravity(self, batches: int = 15, min_seconds: float = 0.003) -> dict[str, float]: ...
