#pragma once
// Messages for refused scene parameters: every refusal names the parameter, its value and what
// is allowed, and is thrown as std::invalid_argument (Python sees ValueError).

#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ringsim {

[[noreturn]] inline void refuse(const std::string& name, const std::string& value, const std::string& allowed) {
  throw std::invalid_argument("scene parameter '" + name + "' = " + value + " is not allowed: " + allowed);
}

// Whole numbers up to 10^15 in full (1000000, not 1e+06), the rest to 6 significant digits.
inline std::string show(double v) {
  std::ostringstream s;
  if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15) {
    s << static_cast<long long>(v);
  } else {
    s.precision(6);
    s << v;
  }
  return s.str();
}

inline std::string show_value(double v) { return show(v); }
inline std::string show_value(const std::string& v) { return "'" + v + "'"; }
inline std::string show_value(std::int64_t v) { return std::to_string(v); }
inline std::string show_value(const std::optional<double>& v) { return v ? show(*v) : "unset"; }

// Requires lo < v < hi (or ≤ where closed); NaN never passes.
inline void require_range(const std::string& name, double v, double lo, double hi, bool lo_closed, bool hi_closed,
                          const std::string& unit = "") {
  const bool ok = std::isfinite(v) && (lo_closed ? v >= lo : v > lo) && (hi_closed ? v <= hi : v < hi);
  if (ok) return;
  std::string allowed = "must be a finite number with " + show(lo) + (lo_closed ? " <= " : " < ") + name +
                        (hi_closed ? " <= " : " < ") + show(hi);
  if (!unit.empty()) allowed += " (" + unit + ")";
  refuse(name, show(v), allowed);
}

}  // namespace ringsim
