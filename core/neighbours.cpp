#include "neighbours.hpp"

#include <algorithm>
#include <cmath>

namespace ringsim {

namespace {

bool same(const ContactPair& a, const ContactPair& b) { return a.i == b.i && a.j == b.j; }

// Particles binned in x-y cells of side ≥ reach (the layer is thin); with fewer than 3 cells a row, one cell.
class CellGrid {
 public:
  CellGrid(const ParticleState& st, const ShearingBox& box, double reach)
      : box_(box), reach_(reach), cells_(static_cast<int>(box.L / reach)), cell_(box.L / std::max(cells_, 1)) {
    if (cells_ < 3) return;
    head_.assign(static_cast<std::size_t>(cells_) * cells_, -1);
    next_.assign(static_cast<std::size_t>(st.size()), -1);
    for (Eigen::Index i = 0; i < st.size(); ++i) {
      const auto c = static_cast<std::size_t>(index(st.pos(i, 0))) * cells_ + index(st.pos(i, 1));
      next_[static_cast<std::size_t>(i)] = head_[c];
      head_[c] = static_cast<int>(i);
    }
  }

  // f(j) for each particle j whose nearest image may lie within reach of particle i at shear offset s (i itself
  // included). With only three cells a row, the shifted y range of a boundary column can meet a cell twice, so j
  // may come twice.
  template <class F>
  void near(const ParticleState& st, double s, Eigen::Index i, F&& f) const {
    if (cells_ < 3) {
      for (Eigen::Index j = 0; j < st.size(); ++j) f(j);
      return;
    }
    const int cx = index(st.pos(i, 0));
    const double yi = st.pos(i, 1);
    for (int ox = -1; ox <= 1; ++ox) {
      // A column across the x boundary is seen through the sheared image, so its y range is shifted by ∓s.
      int gx = cx + ox;
      double y_shift = 0.0;  // y of the image column seen from i, minus y of the stored column
      if (gx < 0) {
        gx += cells_;
        y_shift = s;  // seen from the left edge, the right column is the −L image, at y + s
      } else if (gx >= cells_) {
        gx -= cells_;
        y_shift = -s;
      }
      const int lo = static_cast<int>(std::floor((yi - y_shift - reach_ + box_.half) / cell_));
      const int hi = static_cast<int>(std::floor((yi - y_shift + reach_ + box_.half) / cell_));
      for (int gy = lo; gy <= hi; ++gy) {
        const int wy = ((gy % cells_) + cells_) % cells_;
        for (int j = head_[static_cast<std::size_t>(gx) * cells_ + wy]; j >= 0; j = next_[static_cast<std::size_t>(j)])
          f(static_cast<Eigen::Index>(j));
      }
    }
  }

 private:
  int index(double c) const {
    const int k = static_cast<int>(std::floor((c + box_.half) / cell_));
    return ((k % cells_) + cells_) % cells_;
  }

  const ShearingBox& box_;
  double reach_;  // m
  int cells_;
  double cell_;   // m
  std::vector<int> head_, next_;
};

// Appends (min, max) of i and j to out when their nearest-image gap at shear offset s is below skin.
void consider(const ParticleState& st, const ShearingBox& box, double s, double skin, Eigen::Index i, Eigen::Index j,
              std::vector<ContactPair>& out) {
  double dx = st.pos(i, 0) - st.pos(j, 0), dy = st.pos(i, 1) - st.pos(j, 1), dvy = 0.0;
  const double dz = st.pos(i, 2) - st.pos(j, 2);
  box.nearest(s, dx, dy, dvy);
  const double reach = st.radius(i) + st.radius(j) + skin;
  if (dx * dx + dy * dy + dz * dz < reach * reach) {
    ContactPair p;
    p.i = static_cast<std::uint32_t>(std::min(i, j));
    p.j = static_cast<std::uint32_t>(std::max(i, j));
    out.push_back(p);
  }
}

// Every pair whose nearest-image gap at t is below skin, sorted by (i, j); reach ≥ 2 r_max + skin sizes the cells.
std::vector<ContactPair> pairs_within(const ParticleState& st, const ShearingBox& box, double t, double skin,
                                      double reach, std::size_t expected) {
  const auto n = st.size();
  const double s = box.offset(t);
  const CellGrid grid(st, box, reach);
  std::vector<ContactPair> found;
  found.reserve(expected);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::size_t first = found.size();  // i's pairs (i, j > i): sorted by j below, the list stays sorted
    grid.near(st, s, i, [&](Eigen::Index j) {
      if (j > i) consider(st, box, s, skin, i, j, found);
    });
    std::sort(found.begin() + static_cast<std::ptrdiff_t>(first), found.end(),
              [](const auto& a, const auto& b) { return a.j < b.j; });
  }
  found.erase(std::unique(found.begin(), found.end(), same), found.end());
  return found;
}

}  // namespace

std::vector<ContactPair> overlapping_pairs(const ParticleState& st, const ShearingBox& box, double t) {
  return pairs_within(st, box, t, 0.0, 2.0 * st.radius.maxCoeff(), static_cast<std::size_t>(st.size()));
}

void NeighbourList::rebuild(const ParticleState& st, const ShearingBox& box, double t) {
  const auto n = st.size();
  std::vector<ContactPair> fresh = pairs_within(st, box, t, skin, reach_max, pairs.size() + static_cast<std::size_t>(n));

  // Carry the contact history over (both lists are sorted by (i, j)); a pair in contact is always
  // within the skin, so no history is lost.
  auto old = pairs.begin();
  for (auto& p : fresh) {
    while (old != pairs.end() && pair_order(*old, p)) ++old;
    if (old != pairs.end() && same(*old, p)) p = *old;
  }
  pairs.swap(fresh);
  moved.reset(static_cast<std::size_t>(n), t);
  valid = true;
}

std::int64_t NeighbourList::refresh(const ParticleState& st, const ShearingBox& box, double t, double shear_rate,
                                    double target) {
  const auto n = static_cast<std::size_t>(st.size());
  std::vector<std::uint8_t> stale(n, 0);
  std::vector<Eigen::Index> requery;
  for (std::size_t i = 0; i < n; ++i)
    if (moved.share(i, shear_rate, reach_max, t) > 0.5 * target) {
      stale[i] = 1;
      requery.push_back(static_cast<Eigen::Index>(i));
    }
  if (requery.empty()) return 0;
  // Past a quarter of the particles, one pass over all (each pair examined once) costs less than the merge.
  if (4 * requery.size() > n) {
    rebuild(st, box, t);
    return static_cast<std::int64_t>(n);
  }
  const double s = box.offset(t);
  const CellGrid grid(st, box, reach_max);
  std::vector<ContactPair> found;
  for (const Eigen::Index i : requery)
    grid.near(st, s, i, [&](Eigen::Index j) {
      if (j != i) consider(st, box, s, skin, i, j, found);
    });
  std::sort(found.begin(), found.end(), pair_order);
  found.erase(std::unique(found.begin(), found.end(), same), found.end());

  // The stale particles' pairs are replaced by those found (history carried over); the others' are kept.
  std::vector<ContactPair> merged;
  merged.reserve(pairs.size() + found.size());
  auto f = found.begin();
  for (const auto& p : pairs) {
    for (; f != found.end() && pair_order(*f, p); ++f) merged.push_back(*f);
    if (f != found.end() && same(*f, p)) {
      merged.push_back(p);
      ++f;
    } else if (!stale[p.i] && !stale[p.j]) {
      merged.push_back(p);
    }  // else: a stale particle's pair now beyond the skin, so neither in contact nor pending
  }
  merged.insert(merged.end(), f, found.end());
  pairs.swap(merged);
  for (const Eigen::Index i : requery) moved.restart(static_cast<std::size_t>(i), t);
  return static_cast<std::int64_t>(requery.size());
}

void NeighbourList::advance(const ParticleState& st, double shear_rate, double dt) {
  for (Eigen::Index i = 0; i < st.size(); ++i) {
    const double ux = st.vel(i, 0), uy = st.vel(i, 1) + shear_rate * st.pos(i, 0), uz = st.vel(i, 2);
    moved.path[static_cast<std::size_t>(i)] += std::sqrt(ux * ux + uy * uy + uz * uz) * dt;
  }
}

void NeighbourList::add_paths(const std::vector<double>& increment) {
  for (std::size_t i = 0; i < moved.path.size(); ++i) moved.path[i] += increment[i];
}

}  // namespace ringsim
