"""Trajectories pinned bit for bit: a refactor or a pure speed change of the core must leave these digests as they
are (an intended change of the physics or of an algorithm updates them, saying why in its commit).

The scenes run without self-gravity, so no CPU-dependent gravity loop (AVX-512, AVX2 or the base one) enters and
the digests hold on every x86-64 machine for the portable build; a native build (-march=native, FMA contraction)
differs in the last bits and is not pinned. Each runs a 0.3-orbit dense box (N = 200, tau = 0.5, about 250 impacts)
in one stepping and restitution law; positions, velocities and spins are hashed as stored."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from ringsim import Friction, Gravity, Impacts, Scene, Simulation, _core

PINNED = {
    "paper": (dict(stepping="paper"), "334a42e80963a886"),
    "fast": (dict(stepping="fast"), "2070e844367e3d1c"),
    "fast, friction": (dict(stepping="fast", friction=Friction(law="coulomb", k_f=0.3)), "7efe475f81ef2e73"),
    "paper, constant eps": (
        dict(stepping="paper", impacts=Impacts(restitution="constant", eps_n=0.3)),
        "b058c9dd4982941e",
    ),
}


@pytest.mark.skipif(_core.NATIVE_BUILD, reason="a native build's results differ in the last bits; pinned: portable")
@pytest.mark.parametrize("case", list(PINNED))
def test_trajectories_are_pinned(case: str) -> None:
    overrides, digest = PINNED[case]
    sim = Simulation(Scene(n_particles=200, tau=0.5, seed=4, gravity=Gravity(law="none"), **overrides))
    sim.run(orbits=0.3)
    h = hashlib.sha256()
    for values in (sim.positions, sim.velocities, sim.spins):
        h.update(np.ascontiguousarray(values).tobytes())
    assert sim.counters["impacts"] > 200  # the scene is busy enough to exercise the contact code
    assert h.hexdigest()[:16] == digest
