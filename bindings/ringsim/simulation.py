"""One simulation of one scene, advanced in paper mode (RK4 at a fixed step, gravity every ΔT)."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ringsim import _core
from ringsim.scene import Scene

FloatArray = npt.NDArray[np.float64]


class ContactOnsets(NamedTuple):
    """Contact onsets in the order they happened. An impact is one approach of two particles: a pair whose contact
    ends with negative Hill energy (½|v|² − 3/2 Ω²x² + ½ Ω²z² − G(m_i + m_j)/d, Ohtsuki's capture test) has not
    parted, and its next contact belongs to the same impact (``impact`` False) unless its surfaces were more than
    ``_core.IMPACT_CAPTURE_GAP`` of the smaller radius apart meanwhile. Without self-gravity every onset is an impact.

    ``i``, ``j`` the pair; ``speed`` normal approach speed (m/s); ``relative_speed`` |v_i - v_j| at the step boundary
    that counts the onset (m/s); ``gap`` the widest gap between the surfaces since the pair's previous contact (m;
    +inf: none seen since the pair came within the neighbour list's reach, or wider than that limit)."""

    i: npt.NDArray[np.uint32]
    j: npt.NDArray[np.uint32]
    speed: FloatArray
    relative_speed: FloatArray
    gap: FloatArray
    impact: npt.NDArray[np.bool_]


class Simulation:
    """Simulates a :class:`Scene`. Particles are drawn from the scene's seed unless given.

    State arrays are read-only NumPy views of the core's memory, in SI units and the rotating frame
    (x radial, y along the orbit, z vertical): ``positions`` (m), ``velocities`` (m/s), ``spins``
    (rad/s, inertial spin in rotating axes), ``radii`` (m), ``masses`` (kg).
    """

    def __init__(
        self,
        scene: Scene,
        *,
        positions: npt.ArrayLike | None = None,
        velocities: npt.ArrayLike | None = None,
        radii: npt.ArrayLike | None = None,
        spins: npt.ArrayLike | None = None,
    ) -> None:
        self.scene = scene
        given = [None if a is None else np.asarray(a, dtype=np.float64) for a in (positions, velocities, radii, spins)]
        self._sim = _core.Simulation(scene.to_core(), *given)

    def run(self, orbits: float) -> None:
        """Advances by `orbits` orbital periods (rounded to whole steps)."""
        if not np.isfinite(orbits) or orbits < 0:
            raise ValueError(f"orbits = {orbits!r} is not allowed: must be a finite number >= 0")
        self._sim.advance(int(round(orbits * self.derived["period"] / self.derived["dt"])))

    def advance(self, steps: int) -> None:
        """Advances by a number of RK4 steps."""
        self._sim.advance(steps)

    @staticmethod
    def _view(a: FloatArray) -> FloatArray:
        a.flags.writeable = False
        return a

    @property
    def positions(self) -> FloatArray:
        return self._view(self._sim.positions)

    @property
    def velocities(self) -> FloatArray:
        return self._view(self._sim.velocities)

    @property
    def spins(self) -> FloatArray:
        return self._view(self._sim.spins)

    @property
    def radii(self) -> FloatArray:
        return self._view(self._sim.radii)

    @property
    def masses(self) -> FloatArray:
        return self._view(self._sim.masses)

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return float(self._sim.time)

    @property
    def orbits(self) -> float:
        """Simulated time in orbital periods."""
        return self.time / self.derived["period"]

    @property
    def step(self) -> int:
        return int(self._sim.step)

    @property
    def counters(self) -> dict[str, float]:
        """Work counters: steps, impacts (one per approach, :class:`ContactOnsets`), contacts (every contact onset),
        contact and gravity pair evaluations,
        gravity refreshes, neighbour-list rebuilds and partial refreshes, max_overlap (ξ/(r_i + r_j)), wall_seconds."""
        return dict(self._sim.counters)

    @property
    def audit(self) -> bool:
        """Fast mode's audit (off by default): after every RK4 step of a fast step, the listed pairs its gap test
        let go are checked at the free particles' exact positions, and at the step's end every overlapping pair of
        particles (found on a cell grid) against the neighbour list: ``counters["let_go_touches"]`` counts those
        that overlap, ``counters["missed_contacts"]`` those of the fast steps kept (the others overlapped at their
        step's end, which redid the step with them: ``fast_redos``), i.e. contacts fast mode missed. It about
        doubles fast mode's time; trajectories are the same with it on or off."""
        return bool(self._sim.audit)

    @audit.setter
    def audit(self, on: bool) -> None:
        self._sim.audit = bool(on)

    @property
    def derived(self) -> dict[str, float]:
        """Derived quantities of the simulated particles (see :attr:`Scene.derived`)."""
        return dict(self._sim.derived)

    def energy(self) -> float:
        """Energy integral (A.1), J (conserved without impacts and boundary crossings)."""
        return float(self._sim.energy())

    def set_state(
        self, positions: npt.ArrayLike, velocities: npt.ArrayLike, spins: npt.ArrayLike | None = None
    ) -> None:
        """Replaces the state at the current time (N×3, SI); particles outside the box are replaced by
        their images, contact history restarts and gravity is refreshed at the next step."""
        self._sim.set_state(
            np.asarray(positions, dtype=np.float64),
            np.asarray(velocities, dtype=np.float64),
            None if spins is None else np.asarray(spins, dtype=np.float64),
        )

    def checkpoint(self) -> dict[str, Any]:
        """The full state to continue from, bit for bit: particles, contact history, gravity expansion,
        undrained impact events and counters (NumPy arrays and numbers)."""
        return dict(self._sim.checkpoint())

    def restore(self, checkpoint: dict[str, Any]) -> None:
        """Continues from :meth:`checkpoint` of a simulation of the same scene."""
        self._sim.restore(checkpoint)

    def drain_impacts(self) -> ContactOnsets:
        """The contact onsets since the last call, oldest first."""
        return ContactOnsets(*self._sim.drain_impacts())

    def probe_acceleration(
        self, *, frame: bool = True, gravity: bool = True, contacts: bool = True
    ) -> tuple[FloatArray, FloatArray]:
        """(acceleration m/s², spin derivative rad/s²) at the current state, from the chosen terms."""
        acc, dspin = self._sim.probe_acceleration(frame, gravity, contacts)
        return acc, dspin

    def gravity_field(self) -> tuple[FloatArray, FloatArray]:
        """(acceleration m/s², jerk m/s³) of self-gravity at the current state."""
        acc, jerk = self._sim.gravity_field()
        return acc, jerk

    def time_gravity(self, batches: int = 15, min_seconds: float = 0.003) -> dict[str, float]:
        """The gravity refresh of the current state timed as ../shared/limit's reference kernels are: the minimum
        over batches of this thread's CPU seconds per refresh (`thread_seconds`), the median wall seconds
        (`wall_seconds`), and the pairs one refresh examines (`pairs`)."""
        return dict(self._sim.time_gravity(batches, min_seconds))
