// wall_tank: a column of water settled at rest in a tank (a floor and four side walls, the
// generated plates), for scripts/validate-wall-density.sh: where the layer on the floor sits
// and what density it reads (fluid.wall_density, docs/model.md section 2). Water H deep in a
// tank L wide, seeded on the lattice dx/2 clear of every wall, gravity 9.81, no tension,
// Monaghan's alpha (0.2) to let the sound waves die out, until --end. Prints one line:
//   dx particles time mean_speed push/weight d1 d2 d3 d4 rho1 rho2 rho3 rho4 rho1_hydrostatic
// (SI units): the mean height above the floor and the mean density of the centre's four lowest
// layers (the particles within L/4 of the axis), and the first layer's density as the bulk's
// hydrostatic profile, fitted to layers 2-6 (a line in z), has it at its height.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/wall_boundary.h"
#include "scenes/scene.h"
#include "setup/setup.h"

namespace {

std::string exact(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return std::string(text);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Water settled in a tank: the height and density of the layer on the floor"};
  double dx = 2e-4, depth = 3e-3, width = 3e-3, end = 0.05, alpha = 0.2;
  std::string density = "continuum", pressure = "mirror";
  int threads = 1;
  bool floor_only = false;
  app.add_option("--dx", dx, "Particle spacing, m")->capture_default_str();
  app.add_option("--depth", depth, "Water depth H, m")->capture_default_str();
  app.add_option("--width", width, "Tank width L, m")->capture_default_str();
  app.add_option("--end", end, "Simulated time, s")->capture_default_str();
  app.add_option("--alpha", alpha, "Monaghan's artificial viscosity alpha")->capture_default_str();
  app.add_option("--wall-density", density, "fluid.wall_density")
      ->check(CLI::IsMember({"continuum", "layered"}))
      ->capture_default_str();
  app.add_option("--wall-pressure", pressure, "fluid.wall_pressure")
      ->check(CLI::IsMember({"mirror", "consistent"}))
      ->capture_default_str();
  app.add_flag(
      "--floor-only", floor_only,
      "No side walls: a wide slab whose centre is read before its edges' slump reaches it");
  app.add_option("--threads", threads, "OpenMP threads")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  // Whole lattice sites: L / dx columns and H / dx layers, the walls dx/2 beyond the outermost.
  const int columns = static_cast<int>(std::lround(width / dx));
  const int layers = static_cast<int>(std::lround(depth / dx));
  const double l = columns * dx, h = layers * dx, wall = 2.0 * h;
  const std::string half = exact(0.5 * l * (1.0 + 1e-9));  // the walls a hair outside dx/2
  const std::string plate = "temperature: 20 }";
  const droplet::scenes::Scene scene = droplet::scenes::parse_scene(
      "name: tank\nthreads: " + std::to_string(threads) + "\ntime: { end: " + exact(end) +
          ", output_interval: " + exact(end) + " }\ndomain: { min: [" + exact(-l) + ", " +
          exact(-l) + ", " + exact(-h) + "], max: [" + exact(l) + ", " + exact(l) + ", " +
          exact(3.0 * h) + "] }\nfluid: { particle_spacing: " + exact(dx) + ", viscosity_alpha: " +
          exact(alpha) + ", wall_density: " + density + ", wall_pressure: " + pressure +
          " }\nair: { temperature: 20 }\n"
          "model: { tension_c: 0, evaporation_temperature: 100 }\n"
          "drops: [ { shape: box, size: [" +
          exact(l * 1.00001) + ", " + exact(l * 1.00001) + ", " + exact(h * 1.00001) +
          "], position: [0, 0, " + exact(0.5 * h) + "], temperature: 20 } ]\n" +
          "surfaces:\n"
          "  - { slope_deg: 0, length: " +
          exact(2.0 * l) + ", width: " + exact(2.0 * l) + ", " + plate +
          (floor_only
               ? std::string("\n")
               : "\n  - { slope_deg: 0, length: " + exact(wall) + ", width: " + exact(2.0 * l) +
                     ", rotation_deg: [0, 90, 0], position: [" + half + ", 0, " +
                     exact(0.5 * wall) + "], " + plate +
                     "\n  - { slope_deg: 0, length: " + exact(wall) + ", width: " + exact(2.0 * l) +
                     ", rotation_deg: [0, 90, 0], position: [-" + half + ", 0, " +
                     exact(0.5 * wall) + "], " + plate +
                     "\n  - { slope_deg: 0, length: " + exact(2.0 * l) + ", width: " + exact(wall) +
                     ", rotation_deg: [90, 0, 0], position: [0, " + half + ", " +
                     exact(0.5 * wall) + "], " + plate +
                     "\n  - { slope_deg: 0, length: " + exact(2.0 * l) + ", width: " + exact(wall) +
                     ", rotation_deg: [90, 0, 0], position: [0, -" + half + ", " +
                     exact(0.5 * wall) + "], " + plate + "\n"),
      "tank.yaml");
  droplet::BuiltScene built = droplet::build_scene(scene);
  droplet::Simulation& sim = *built.simulation;
  droplet::Particles& p = sim.particles_for_testing();
  const std::size_t n = p.size();
  std::vector<int> layer_of(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const droplet::Vec3 x = p.position[i];
    if (std::abs(x.x()) < 0.25 * l && std::abs(x.y()) < 0.25 * l)
      layer_of[i] = static_cast<int>(std::floor(x.z() / dx));
  }
  while (sim.time() < end) sim.step();
  if (p.size() != n) {
    std::fprintf(stderr, "wall_tank: particles were lost\n");
    return 1;
  }
  std::vector<double> height(layers, 0.0), rho(layers, 0.0), count(layers, 0.0);
  double speed = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    speed += p.velocity[i].norm() / static_cast<double>(n);
    const int k = layer_of[i];
    if (k < 0) continue;
    height[k] += p.position[i].z(), rho[k] += p.density[i], count[k] += 1.0;
  }
  for (int k = 0; k < layers; ++k) height[k] /= count[k], rho[k] /= count[k];
  // Least squares of rho against z over layers 2-6 (index 1-5), read at the first layer.
  double sz = 0, sr = 0, szz = 0, szr = 0, m = 0;
  for (int k = 1; k <= 5 && k < layers; ++k) {
    sz += height[k], sr += rho[k], szz += height[k] * height[k], szr += height[k] * rho[k];
    m += 1.0;
  }
  const double slope = (szr - sz * sr / m) / (szz - sz * sz / m);
  const double hydrostatic = sr / m + slope * (height[0] - sz / m);
  // The share of the centre's weight the floor's pressure term carries (the rest: the contacts,
  // which hold the layer at dx/2 by taking its velocity into the floor).
  const droplet::FluidParams& fluid = scene.model.fluid;
  const droplet::CubicSplineKernel kernel(fluid.smoothing_ratio * dx);
  const droplet::WallBoundary floor(kernel, dx, fluid.wall_density);
  const double factor = fluid.wall_pressure == droplet::WallPressure::consistent ? 1.0 : 2.0;
  double push = 0.0, weight = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (layer_of[i] < 0) continue;  // the centre's columns, away from the side walls
    weight += p.mass[i] * 9.81;
    if (p.wall_surface(i) != 0 || !(p.wall_distance(i) < kernel.support())) continue;
    push += p.mass[i] * factor * p.pressure[i] / (p.density[i] * p.density[i]) *
            fluid.rest_density * floor.density_gradient(p.wall_distance(i)) * p.wall_normal(i).z();
  }
  std::printf("%g %zu %.6g %.4g %.4f", dx, n, sim.time(), speed, push / weight);
  for (int k = 0; k < 4; ++k) std::printf(" %.6g", height[k]);
  for (int k = 0; k < 4; ++k) std::printf(" %.7g", rho[k]);
  std::printf(" %.7g\n", hydrostatic);
  return 0;
}
