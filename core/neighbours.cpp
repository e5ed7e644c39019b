#include "neighbours.hpp"

#include <algorithm>
#include <cmath>

namespace ringsim {

void NeighbourList::rebuild(const ParticleState& st, const ShearingBox& box, double t) {
  const auto n = st.size();
  const double s = box.offset(t);
  const double half = box.half, L = box.L;
  std::vector<ContactPair> fresh;
  fresh.reserve(pairs.size() + static_cast<std::size_t>(n));

  auto consider = [&](Eigen::Index i, Eigen::Index j) {
    double dx = st.pos(i, 0) - st.pos(j, 0), dy = st.pos(i, 1) - st.pos(j, 1), dvy = 0.0;
    const double dz = st.pos(i, 2) - st.pos(j, 2);
    box.nearest(s, dx, dy, dvy);
    const double reach = st.radius(i) + st.radius(j) + skin;
    if (dx * dx + dy * dy + dz * dz < reach * reach) {
      ContactPair p;
      p.i = static_cast<std::uint32_t>(std::min(i, j));
      p.j = static_cast<std::uint32_t>(std::max(i, j));
      fresh.push_back(p);
    }
  };

  const int cells = static_cast<int>(L / reach_max);
  if (cells < 3) {
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i + 1; j < n; ++j) consider(i, j);
  } else {
    // Cells in x and y (the layer is thin); a column across the x boundary is seen through the
    // sheared image, so its y range is shifted by ∓s.
    const double cell = L / cells;
    auto index = [&](double c) {
      const int k = static_cast<int>(std::floor((c + half) / cell));
      return ((k % cells) + cells) % cells;
    };
    std::vector<int> head(static_cast<std::size_t>(cells) * cells, -1), next(static_cast<std::size_t>(n), -1);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto c = static_cast<std::size_t>(index(st.pos(i, 0))) * cells + index(st.pos(i, 1));
      next[static_cast<std::size_t>(i)] = head[c];
      head[c] = static_cast<int>(i);
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::size_t first = fresh.size();  // i's pairs, (i, j > i): sorted by j below, the list stays sorted
      const int cx = index(st.pos(i, 0));
      const double yi = st.pos(i, 1);
      for (int ox = -1; ox <= 1; ++ox) {
        int gx = cx + ox;
        double y_shift = 0.0;  // y of the image column seen from i, minus y of the stored column
        if (gx < 0) {
          gx += cells;
          y_shift = s;  // seen from the left edge, the right column is the −L image, at y + s
        } else if (gx >= cells) {
          gx -= cells;
          y_shift = -s;
        }
        const int lo = static_cast<int>(std::floor((yi - y_shift - reach_max + half) / cell));
        const int hi = static_cast<int>(std::floor((yi - y_shift + reach_max + half) / cell));
        for (int gy = lo; gy <= hi; ++gy) {
          const int wy = ((gy % cells) + cells) % cells;
          for (int j = head[static_cast<std::size_t>(gx) * cells + wy]; j >= 0; j = next[static_cast<std::size_t>(j)])
            if (j > i) consider(i, j);
        }
      }
      std::sort(fresh.begin() + static_cast<std::ptrdiff_t>(first), fresh.end(),
                [](const auto& a, const auto& b) { return a.j < b.j; });
    }
  }
  // Sorted by (i, j) either way. With only three cells a row, the shifted y range of a boundary column can meet a cell twice.
  fresh.erase(std::unique(fresh.begin(), fresh.end(), [](const auto& a, const auto& b) { return a.i == b.i && a.j == b.j; }),
              fresh.end());

  // Carry the contact history over (both lists are sorted by (i, j)); a pair in contact is always
  // within the skin, so no history is lost.
  auto old = pairs.begin();
  for (auto& p : fresh) {
    while (old != pairs.end() && (old->i < p.i || (old->i == p.i && old->j < p.j))) ++old;
    if (old != pairs.end() && old->i == p.i && old->j == p.j) p = *old;
  }
  pairs.swap(fresh);
  path.assign(static_cast<std::size_t>(n), 0.0);
  max_path = 0.0;
  built_at = t;
  valid = true;
}

void NeighbourList::advance(const ParticleState& st, double shear_rate, double dt, double t) {
  const auto n = st.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ux = st.vel(i, 0), uy = st.vel(i, 1) + shear_rate * st.pos(i, 0), uz = st.vel(i, 2);
    double& p = path[static_cast<std::size_t>(i)];
    p += std::sqrt(ux * ux + uy * uy + uz * uz) * dt;
    max_path = std::max(max_path, p);
  }
  // Two particles close their gap by at most both paths plus the shear across ≤ reach_max;
  // half the skin is kept in reserve for the velocity change within a step.
  if (closing(shear_rate, t) > 0.5 * skin) valid = false;
}

void NeighbourList::add_paths(const std::vector<double>& increment, double shear_rate, double t) {
  for (std::size_t i = 0; i < path.size(); ++i) {
    path[i] += increment[i];
    max_path = std::max(max_path, path[i]);
  }
  if (closing(shear_rate, t) > 0.5 * skin) valid = false;
}

}  // namespace ringsim
