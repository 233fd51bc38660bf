// The Young-Laplace reference (tools/young_laplace.h) against its two analytic limits.
//   Bo -> 0: the spherical cap, h = R (1 - cos t), a = R sin t, V = pi R^3 (2 - 3 cos t + cos^3
//   t)/3. Bo -> infinity: a puddle, whose height is 2 l_c sin(t / 2) (the 2-D meniscus: the
//   pressure rho g h at the base balances the surface's turning through t). The azimuthal curvature
//   of the rim, sin(phi)/x ~ 1/a against z/l_c^2 ~ 1/l_c, corrects it by a relative O(l_c / a).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "tools/young_laplace.h"

namespace droplet::young_laplace {
namespace {

constexpr double kPi = std::numbers::pi;

double radians(double deg) { return deg * kPi / 180.0; }

double cap_volume(double r, double t) {
  const double c = std::cos(t);
  return kPi * r * r * r * (2.0 - 3.0 * c + c * c * c) / 3.0;
}

TEST(YoungLaplace, WithoutGravityIsTheSphericalCap) {
  for (const double deg : {30.0, 45.0, 90.0, 135.0, 150.0}) {
    const double t = radians(deg), r = 1.7e-3;
    DropSpec spec;
    spec.volume = cap_volume(r, t);
    spec.contact_angle_deg = deg;
    spec.gravity = 0.0;
    const Drop d = solve(spec);
    SCOPED_TRACE(deg);
    // RK4 error ~ (theta / steps)^4, bisection to ~1e-15 in log b: far below 1e-9.
    EXPECT_NEAR(d.apex_radius / r, 1.0, 1e-9);
    EXPECT_NEAR(d.height / (r * (1.0 - std::cos(t))), 1.0, 1e-9);
    EXPECT_NEAR(d.base_radius / (r * std::sin(t)), 1.0, 1e-9);
    EXPECT_NEAR(d.volume / spec.volume, 1.0, 1e-9);
    EXPECT_TRUE(std::isinf(d.capillary_length));
    EXPECT_EQ(d.bond, 0.0);
  }
}

TEST(YoungLaplace, SmallBondDepartsFromTheCapInProportionToBo) {
  // Water, 1 uL-ish drops at two Bond numbers a factor 10 apart: the height's departure from
  // the cap of the same volume is first order in Bo (the drop flattens), so it shrinks tenfold.
  for (const double deg : {45.0, 90.0, 135.0}) {
    const double t = radians(deg);
    std::array<double, 2> departure{};
    for (int k = 0; k < 2; ++k) {
      DropSpec spec;
      spec.contact_angle_deg = deg;
      spec.volume = 1e-9;
      const double r0 = std::cbrt(3.0 * spec.volume / (4.0 * kPi));
      const double bond = k == 0 ? 1e-2 : 1e-3;
      spec.gravity = bond * spec.surface_tension / (spec.density * r0 * r0);
      const Drop d = solve(spec);
      EXPECT_NEAR(d.bond, bond, 1e-12);
      const double c = std::cos(t);
      const double r = std::cbrt(3.0 * spec.volume / (kPi * (2.0 - 3.0 * c + c * c * c)));
      departure[static_cast<std::size_t>(k)] = 1.0 - d.height / (r * (1.0 - c));
      EXPECT_GT(departure[static_cast<std::size_t>(k)], 0.0) << "gravity flattens: " << deg;
    }
    EXPECT_NEAR(departure[0] / departure[1], 10.0, 0.5) << deg;
  }
}

TEST(YoungLaplace, LargeBondGivesThePuddleHeight) {
  for (const double deg : {45.0, 90.0, 135.0}) {
    const double t = radians(deg);
    double previous_error = std::numeric_limits<double>::infinity();
    for (const double size_lc : {20.0, 80.0}) {  // base radius about this many l_c
      DropSpec spec;
      spec.contact_angle_deg = deg;
      const double lc = std::sqrt(spec.surface_tension / (spec.density * spec.gravity));
      const double puddle = 2.0 * lc * std::sin(t / 2.0);
      spec.volume = kPi * std::pow(size_lc * lc, 2) * puddle;
      const Drop d = solve(spec, 20000);
      const double error = std::abs(d.height / puddle - 1.0);
      SCOPED_TRACE(::testing::Message() << deg << " deg, a = " << d.base_radius / lc << " l_c");
      EXPECT_LT(error, lc / d.base_radius);
      EXPECT_NEAR(d.volume / spec.volume, 1.0, 1e-9);
      // O(l_c / a): four times wider, about four times closer.
      if (std::isfinite(previous_error)) {
        EXPECT_GT(previous_error / error, 3.0);
        EXPECT_LT(previous_error / error, 5.0);
      }
      previous_error = error;
    }
  }
}

TEST(YoungLaplace, StepsConvergeAtFourthOrder) {
  DropSpec spec;
  spec.volume = 33e-9;
  spec.contact_angle_deg = 120.0;
  const Drop fine = solve(spec, 8000);
  const double e_coarse = std::abs(solve(spec, 50).height - fine.height);
  const double e_finer = std::abs(solve(spec, 100).height - fine.height);
  EXPECT_GT(e_coarse / e_finer, 12.0);  // 2^4 = 16 for fourth order
  EXPECT_LT(e_coarse / e_finer, 20.0);
}

TEST(YoungLaplace, BadInputNamesTheField) {
  auto message = [](DropSpec spec) {
    try {
      solve(spec);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  DropSpec spec;
  spec.volume = 1e-9;
  DropSpec v = spec;
  v.volume = -1.0;
  EXPECT_NE(message(v).find("volume"), std::string::npos) << message(v);
  DropSpec a = spec;
  a.contact_angle_deg = 180.0;
  EXPECT_NE(message(a).find("angle"), std::string::npos) << message(a);
  DropSpec g = spec;
  g.gravity = -9.81;
  EXPECT_NE(message(g).find("g = "), std::string::npos) << message(g);
  DropSpec s = spec;
  s.surface_tension = 0.0;
  EXPECT_NE(message(s).find("gamma"), std::string::npos) << message(s);
}

TEST(YoungLaplace, TheProfileHoldsTheVolumeReported) {
  // The returned profile, integrated again by the trapezoid rule (pi x^2 dz), holds the volume.
  DropSpec spec;
  spec.volume = 33e-9;
  spec.contact_angle_deg = 120.0;
  const Drop d = solve(spec, 20000);
  double v = 0.0;
  for (std::size_t i = 1; i < d.profile.size(); ++i) {
    const auto& a = d.profile[i - 1];
    const auto& b = d.profile[i];
    v += kPi * 0.5 * (a.x * a.x + b.x * b.x) * (b.z - a.z);
  }
  EXPECT_NEAR(v / spec.volume, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(d.profile.back().x, d.base_radius);
  EXPECT_DOUBLE_EQ(d.profile.back().z, d.height);
}

}  // namespace
}  // namespace droplet::young_laplace
