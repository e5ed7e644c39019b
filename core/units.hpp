#pragma once
// Physical constants, SI units throughout the core.

namespace ringsim::units {

inline constexpr double G = 6.67430e-11;           // m^3 kg^-1 s^-2 (CODATA 2018)
inline constexpr double saturn_gm = 3.7931187e16;  // m^3 s^-2, Saturn's GM
inline constexpr double km = 1.0e3;                // m per km
inline constexpr double saturn_radius_km = 60268.0; // km, Saturn's equatorial radius (1 bar)
inline constexpr double pi = 3.14159265358979323846;

}  // namespace ringsim::units
