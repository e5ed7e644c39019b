// The spring-dashpot's restitution: the closed-form impact against the damping that inverts it, and Bridges' law.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "restitution.hpp"

TEST_CASE("an undamped spring returns every bit of the speed in half a period") {
  const auto hit = ringsim::clipped_dashpot(0.0);
  CHECK(hit.eps == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(hit.duration == doctest::Approx(M_PI).epsilon(1e-12));
}

TEST_CASE("damping_for_restitution inverts the clipped dashpot's impact") {
  for (double eps : {0.999, 0.9, 0.5, 0.25, 0.1, 0.05, 0.01}) {
    const double g = ringsim::damping_for_restitution(eps);
    CHECK(g > 0.0);
    CHECK(ringsim::clipped_dashpot(g).eps == doctest::Approx(eps).epsilon(1e-12));
  }
  // the clipping drops the dashpot's pull at the end of the contact, which the unclipped underdamped oscillator,
  // eps = exp(-pi g / sqrt(1 - g^2)), would spend: the clipped impact returns more of the speed
  for (double g : {0.01, 0.05, 0.2}) {
    const double unclipped = std::exp(-M_PI * g / std::sqrt(1 - g * g));
    CHECK(ringsim::clipped_dashpot(g).eps > unclipped);
  }
}

TEST_CASE("Bridges et al.'s law: 1 below v_c, a power law above it, never below its floor") {
  const ringsim::BridgesLaw law{7.7e-5, -0.234, 0.25};
  CHECK(law.eps(1e-6) == 1.0);
  CHECK(law.eps(7.7e-5) == 1.0);
  CHECK(law.eps(7.7e-4) == doctest::Approx(std::pow(10.0, -0.234)).epsilon(1e-14));
  CHECK(law.eps(10.0) == 0.25);
}
