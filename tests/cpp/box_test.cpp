// The shearing box's images: the nearest image of a pair across the sheared x boundary and the periodic y one.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "box.hpp"

using ringsim::ShearingBox;

TEST_CASE("the +L image's y offset is reduced into [-L/2, L/2)") {
  const ShearingBox box(100.0, 3.0);  // L = 100 m, (3/2) Omega L = 3 m/s
  CHECK(box.offset(0.0) == 0.0);
  CHECK(box.offset(10.0) == doctest::Approx(30.0));
  CHECK(box.offset(20.0) == doctest::Approx(-40.0));  // 60 m is beyond L/2: 60 - 100
  for (double t : {1.0, 17.3, 123.4, 1e4}) {
    const double s = box.offset(t);
    CHECK(s >= -box.half);
    CHECK(s < box.half);
    CHECK(std::remainder(s - 3.0 * t, 100.0) == doctest::Approx(0.0).epsilon(1e-9));
  }
}

TEST_CASE("a pair across x = +-L/2 is seen through the sheared image") {
  const double L = 100.0, half = 50.0, s = 20.0, shear = 3.0;
  // i near the right edge, j near the left one: j's image at x + L is 10 m away in x, shifted by -s in y
  double dx = 45.0 - (-45.0), dy = 5.0 - 0.0, dvy = 0.0;
  ShearingBox::nearest(L, half, s, shear, dx, dy, dvy);
  CHECK(dx == doctest::Approx(-10.0));
  CHECK(dy == doctest::Approx(25.0));  // y_i - (y_j - s)
  CHECK(dvy == doctest::Approx(3.0));  // the image orbits slower by (3/2) Omega L
  // within the box: unchanged
  dx = 10.0, dy = -20.0, dvy = 0.5;
  ShearingBox::nearest(L, half, s, shear, dx, dy, dvy);
  CHECK(dx == 10.0);
  CHECK(dy == -20.0);
  CHECK(dvy == 0.5);
  // across y = +-L/2 only: the plain periodic image
  dx = 0.0, dy = 70.0, dvy = 0.0;
  ShearingBox::nearest(L, half, s, shear, dx, dy, dvy);
  CHECK(dy == doctest::Approx(-30.0));
  CHECK(dvy == 0.0);
}
