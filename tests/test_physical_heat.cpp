// Heat in joules (engine/physical_heat.h): areas from the geometry, conduction that only moves
// heat and follows the heat equation, latent heat and the solid's exchange exactly as written.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "engine/neighbour_grid.h"
#include "engine/physical_heat.h"
#include "engine/vapour_properties.h"

namespace droplet {
namespace {

constexpr double kPi = std::numbers::pi;

struct HeatCase {
  Model model;
  SphConstants k;
  PhysicalHeat heat;
  Particles p;
  NeighbourLists nl;
  std::vector<double> scratch;
  explicit HeatCase(double dx) : model(with_spacing(dx)), k(model, 1e-3), heat(k, dx, 1000.0) {}
  static Model with_spacing(double dx) {
    Model m;
    m.fluid.particle_spacing = dx;
    m.evaporation.heat_form = HeatForm::physical;
    m.evaporation.form = EvaporationForm::diffusion;
    return m;
  }
  double dx() const { return model.fluid.particle_spacing; }
  void add(const Vec3& x, double t) { p.add(x, Vec3::Zero(), t, k.particle_mass); }
  void finish() {
    NeighbourGrid().build(p.position, k.kernel.support(), nl);
    compute_density(model, k, nl, p, scratch);
  }
  double energy() const {  // J, sum of m c T
    double e = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      e += p.mass[i] * water::kSpecificHeat * p.temperature[i];
    return e;
  }
};

// On a plate: layers at d = dx/2, 3dx/2, ... with their wall fields.
void on_plate(HeatCase& s, std::size_t i) {
  s.p.set_wall_surface(i, 0);
  s.p.set_wall_distance(i, s.p.position[i].z());
  s.p.set_wall_normal(i, Vec3::UnitZ());
}

TEST(PhysicalHeat, FootprintAreaOfASlabOnAPlateIsItsArea) {
  HeatCase s(1e-4);
  const int side = 8, layers = 5;
  for (int z = 0; z < layers; ++z)
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < side; ++x) s.add(s.dx() * Vec3(x, y, z + 0.5), 20.0);
  s.model.surfaces = {SurfaceMaterial{}};
  for (std::size_t i = 0; i < s.p.size(); ++i) on_plate(s, i);
  double area = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) area += s.heat.contact_area(s.k, s.p, i);
  EXPECT_NEAR(area / (side * side * s.dx() * s.dx()), 1.0, 1e-12);
  EXPECT_NEAR(s.heat.contact_normalisation(), 0.5, 0.05);  // about the continuum's 1/2
}

// The colour-gradient area of a lattice ball against 4 pi R_eq^2, at three spacings. The
// normalisation makes a flat face exact; a curved one reads low by about h / R (the layer
// the colour falls through is a shell of smaller area), so the error halves with the spacing.
TEST(PhysicalHeat, SurfaceAreaOfALatticeBallConverges) {
  const double radius = 1e-3;
  double last = 1.0;
  for (int per_radius : {5, 10, 20}) {
    HeatCase s(radius / per_radius);
    const int m = per_radius + 1;
    for (int z = -m; z <= m; ++z)
      for (int y = -m; y <= m; ++y)
        for (int x = -m; x <= m; ++x)
          if (Vec3(x, y, z).norm() <= per_radius) s.add(s.dx() * Vec3(x, y, z), 20.0);
    s.finish();
    std::vector<double> area;
    s.heat.surface_areas(s.k, s.nl, s.p, area);
    double total = 0.0;
    for (double a : area) total += a;
    const double r_eq = std::cbrt(3.0 * s.p.size() / (4.0 * kPi)) * s.dx();
    const double error = std::abs(total / (4 * kPi * r_eq * r_eq) - 1.0);
    std::cout << "heat area shape=ball cells_per_radius=" << per_radius
              << " ratio=" << total / (4 * kPi * r_eq * r_eq) << "\n";
    EXPECT_LT(error, 0.6 * last) << per_radius;
    last = error;
  }
  EXPECT_LT(last, 0.03);
}

// A lattice slab, temperature 20 + 5 sin(2 pi x / L) along x (periodic in effect: the middle
// of a long slab), nothing in or out: the energy is kept, and the mode decays at alpha k^2.
TEST(PhysicalHeat, ConductionKeepsTheEnergyAndFollowsTheHeatEquation) {
  HeatCase s(1e-4);
  const int wavelength = 16, length = 3 * wavelength, side = 8;
  const double L = wavelength * s.dx();
  for (int z = 0; z < side; ++z)
    for (int y = 0; y < side; ++y)
      for (int x = 0; x < length; ++x)
        s.add(s.dx() * Vec3(x, y, z), 20.0 + 5.0 * std::sin(2 * kPi * x * s.dx() / L));
  s.finish();
  const double e0 = s.energy();
  // The centre particle's amplitude: interior of the slab, a crest at x = 4 + 16.
  std::size_t probe = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    const Vec3 x = s.p.position[i] / s.dx();
    if (std::lround(x.x()) == 20 && std::lround(x.y()) == 4 && std::lround(x.z()) == 4) probe = i;
  }
  const double alpha = water::kThermalConductivity / (1000.0 * water::kSpecificHeat);
  const double rate = alpha * std::pow(2 * kPi / L, 2);  // 1/s
  const double duration = 0.5 / rate;
  const std::vector<double> loss(s.p.size(), 0.0);
  const int steps = 20;
  int substeps = 0;
  for (int step = 0; step < steps; ++step) {
    substeps +=
        s.heat.apply(s.model, s.k, loss, duration / steps, s.nl, s.p, s.scratch).conduction_steps;
  }
  EXPECT_GT(substeps, steps);  // the stability limit took over
  EXPECT_NEAR(s.energy() / e0, 1.0, 1e-12);
  const double amplitude = s.p.temperature[probe] - 20.0;
  std::cout << "heat conduction amplitude=" << amplitude << " want=" << 5.0 * std::exp(-0.5)
            << "\n";
  EXPECT_NEAR(amplitude / (5.0 * std::exp(-0.5)), 1.0, 0.05);
}

// One particle alone: the latent heat of what it loses, from the heat capacity of what stays;
// and on a conducting plate, exact exponential relaxation to the plate's temperature.
TEST(PhysicalHeat, LatentHeatAndTheSolidAsWritten) {
  HeatCase s(1e-4);
  s.add(Vec3(0, 0, 0.5e-4), 20.0);
  s.model.surfaces = {SurfaceMaterial{}};
  s.model.surfaces[0].temperature = 30.0;
  s.model.surfaces[0].conductance = 0.0;
  s.finish();
  const double m = s.k.particle_mass, dm = 0.01 * m;
  s.heat.apply(s.model, s.k, std::vector<double>{dm}, 1.0, s.nl, s.p, s.scratch);
  EXPECT_NEAR(s.p.temperature[0],
              20.0 - water::latent_heat(20.0) * dm / ((m - dm) * water::kSpecificHeat), 1e-12);
  on_plate(s, 0);
  s.p.temperature[0] = 20.0;
  s.model.surfaces[0].conductance = 500.0;  // W/(m^2 K)
  const double rate = 500.0 * s.heat.contact_area(s.k, s.p, 0) / (m * water::kSpecificHeat);
  const PhysicalHeatFlow f =
      s.heat.apply(s.model, s.k, std::vector<double>{0.0}, 2.0, s.nl, s.p, s.scratch);
  const double want = 30.0 - 10.0 * std::exp(-rate * 2.0);
  EXPECT_NEAR(s.p.temperature[0], want, 1e-12);
  EXPECT_NEAR(f.from_solid, m * water::kSpecificHeat * (want - 20.0), 1e-15);
}

// A fixed coefficient: the air brings h A (T_air - T) to the ball, A its colour-gradient area.
TEST(PhysicalHeat, AFixedCoefficientHeatsThroughTheSurfaceArea) {
  HeatCase s(1e-4);
  for (int z = -6; z <= 6; ++z)
    for (int y = -6; y <= 6; ++y)
      for (int x = -6; x <= 6; ++x)
        if (Vec3(x, y, z).norm() <= 5.0) s.add(s.dx() * Vec3(x, y, z), 20.0);
  s.finish();
  s.model.heat.air_temperature = 30.0;
  s.model.heat.air_heat_transfer = 20.0;
  std::vector<double> area;
  s.heat.surface_areas(s.k, s.nl, s.p, area);
  double total = 0.0;
  for (double a : area) total += a;
  const PhysicalHeatFlow f =
      s.heat.apply(s.model, s.k, std::vector<double>(s.p.size(), 0.0), 1e-3, s.nl, s.p, s.scratch);
  EXPECT_NEAR(f.from_air, 20.0 * total * 10.0 * 1e-3, 1e-12 * f.from_air);
}

}  // namespace
}  // namespace droplet
