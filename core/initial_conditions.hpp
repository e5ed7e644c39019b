#pragma once
// Initial conditions: radii from the size law, τ met exactly by the box side, random
// non-overlapping positions, Gaussian velocities about the shear flow.

#include <vector>

#include "rng.hpp"
#include "scene.hpp"
#include "state.hpp"

namespace ringsim {

// N radii (m): identical, or drawn from dN/dr ∝ r^-q on [r_min, r_max] by inverse transform.
std::vector<double> draw_radii(const SceneConfig& config);

// Box side (m) for which Σπr²/L² = τ exactly.
double box_side(const std::vector<double>& radii, double tau);

// Positions uniform in x, y over the box and in z over a layer thick enough for a volume filling
// factor ≤ 0.1; velocities with dispersion c_init per axis about ẏ = −(3/2)Ωx. Zero spins.
ParticleState place_particles(const Setup& setup);

// The caller's particles (already validated by make_setup).
ParticleState particles_from(const Setup& setup, const InitialParticles& given);

}  // namespace ringsim
