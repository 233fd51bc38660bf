// The vapour field on frozen shapes, apart from the flow: a sphere in free space (exact
// 4 pi R D dc) and spherical caps on a plane (Popov 2005, exact total and profile), first as
// exact level sets, then made of particles seeded on the lattice at several spacings.
// Lines "vapour ..." are read by scripts/validate-vapour.sh (docs/validation.md); the DISABLED_
// sweeps are the finer spacings that script runs (--gtest_also_run_disabled_tests).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "collision/contact.h"
#include "engine/diffusion_evaporation.h"
#include "engine/evaporation_reference.h"
#include "engine/vapour_field.h"
#include "engine/vapour_properties.h"

namespace droplet {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadius = 1e-3;  // m

// Colour of an exact sphere: 1/2 on its surface, falling through it over two cells.
auto sphere_colour(const Vec3& centre, double radius, double cell) {
  return [=](const Vec3& x) { return 0.5 - ((x - centre).norm() - radius) / (4.0 * cell); };
}
auto uniform(double t) {
  return [t](const Vec3&) { return t; };
}

GridSolve solve_unit(const VapourGrid& grid, std::vector<double>& field, double tolerance = 1e-10) {
  const std::vector<double> one(grid.interfaces().size(), 1.0);
  return grid.solve(one, field, tolerance);
}

// A level open plate at z = 0, 20 R square.
std::unique_ptr<collision::ContactBackend> level_plate() {
  std::vector<collision::TriangleMesh> plate{
      collision::make_slope_plate(0, 20 * kRadius, 20 * kRadius, Vec3::Zero(), 1)};
  return collision::make_fcl_backend(std::move(plate));
}

// A closed box whose top face is z = 0 (4 R deep, 20 R square), outward normals.
std::unique_ptr<collision::ContactBackend> solid_block() {
  collision::TriangleMesh box;
  const double a = 10 * kRadius, d = 4 * kRadius;
  for (int k = 0; k < 8; ++k)
    box.vertices.emplace_back(k & 1 ? a : -a, k & 2 ? a : -a, k & 4 ? 0.0 : -d);
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    box.triangles.emplace_back(f[0], f[1], f[2]);
    box.triangles.emplace_back(f[0], f[2], f[3]);
  }
  std::vector<collision::TriangleMesh> meshes{box};
  return collision::make_fcl_backend(std::move(meshes));
}

const char* far_name(FarField f) { return f == FarField::robin ? "robin" : "fixed"; }

// The nested levels the run lays out (engine/diffusion_evaporation.cpp); 0: one stretched grid.
constexpr int kNested = 4;

TEST(Reference, PopovTotalMeetsItsExactLimits) {
  // A hemisphere on a plane is half of a sphere in free space: 2 pi a.
  EXPECT_NEAR(reference::popov_cap_flux(1.0, kPi / 2), 2.0 * kPi, 1e-9);
  // A flat disc (theta -> 0): 4 a, the flux of a disc of radius a on an insulating plane.
  EXPECT_NEAR(reference::popov_cap_flux(1.0, 1e-6), 4.0, 1e-4);
  // Hu & Larson fitted 0.27 theta^2 + 1.30 to the same problem below 90 degrees; computed
  // here it stays within 2.3 % of Popov there (1.8 % high at 1 degree, 2.2 % low at 30).
  for (double deg : {1.0, 10.0, 30.0, 45.0, 60.0, 90.0}) {
    const double theta = deg * kPi / 180.0;
    EXPECT_NEAR(reference::hu_larson_cap_flux(1.0, theta) / reference::popov_cap_flux(1.0, theta),
                1.0, 0.025)
        << deg;
  }
  // A ball touching the plane (theta -> pi, sphere radius R = a / sin theta): 4 pi R ln 2.
  // The integrand's cutoff grows as 1 / (pi - theta); at 179 deg it lies past where cosh and
  // sinh overflow (the lifetime test's reference once came out NaN there).
  for (double deg : {170.0, 179.0, 179.9}) {
    const double theta = deg * kPi / 180.0;
    const double flux = reference::popov_cap_flux(std::sin(theta), theta);
    ASSERT_TRUE(std::isfinite(flux)) << deg;
    EXPECT_NEAR(flux / (4.0 * kPi * std::log(2.0)), 1.0, deg < 175.0 ? 0.05 : 0.01) << deg;
  }
}

TEST(Reference, PopovProfileIsUniformOnAHemisphereAndIntegratesToTheTotal) {
  for (double r : {0.0, 0.3, 0.6, 0.9}) {
    EXPECT_NEAR(reference::popov_local_flux(r, 1.0, kPi / 2), 1.0, 1e-6) << r;
  }
  // The profile over the surface of a 60 degree cap sums to Popov's total. Sphere radius
  // Rs = a / sin(theta); area between r and r + dr: 2 pi r Rs / sqrt(Rs^2 - r^2) dr; r = a sin(u)
  // takes the worst of the (1 - r^2/a^2)^-lambda end singularity away.
  const double theta = kPi / 3, rs = 1.0 / std::sin(theta);
  double total = 0.0;
  const int n = 48;
  for (int k = 0; k < n; ++k) {
    const double u = (k + 0.5) * (kPi / 2) / n, r = std::sin(u), dr = std::cos(u) * (kPi / 2) / n;
    total += reference::popov_local_flux(r, 1.0, theta) * 2 * kPi * r * rs /
             std::sqrt(rs * rs - r * r) * dr;
  }
  EXPECT_NEAR(total / reference::popov_cap_flux(1.0, theta), 1.0, 0.01);
}

TEST(Reference, StillAirWetBulbBalancesHeatAndLatentHeat) {
  const double ts = reference::still_air_wet_bulb(35.0, 0.5);
  EXPECT_LT(ts, 35.0);
  const double heat = water::air_conductivity(35.0) * (35.0 - ts);
  const double latent =
      water::latent_heat(ts) * water::vapour_diffusivity(35.0) *
      (water::saturation_concentration(ts) - 0.5 * water::saturation_concentration(35.0));
  EXPECT_NEAR(heat / latent, 1.0, 1e-9);
  // Saturated air: no evaporation, the drop stays at the air temperature.
  EXPECT_NEAR(reference::still_air_wet_bulb(25.0, 1.0), 25.0, 1e-9);
}

TEST(Reference, ConstantAngleTimeIntegratesTheRate) {
  // A hemisphere (Popov's 2 pi a): rho 2 pi a^2 da/dt = -2 pi a D dc, so a^2 falls as
  // 2 D dc t / rho and the whole drop goes in rho a0^2 / (2 D dc).
  const double a0 = 1.0e-3, rho = 1000.0, d_dc = 2.5e-5 * 0.0115;
  const double v0 = reference::cap_volume(a0, kPi / 2);
  EXPECT_NEAR(reference::constant_angle_time(v0, 0.0, kPi / 2,
                                             reference::popov_cap_flux(1.0, kPi / 2), rho, d_dc) /
                  (rho * a0 * a0 / (2.0 * d_dc)),
              1.0, 1e-9);
  // At 30 degrees with Hu & Larson's rate, from v0 to a tenth of it, against the rate stepped
  // in volume (midpoint rule, 20000 steps: error ~1e-8).
  const double theta = kPi / 6, f = reference::hu_larson_cap_flux(1.0, theta);
  const double v_start = 1.0e-9, v_end = 0.1e-9;
  double t = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double v = v_start - (k + 0.5) * (v_start - v_end) / n;
    t += (v_start - v_end) / n * rho /
         (d_dc * reference::hu_larson_cap_flux(reference::cap_contact_radius(v, theta), theta));
  }
  EXPECT_NEAR(reference::constant_angle_time(v_start, v_end, theta, f, rho, d_dc) / t, 1.0, 1e-6);
}

TEST(VapourProperties, PublishedValuesAt25C) {
  EXPECT_NEAR(water::saturation_pressure(25.0), 3169.0, 3.0);         // Pa (Buck; tables 3169.9)
  EXPECT_NEAR(water::saturation_concentration(25.0), 0.02303, 5e-5);  // kg/m^3
  EXPECT_NEAR(water::vapour_diffusivity(25.0), 2.50e-5, 0.01e-5);     // m^2/s
  EXPECT_NEAR(water::latent_heat(25.0), 2.442e6, 0.002e6);            // J/kg (tables 2.442e6)
  EXPECT_NEAR(water::air_conductivity(26.85), 0.0263, 1e-6);          // W/(m K) at 300 K
}

TEST(VapourField, OuterFluxEqualsInterfaceFluxAndTheWarmStartHolds) {
  const double cell = kRadius / 5;
  VapourGridLayout layout{cell, 1.2, 3 * kRadius, FarField::robin, kNested};
  VapourGrid grid(Vec3::Constant(-1.5 * kRadius), Vec3::Constant(1.5 * kRadius), layout, nullptr,
                  {});
  grid.sample_functions(sphere_colour(Vec3::Zero(), kRadius, cell), uniform(20.0), Vec3::Zero());
  std::vector<double> field;
  const GridSolve s = solve_unit(grid, field);
  EXPECT_GT(s.total, 0.0);
  EXPECT_NEAR(s.far_total / s.total, 1.0, 1e-6);
  const GridSolve again = solve_unit(grid, field);
  EXPECT_LE(again.iterations, 2);
  EXPECT_NEAR(again.total, s.total, 1e-8 * s.total);
  // Linear in the surface value: twice the value, twice the flux.
  std::vector<double> fresh;
  const std::vector<double> two(grid.interfaces().size(), 2.0);
  EXPECT_NEAR(grid.solve(two, fresh, 1e-10).total / s.total, 2.0, 1e-6);
}

// The step's tolerance (DiffusionEvaporation::kSolveTolerance) holds the fluxes to a tenth of the
// refresh change (1 %): warm-started from the field of a sphere moved by a quarter cell and 1 %
// smaller, as a run re-solves, the total within 1e-3 of a solve to 1e-10, each link within 3 %
// of the mean link flux.
TEST(VapourField, AWarmSolveToTheStepsToleranceHoldsTheFluxes) {
  const double cell = kRadius / 8;
  VapourGridLayout layout{cell, 1.2, 6 * kRadius, FarField::robin, kNested};
  VapourGrid grid(Vec3::Constant(-1.4 * kRadius), Vec3::Constant(1.4 * kRadius), layout, nullptr,
                  {});
  std::vector<double> start;
  grid.sample_functions(sphere_colour(Vec3(0.25 * cell, 0, 0), 0.99 * kRadius, cell), uniform(20.0),
                        Vec3::Zero());
  solve_unit(grid, start, 1e-10);
  grid.sample_functions(sphere_colour(Vec3::Zero(), kRadius, cell), uniform(20.0), Vec3::Zero());
  std::vector<double> loose = start, exact = start;
  const GridSolve step = solve_unit(grid, loose, DiffusionEvaporation::kSolveTolerance);
  const GridSolve reference = solve_unit(grid, exact, 1e-10);
  std::cout << "warm solve iterations=" << step.iterations << " (to 1e-10: " << reference.iterations
            << ") total=" << step.total / reference.total - 1.0 << "\n";
  EXPECT_GT(step.iterations, 0);
  EXPECT_NEAR(step.total / reference.total, 1.0, 1e-3);
  const double mean = reference.total / static_cast<double>(reference.flux.size());
  for (std::size_t k = 0; k < step.flux.size(); ++k) {
    EXPECT_NEAR(step.flux[k], reference.flux[k], 0.03 * mean) << k;
  }
}

// One exact sphere: its flux against 4 pi R, printed for the table.
double sphere_ratio(int cells_per_radius, double far, FarField ff, int nested = kNested) {
  const double cell = kRadius / cells_per_radius;
  VapourGridLayout layout{cell, 1.2, far * kRadius, ff, nested};
  VapourGrid grid(Vec3::Constant(-1.3 * kRadius), Vec3::Constant(1.3 * kRadius), layout, nullptr,
                  {});
  grid.sample_functions(sphere_colour(Vec3::Zero(), kRadius, cell), uniform(20.0), Vec3::Zero());
  std::vector<double> field;
  const GridSolve s = solve_unit(grid, field, 1e-9);
  const double ratio = s.total / reference::sphere_flux(kRadius);
  std::cout << "vapour shape=sphere-exact cells_per_radius=" << cells_per_radius << " far=" << far
            << " far_field=" << far_name(ff) << " nested=" << nested
            << " cells=" << grid.cell_count() << " ratio=" << ratio
            << " iterations=" << s.iterations << "\n";
  return ratio;
}

TEST(VapourField, SphereInFreeSpaceConvergesAndTheRobinFarFieldHolds) {
  for (int nested : {kNested, 0}) {
    const double coarse = sphere_ratio(5, 3.0, FarField::robin, nested);
    const double fine = sphere_ratio(10, 3.0, FarField::robin, nested);
    EXPECT_LT(std::abs(fine - 1.0), 0.6 * std::abs(coarse - 1.0)) << nested;  // first order
    EXPECT_LT(std::abs(fine - 1.0), 0.005) << nested;
    EXPECT_LT(std::abs(coarse - 1.0), 0.01) << nested;
  }
  // c = c_inf on the faces of the stretched grid 3 R out: the flux of a sphere inside a sphere
  // of about that radius, R L / (L - R), a third more, where Robin is within 1 %.
  const double fixed = sphere_ratio(5, 3.0, FarField::fixed, 0);
  EXPECT_GT(fixed, 1.25);
}

TEST(VapourField, DISABLED_SphereSweep) {
  for (int per_radius : {5, 10, 20})
    for (double far : {3.0, 8.0})
      for (FarField ff : {FarField::robin, FarField::fixed})
        for (int nested : {kNested, 0}) sphere_ratio(per_radius, far, ff, nested);
}

// Flux per area of the cap's surface in rings of r / a, against Popov's J averaged over the
// same rings (area element 2 pi r Rs / sqrt(Rs^2 - r^2) dr of the cap of contact radius a),
// and the share of the total that leaves inside each ring's outer radius against Popov's.
// Ring by ring the grid's flux scatters by +-10 % (each link's flux is placed where it meets
// the surface, and the links of a ring a cell or two wide depend on how the staircase falls);
// the cumulative share does not. Printed: "vapour profile ..." (scripts/validate-vapour.sh).
struct Profile {
  std::vector<double> middle;      // r / a at the ring's middle
  std::vector<double> flux;        // the grid's flux per area, D dc / a
  std::vector<double> popov;       // Popov's J averaged over the ring, D dc / a
  std::vector<double> difference;  // measured minus Popov's share inside the ring's outer radius
};

// lambda of J ~ A (1 - r^2/a^2)^(-lambda) fitted by least squares to ln J at the rings' middles.
double fitted_exponent(const std::vector<double>& middle, const std::vector<double>& flux) {
  double mx = 0.0, my = 0.0;
  const double n = static_cast<double>(middle.size());
  for (std::size_t i = 0; i < middle.size(); ++i) {
    mx += std::log(1.0 - middle[i] * middle[i]) / n, my += std::log(flux[i]) / n;
  }
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < middle.size(); ++i) {
    const double x = std::log(1.0 - middle[i] * middle[i]) - mx;
    sxy += x * (std::log(flux[i]) - my), sxx += x * x;
  }
  return -sxy / sxx;
}

// `given`: bin each link's flux at the particle it is given to (Particles::vapour_flux, as a
// run has it) instead of where the link meets the surface.
Profile print_profile(const VapourGrid& grid, const GridSolve& s, double a, double theta,
                      const char* shape, int per_radius, int rings,
                      const Particles* given = nullptr) {
  const double rs = a / std::sin(theta);
  std::vector<double> flux(static_cast<std::size_t>(rings) + 1, 0.0);
  Profile out;
  for (std::size_t k = 0; k < grid.interfaces().size(); ++k) {
    const GridInterface& f = grid.interfaces()[k];
    const Vec3& x = given ? given->position[static_cast<std::size_t>(f.particle)] : f.point;
    const int ring = std::min(rings, static_cast<int>(std::hypot(x.x(), x.y()) / a * rings));
    flux[static_cast<std::size_t>(ring)] += s.flux[k];
  }
  const double total = reference::popov_cap_flux(a, theta);
  double inside = 0.0, inside_popov = 0.0;
  for (int ring = 0; ring < rings; ++ring) {
    const double r0 = a * ring / rings, r1 = a * (ring + 1) / rings;
    double area = 0.0, want = 0.0;
    for (int q = 0; q < 16; ++q) {
      const double r = r0 + (q + 0.5) * (r1 - r0) / 16, dr = (r1 - r0) / 16;
      const double da = 2 * kPi * r * rs / std::sqrt(rs * rs - r * r) * dr;
      area += da;
      want += reference::popov_local_flux(r, a, theta) * da;
    }
    inside += flux[static_cast<std::size_t>(ring)] / s.total;
    inside_popov += want / total;
    const double mid = (ring + 0.5) / rings;
    out.middle.push_back(mid);
    out.flux.push_back(flux[static_cast<std::size_t>(ring)] / area * a);
    out.popov.push_back(want / area * a);
    out.difference.push_back(inside - inside_popov);
    std::cout << "vapour profile shape=" << shape << " theta=" << theta * 180 / kPi
              << " cells_per_radius=" << per_radius << " r_over_a=" << mid
              << " flux=" << out.flux.back() << " popov=" << out.popov.back()
              << " deegan_shape=" << std::pow(1.0 - mid * mid, -reference::deegan_exponent(theta))
              << " inside=" << inside << " inside_popov=" << inside_popov << "\n";
  }
  return out;
}

// An exact cap of contact radius a and angle theta on the plane z = 0.
double cap_ratio(double theta_deg, int cells_per_radius, const collision::ContactBackend* solids,
                 const char* solid_name, Profile* profile = nullptr) {
  const double theta = theta_deg * kPi / 180.0, a = kRadius;
  const double rs = a / std::sin(theta), zc = -rs * std::cos(theta);
  const double cell = a / cells_per_radius;
  const double top = zc + rs, half = theta > kPi / 2 ? rs : a;
  VapourGridLayout layout{cell, 1.2, 3 * std::max(half, top), FarField::robin, kNested};
  VapourGrid grid(Vec3(-half - 2 * cell, -half - 2 * cell, -2 * cell),
                  Vec3(half + 2 * cell, half + 2 * cell, top + 2 * cell), layout, solids,
                  GridPlane{2, 0.0});
  const auto sphere = sphere_colour(Vec3(0, 0, zc), rs, cell);
  auto cap = [&](const Vec3& x) { return x.z() > 0.0 ? sphere(x) : 0.0; };  // above the plate only
  grid.sample_functions(cap, uniform(20.0), Vec3::Zero());
  std::vector<double> field;
  const GridSolve s = solve_unit(grid, field, 1e-9);
  const double ratio = s.total / reference::popov_cap_flux(a, theta);
  std::cout << "vapour shape=cap-exact solid=" << solid_name << " theta=" << theta_deg
            << " cells_per_radius=" << cells_per_radius << " cells=" << grid.cell_count()
            << " solid_cells=" << grid.solid_cells() << " ratio=" << ratio
            << " iterations=" << s.iterations << "\n";
  if (profile) *profile = print_profile(grid, s, a, theta, "cap-exact", cells_per_radius, 5);
  return ratio;
}

TEST(VapourField, HemisphereOnAnOpenPlateAndOnAClosedBlockIsHalfASphere) {
  const auto plate = level_plate();
  const auto block = solid_block();
  EXPECT_NEAR(cap_ratio(90, 8, plate.get(), "open-plate"), 1.0, 0.01);
  EXPECT_NEAR(cap_ratio(90, 8, block.get(), "closed-block"), 1.0, 0.01);
}

TEST(VapourField, CapsOnAPlateFollowPopov) {
  const auto plate = level_plate();
  for (double deg : {45.0, 120.0})
    EXPECT_NEAR(cap_ratio(deg, 8, plate.get(), "open-plate"), 1.0, 0.03) << deg;
  // Along the radius of a 60 degree cap: the share of the flux inside r / a = 0.2 ... 0.8
  // within 0.02 of Popov's (the last ring's J grows without bound at the contact line).
  Profile profile;
  cap_ratio(60, 10, plate.get(), "open-plate", &profile);
  for (std::size_t ring = 0; ring + 1 < profile.difference.size(); ++ring)
    EXPECT_NEAR(profile.difference[ring], 0.0, 0.02) << ring;
}

TEST(VapourField, DISABLED_CapSweep) {
  const auto plate = level_plate();
  for (double deg : {30.0, 60.0, 90.0, 120.0})
    for (int per_radius : {5, 10, 20}) {
      Profile profile;  // printed for theta <= 90 deg (Popov's local flux)
      cap_ratio(deg, per_radius, plate.get(), "open-plate", deg <= 90.0 ? &profile : nullptr);
    }
}

// Particles on the lattice (spacing dx, seeded mass): a ball of radius R in free space, or a cap
// of angle theta on the plate z = 0 (sites (i, j, k + 1/2) dx, as seeding puts them over a
// plate), with the wall fields the contact stage would give them.
struct Lattice {
  Particles p;
  double dx;
  CubicSplineKernel kernel;
  explicit Lattice(double spacing) : dx(spacing), kernel(1.3 * spacing) {}
  double mass() const { return 1000.0 * dx * dx * dx; }
  double volume() const { return static_cast<double>(p.size()) * dx * dx * dx; }
};

Lattice particle_ball(double radius, double dx) {
  Lattice l(dx);
  const int m = static_cast<int>(radius / dx) + 1;
  for (int k = -m; k <= m; ++k)
    for (int j = -m; j <= m; ++j)
      for (int i = -m; i <= m; ++i) {
        const Vec3 x = dx * Vec3(i, j, k);
        if (x.norm() <= radius) l.p.add(x, Vec3::Zero(), 20.0, l.mass());
      }
  return l;
}

Lattice particle_cap(double contact_radius, double theta, double dx) {
  Lattice l(dx);
  const double rs = contact_radius / std::sin(theta), zc = -rs * std::cos(theta);
  const int m = static_cast<int>(rs / dx) + 1;
  for (int k = 0; k <= 2 * m; ++k)
    for (int j = -m; j <= m; ++j)
      for (int i = -m; i <= m; ++i) {
        const Vec3 x(i * dx, j * dx, (k + 0.5) * dx);
        if ((x - Vec3(0, 0, zc)).norm() > rs) continue;
        l.p.add(x, Vec3::Zero(), 20.0, l.mass());
        const std::size_t n = l.p.size() - 1;
        if (x.z() < l.kernel.support()) {
          l.p.set_wall_surface(n, 0);
          l.p.set_wall_distance(n, x.z());
          l.p.set_wall_normal(n, Vec3::UnitZ());
        }
      }
  return l;
}

VapourGrid grid_around(const Lattice& l, double cell, const collision::ContactBackend* solids,
                       std::optional<GridPlane> plane) {
  Vec3 lo = l.p.position[0], hi = lo;
  for (const Vec3& x : l.p.position) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const Vec3 margin = Vec3::Constant(l.kernel.support() + 2 * cell);
  const double half = 0.5 * (hi - lo).maxCoeff();
  VapourGridLayout layout{cell, 1.2, 3 * (half + l.dx), FarField::robin, kNested};
  return VapourGrid(lo - margin, hi + margin, layout, solids, plane);
}

// The lattice ball's flux against 4 pi R_eq, R_eq the radius of its volume.
double ball_ratio(int per_radius) {
  const double dx = kRadius / per_radius;
  const Lattice l = particle_ball(kRadius, dx);
  VapourGrid grid = grid_around(l, dx, nullptr, {});
  grid.sample_particles(l.p, l.kernel, 1000.0, Vec3::Zero());
  std::vector<double> field;
  const GridSolve s = solve_unit(grid, field, 1e-9);
  const double r_eq = std::cbrt(3.0 * l.volume() / (4.0 * kPi));
  const double ratio = s.total / reference::sphere_flux(r_eq);
  // Every interface has its particle, the nearest to where the link meets the surface.
  for (const GridInterface& f : grid.interfaces()) EXPECT_GE(f.particle, 0);
  std::cout << "vapour shape=sphere-particles cells_per_radius=" << per_radius
            << " particles=" << l.p.size() << " cells=" << grid.cell_count() << " ratio=" << ratio
            << " iterations=" << s.iterations << "\n";
  return ratio;
}

TEST(VapourField, ParticleBallInFreeSpace) {
  EXPECT_NEAR(ball_ratio(5), 1.0, 0.03);
  EXPECT_NEAR(ball_ratio(8), 1.0, 0.02);
}

// Two lattice balls 8 R apart: with the fine cells only within reach of the particles, the
// core keeps the air between them coarse; the fluxes are those of the whole fine box (the
// air there is far from both, where the field is smooth) within 0.5 %, and each ball takes
// less than the 4 pi R_eq of a lone one (they shield each other: about R / d less each).
TEST(VapourField, FineCellsOnlyNearTheLiquidHoldTheFlux) {
  const double dx = kRadius / 5;
  Lattice l = particle_ball(kRadius, dx);
  const std::size_t one = l.p.size();
  for (std::size_t i = 0; i < one; ++i) {
    l.p.add(l.p.position[i] + Vec3(8 * kRadius, 0, 0), Vec3::Zero(), 20.0, l.mass());
  }
  Vec3 lo = l.p.position[0], hi = lo;
  for (const Vec3& x : l.p.position) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const Vec3 margin = Vec3::Constant(l.kernel.support() + 2 * dx);
  const VapourGridLayout layout{dx, 1.2, 3 * (0.5 * (hi - lo).maxCoeff() + dx), FarField::robin,
                                kNested};
  const double reach = l.kernel.support() + 2 * dx;
  VapourGrid whole(lo - margin, hi + margin, layout, nullptr, {});
  VapourGrid near(lo - margin, hi + margin, layout, nullptr, {}, l.p.position, reach);
  EXPECT_TRUE(near.holds(l.p.position, l.kernel.support()));
  EXPECT_FALSE(near.holds(std::vector<Vec3>{Vec3(4 * kRadius, 0, 0)}, l.kernel.support()));
  double total[2];
  for (VapourGrid* grid : {&whole, &near}) {
    grid->sample_particles(l.p, l.kernel, 1000.0, Vec3(4 * kRadius, 0, 0));
    std::vector<double> field;
    total[grid == &near] = solve_unit(*grid, field, 1e-9).total;
  }
  std::cout << "vapour shape=two-balls cells_whole=" << whole.cell_count()
            << " cells_near=" << near.cell_count() << " ratio=" << total[1] / total[0] << "\n";
  EXPECT_LT(near.cell_count(), whole.cell_count());
  EXPECT_NEAR(total[1] / total[0], 1.0, 0.005);
  const double r_eq = std::cbrt(3.0 * l.volume() / (8.0 * kPi));
  EXPECT_LT(total[1], 2.0 * reference::sphere_flux(r_eq));
  EXPECT_GT(total[1], 2.0 * reference::sphere_flux(r_eq) * (1.0 - 2.0 / 8.0));
}

TEST(VapourField, DISABLED_ParticleBallSweep) {
  for (int per_radius : {5, 10, 20}) ball_ratio(per_radius);
}

// The lattice cap's flux against Popov at the contact radius of its volume, and its flux
// along the radius against Popov's profile (printed: "vapour profile ...").
double particle_cap_ratio(double theta_deg, int per_radius, bool profile, Profile* rings = nullptr,
                          Profile* given = nullptr) {
  const double theta = theta_deg * kPi / 180.0, dx = kRadius / per_radius;
  const Lattice l = particle_cap(kRadius, theta, dx);
  const auto plate = level_plate();
  VapourGrid grid = grid_around(l, dx, plate.get(), GridPlane{2, 0.0});
  grid.sample_particles(l.p, l.kernel, 1000.0, Vec3::Zero());
  std::vector<double> field;
  const GridSolve s = solve_unit(grid, field, 1e-9);
  const double a = reference::cap_contact_radius(l.volume(), theta);
  const double ratio = s.total / reference::popov_cap_flux(a, theta);
  std::cout << "vapour shape=cap-particles theta=" << theta_deg
            << " cells_per_radius=" << per_radius << " particles=" << l.p.size()
            << " cells=" << grid.cell_count() << " ratio=" << ratio
            << " iterations=" << s.iterations << "\n";
  if (profile && theta <= kPi / 2) {
    const Profile p = print_profile(grid, s, a, theta, "cap-particles", per_radius, 5);
    if (rings) *rings = p;
    const Profile g = print_profile(grid, s, a, theta, "cap-given", per_radius, 5, &l.p);
    if (given) *given = g;
  }
  return ratio;
}

TEST(VapourField, ParticleCapsOnAPlateFollowPopov) {
  EXPECT_NEAR(particle_cap_ratio(90, 6, false), 1.0, 0.03);
  EXPECT_NEAR(particle_cap_ratio(60, 6, false), 1.0, 0.05);
}

// Along the radius of a drop made of particles (Deegan et al. 1997; Popov 2005): a 60 degree
// lattice cap at R/10 (994 particles), its flux in five rings of r / a against Popov's J over
// the same rings of the cap of its volume. The share of the total inside r = 0.2 ... 0.8 a
// within 0.02 (the exact level set's, CapsOnAPlateFollowPopov) plus what a contact line half
// a spacing off a moves it by: s'(r/a) (r/a) dx / (2a), s' = 2 pi r J (Rs / sqrt(Rs^2 - r^2)) /
// total from Popov's J; binned at the particles the links give their flux to, half a spacing
// more. And the flux grows towards the line, the coffee-ring mechanism: the
// exponent fitted to the five rings is positive and within 0.14 of the one fitted to Popov's
// ring means (a ring's flux scatters by 10 %, so the fit's slope by 0.07: two of it).
TEST(VapourField, ParticleCapsFluxAlongTheRadiusFollowsPopov) {
  const double deg = 60.0, theta = deg * kPi / 180.0, rs = 1.0 / std::sin(theta);
  const int per_radius = 10;
  Profile rings, given;
  particle_cap_ratio(deg, per_radius, true, &rings, &given);
  ASSERT_EQ(rings.difference.size(), 5u);
  ASSERT_EQ(given.difference.size(), 5u);
  const double total = reference::popov_cap_flux(1.0, theta);
  for (std::size_t ring = 0; ring + 1 < rings.difference.size(); ++ring) {
    const double m = 0.2 * static_cast<double>(ring + 1);  // the ring's outer r / a
    const double slope = 2 * kPi * m * reference::popov_local_flux(m, 1.0, theta) * rs /
                         std::sqrt(rs * rs - m * m) / total;
    EXPECT_NEAR(rings.difference[ring], 0.0, 0.02 + slope * m * 0.5 / per_radius) << m;
    // As given to the particles (vapour_flux): each lies up to half a spacing more inside.
    EXPECT_NEAR(given.difference[ring], 0.0, 0.02 + slope * m * 1.0 / per_radius) << m;
  }
  const double grid = fitted_exponent(rings.middle, rings.flux);
  const double popov = fitted_exponent(rings.middle, rings.popov);
  std::cout << "vapour profile-fit theta=" << deg << " lambda_grid=" << grid
            << " lambda_popov_rings=" << popov
            << " lambda_deegan=" << reference::deegan_exponent(theta) << "\n";
  EXPECT_GT(grid, 0.0);
  EXPECT_NEAR(grid, popov, 0.14);
}

// The thin-patch limit (docs/model.md 5b): a disc of particles one layer thick on the plate,
// its outermost centres at R (8 spacings), at its seeded mass and with every particle at 0.55 of
// it (as a patch is before its particles are removed at half their mass). The colour of the
// light patch reaches 1/2 nowhere (about 0.42 at most); its particles' own cells are liquid
// instead, so it keeps its flux. A particle's mass does not move the liquid's place: the two
// fluxes agree within dx / R (12.5 %), the rim's place to a cell (the seeded patch's edge
// lies where its colour falls to 1/2, the light patch's on the faces of its particles' cells;
// a disc's flux grows as its radius). Each at least that of the disc through the outermost
// centres, 4 R D dc (Popov's theta -> 0): a body that holds another evaporates faster.
TEST(VapourField, AParticlePatchOneLayerThickKeepsItsFluxAtAnyMass) {
  const double dx = kRadius / 8;
  Lattice l(dx);
  for (int j = -8; j <= 8; ++j)
    for (int i = -8; i <= 8; ++i) {
      if (i * i + j * j > 64) continue;
      l.p.add(Vec3(i * dx, j * dx, 0.5 * dx), Vec3::Zero(), 20.0, l.mass());
      const std::size_t n = l.p.size() - 1;
      l.p.set_wall_surface(n, 0);
      l.p.set_wall_distance(n, 0.5 * dx);
      l.p.set_wall_normal(n, Vec3::UnitZ());
    }
  const auto plate = level_plate();
  const double disc = 4.0 * kRadius;
  double total[2];
  for (int light = 0; light < 2; ++light) {
    for (double& m : l.p.mass) m = (light ? 0.55 : 1.0) * l.mass();
    VapourGrid grid = grid_around(l, dx, plate.get(), GridPlane{2, 0.0});
    grid.sample_particles(l.p, l.kernel, 1000.0, Vec3::Zero());
    std::vector<double> field;
    total[light] = solve_unit(grid, field, 1e-9).total;
    for (const GridInterface& f : grid.interfaces()) EXPECT_GE(f.particle, 0);
    std::cout << "vapour shape=patch mass=" << (light ? 0.55 : 1.0) << " particles=" << l.p.size()
              << " liquid_cells=" << grid.liquid_cells() << " flux/disc=" << total[light] / disc
              << "\n";
    EXPECT_GT(total[light], disc) << (light ? "light" : "seeded") << " patch";
  }
  EXPECT_NEAR(total[1] / total[0], 1.0, dx / kRadius);
}

// The flux along the radius at 30, 45, 60 and 90 deg, exact caps and lattice caps at R/5, R/10,
// R/20 (scripts/validate-vapour-profile.sh, docs/validation.md "Vapour field: the flux along
// the radius").
TEST(VapourField, DISABLED_ProfileSweep) {
  const auto plate = level_plate();
  for (double deg : {30.0, 45.0, 60.0, 90.0})
    for (int per_radius : {5, 10, 20}) {
      Profile profile;
      cap_ratio(deg, per_radius, plate.get(), "open-plate", &profile);
      particle_cap_ratio(deg, per_radius, true);
    }
}

TEST(VapourField, DISABLED_ParticleCapSweep) {
  for (double deg : {30.0, 60.0, 90.0, 120.0})
    for (int per_radius : {5, 10, 20}) particle_cap_ratio(deg, per_radius, true);
}

}  // namespace
}  // namespace droplet
