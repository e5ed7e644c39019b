"""ringsim: local shearing-box N-body simulations of the onset of gravitational accretion in
Saturn's rings (Karjalainen & Salo 2004). The core is C++ (``ringsim._core``); this package holds
scenes in physical units, the simulation object and the command line."""

from __future__ import annotations

from ringsim import _core
from ringsim._core import SATURN_GM, G, bridges_eps, clipped_dashpot, damping_for_restitution
from ringsim.scene import Scene
from ringsim.scene_fields import Friction, Gravity, Impacts, Sizes
from ringsim.simulation import Simulation

__version__: str = _core.__version__


def r_p(a_km: float, r1: float = 1.0, r2: float = 1.0, density: float = 900.0, planet_gm: float = SATURN_GM) -> float:
    """r_p = (r1 + r2)/R_Hill of eqs. (4)-(5); radii in m, density in kg/m³, distance in km."""
    return float(_core.hill_r_p(planet_gm, a_km, r1, r2, density))


__all__ = [
    "G",
    "SATURN_GM",
    "Friction",
    "Gravity",
    "Impacts",
    "Scene",
    "Simulation",
    "Sizes",
    "__version__",
    "bridges_eps",
    "clipped_dashpot",
    "damping_for_restitution",
    "r_p",
]
