// The gravity pair loop compiled for one instruction set (flags in CMakeLists.txt); see gravity_kernel.hpp.
#include "gravity_kernel.hpp"

namespace ringsim {

std::int64_t gravity_pairs_avx2(GravityScratch& g, const ShearingBox& box, double s, double r_grav, bool with_jerk,
                                bool mixed) {
  return gravity_kernel::pair_sums(g, box, s, r_grav, with_jerk, mixed);
}

}  // namespace ringsim
