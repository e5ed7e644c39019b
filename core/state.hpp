#pragma once
// Particle state: N×3 row-major arrays (x, y, z per row), so NumPy sees (N, 3) without copies.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace ringsim {

using Vec3Array = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Vec3 = Eigen::Vector3d;

struct ParticleState {
  Vec3Array pos;           // m, rotating frame; x radial, y along the orbit, z vertical
  Vec3Array vel;           // m s^-1, rotating frame
  Vec3Array spin;          // rad s^-1, inertial spin in rotating-frame axes (zero without friction)
  Eigen::VectorXd radius;  // m
  Eigen::VectorXd mass;    // kg
  Eigen::Index size() const { return pos.rows(); }
};

}  // namespace ringsim
