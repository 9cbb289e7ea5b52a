#pragma once
// Closed-form beam theory for the verification and comparison suites of both methods, written
// once: Timoshenko cantilevers of rectangular section (Timoshenko and Gere, "Mechanics of
// Materials", 1972, sec. 10.8; shear correction factor kappa = 5/6 for a rectangle, 6/7 for a
// solid circle, Cowper 1966, "The shear coefficient in Timoshenko's beam theory", J. Appl. Mech.
// 33, table 1, nu -> 0).
// For wood along the grain: E = E_L, and G = the shear modulus of the bending plane (G_LT for a
// load along T, G_LR for a load along R).
#include <numbers>

namespace wood {

struct RectangularSection {
  double width = 0;  ///< perpendicular to the load [m]
  double depth = 0;  ///< along the load [m]
  double area() const { return width * depth; }
  double second_moment() const {
    return width * depth * depth * depth / 12;
  }  ///< about the neutral axis [m^4]
};

inline constexpr double kRectangleShearFactor = 5.0 / 6.0;

struct CircularSection {
  double radius = 0;  ///< [m]
  double area() const { return std::numbers::pi * radius * radius; }
  /// About a diameter [m^4]
  double second_moment() const { return std::numbers::pi * radius * radius * radius * radius / 4; }
};

/// Solid circle: kappa = 6 (1 + nu) / (7 + 6 nu) (Cowper 1966, table 1), at nu -> 0 as for the
/// rectangle; nu = 0.5 gives 0.9, 5 % more.
inline constexpr double kCircleShearFactor = 6.0 / 7.0;

/// Tip deflection of a cantilever of length L under an end load F:
///   w = F L^3 / (3 E I) + F L / (kappa G A).
inline double timoshenko_tip_deflection(double F, double L, double E, double G,
                                        const RectangularSection& s,
                                        double kappa = kRectangleShearFactor) {
  return F * L * L * L / (3 * E * s.second_moment()) + F * L / (kappa * G * s.area());
}

/// The same for any section of second moment I [m^4] and area A [m^2].
inline double timoshenko_tip_deflection(double F, double L, double E, double G, double I, double A,
                                        double kappa) {
  return F * L * L * L / (3 * E * I) + F * L / (kappa * G * A);
}

/// Deflection of a cantilever clamped at x = c under a total force F spread uniformly over
/// [a, b] (q = F / (b - a)), as the mean over [a, b]: the work-conjugate measure both methods
/// report for a force handle. With the beam's Green's function (unit load at s, deflection at x,
/// lever arms from the clamp)
///   G(x, s) = min^2 (3 max - min) / (6 E I) + min / (kappa G A),  min/max of (x - c, s - c),
/// the mean is W = F / l^2 int_a^b int_a^b G dx ds, l = b - a; integrated exactly (the integrand
/// is piecewise cubic), with m = (a + b) / 2 - c the lever arm of the load's centre:
///   W = F (m^3 / 3 + l^3 / 120) / (E I) + F (m - l / 6) / (kappa G A).
/// For l -> 0 this is the tip-load formula at lever arm m.
inline double timoshenko_distributed_load_deflection(double F, double c, double a, double b,
                                                     double E, double G,
                                                     const RectangularSection& s,
                                                     double kappa = kRectangleShearFactor) {
  const double m = 0.5 * (a + b) - c, l = b - a;
  return F * (m * m * m / 3 + l * l * l / 120) / (E * s.second_moment()) +
         F * (m - l / 6) / (kappa * G * s.area());
}

/// Deflection of a simply supported beam of span L (supports at 0 and L) under a total force F
/// spread uniformly over [L/2 - l/2, L/2 + l/2], as the mean over the loaded length (the
/// work-conjugate measure, as above). With the simply supported beam's Green's function, for
/// x <= s (Timoshenko and Gere 1972, sec. 9.4, and the shear term of sec. 10.8),
///   G(x, s) = x (L - s) (L^2 - x^2 - (L - s)^2) / (6 E I L) + x (L - s) / (kappa G A L),
/// integrated exactly over the loaded square:
///   W = F (L^3 / 48 - L l^2 / 48 + l^3 / 120) / (E I) + F (L / 4 - l / 6) / (kappa G A).
/// For l -> 0 this is the three-point bending formula F L^3 / (48 E I) + F L / (4 kappa G A).
inline double timoshenko_three_point_deflection(double F, double L, double l, double E, double G,
                                                const RectangularSection& s,
                                                double kappa = kRectangleShearFactor) {
  return F * (L * L * L / 48 - L * l * l / 48 + l * l * l / 120) / (E * s.second_moment()) +
         F * (L / 4 - l / 6) / (kappa * G * s.area());
}

}  // namespace wood
