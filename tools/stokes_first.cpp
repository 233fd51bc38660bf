#include "tools/stokes_first.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "engine/wall_boundary.h"
#include "scenes/scene.h"
#include "setup/setup.h"

namespace droplet::stokes {

namespace {
const double kSqrtPi = std::sqrt(std::numbers::pi);
}  // namespace

double scaled_erfc(double x) {
  if (x < 26.0) return std::exp(x * x) * std::erfc(x);
  // 1 / (x sqrt(pi)) sum_n (-1)^n (2n - 1)!! / (2x^2)^n to n = 6: the next term is 2e-17.
  const double u = 1.0 / (2.0 * x * x);
  double sum = 1.0, term = 1.0;
  for (int n = 1; n <= 6; ++n) {
    term *= -(2 * n - 1) * u;
    sum += term;
  }
  return sum / (x * kSqrtPi);
}

double velocity(double z, double time, double speed, double nu, double slip_length) {
  const double diffusion = std::sqrt(nu * time);
  const double eta = z / (2.0 * diffusion);
  if (slip_length <= 0.0) return speed * std::erf(eta);
  // exp(h z + h^2 nu t) erfc(eta + x) with h = 1 / b, x = h sqrt(nu t): h z = 2 eta x, so the
  // exponent is (eta + x)^2 - eta^2.
  const double x = diffusion / slip_length;
  return speed * (std::erf(eta) + std::exp(-eta * eta) * scaled_erfc(eta + x));
}

double wall_stress(double time, double speed, double rho, double nu, double slip_length) {
  const double diffusion = std::sqrt(nu * time);
  if (slip_length <= 0.0) return rho * nu * speed / (kSqrtPi * diffusion);
  const double x = diffusion / slip_length;
  return rho * nu * speed * x * scaled_erfc(x) / diffusion;
}

double momentum_loss(double time, double speed, double rho, double nu, double slip_length) {
  const double diffusion = std::sqrt(nu * time);
  if (slip_length <= 0.0) return 2.0 * rho * speed * diffusion / kSqrtPi;
  const double x = diffusion / slip_length;
  // erfcx(x) - 1 + 2x / sqrt(pi) = x^2 - 4x^3 / (3 sqrt(pi)) + x^4 / 2 - ... loses its digits
  // to cancellation for small x: the series there.
  const double bracket = x < 1e-3 ? x * x * (1.0 - x * (4.0 / (3.0 * kSqrtPi) - 0.5 * x))
                                  : scaled_erfc(x) - 1.0 + 2.0 * x / kSqrtPi;
  return rho * speed * slip_length * bracket;
}

namespace {

std::string exact(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return std::string(text);
}

}  // namespace

SlabResult run(const SlabSpec& spec) {
  const double dx = spec.spacing, rho = 1000.0, nu = spec.kinematic_viscosity;
  const double delta = 2.0 * std::sqrt(nu * spec.end_time);
  // Whole layers: the box holds floor(size / dx) sites a side, a hair over so that none is lost.
  const int columns = static_cast<int>(std::ceil(4.0 * delta / dx));
  const int layers = static_cast<int>(std::ceil(3.0 * delta / dx));
  const double width = columns * dx, thickness = layers * dx;
  const char* slip_names[] = {"free", "no_slip", "navier"};
  const double plate = 4.0 * width;
  const scenes::Scene scene = scenes::parse_scene(
      "name: stokes\nthreads: " + std::to_string(spec.threads) +
          "\ntime: { end: " + exact(spec.end_time) + ", output_interval: " + exact(spec.end_time) +
          " }\ndomain: { min: [" + exact(-plate) + ", " + exact(-plate) + ", " + exact(-thickness) +
          "], max: [" + exact(plate) + ", " + exact(plate) + ", " + exact(3.0 * thickness) +
          "] }\nfluid: { particle_spacing: " + exact(dx) +
          ", gravity: [0, 0, 0], kinematic_viscosity: " + exact(nu) + ", viscosity_alpha: " +
          exact(spec.viscosity_alpha) + ", sound_speed: " + exact(spec.sound_speed) +
          ", wall_slip: " + slip_names[static_cast<int>(spec.slip)] +
          ", wall_slip_length: " + exact(spec.slip_length) + ", wall_density: " +
          (spec.wall_density == WallDensity::layered ? "layered" : "continuum") +
          " }\nair: { temperature: 20 }\n"
          "model: { tension_c: 0, evaporation_temperature: 100 }\n"
          "drops: [ { shape: box, size: [" +
          exact(width * 1.00001) + ", " + exact(width * 1.00001) + ", " +
          exact(thickness * 1.00001) + "], position: [0, 0, " + exact(0.5 * thickness) +
          "], velocity: [" + exact(spec.speed) +
          ", 0, 0], temperature: 20 } ]\n"
          "surfaces: [ { slope_deg: 0, length: " +
          exact(2.0 * plate) + ", width: " + exact(2.0 * plate) + ", temperature: 20 } ]\n",
      "stokes.yaml");
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  Particles& p = sim.particles_for_testing();
  const std::size_t n = p.size();
  // The centre and the layer of each particle, from where it starts.
  std::vector<int> layer_of(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 x = p.position[i];
    if (std::abs(x.x()) < delta && std::abs(x.y()) < delta)
      layer_of[i] = static_cast<int>(std::floor(x.z() / dx));
  }
  const std::vector<double> mass = p.mass;  // nothing evaporates; kept in case
  while (sim.time() < spec.end_time) sim.step();
  if (p.size() != n) throw std::runtime_error("stokes: particles were lost");

  SlabResult r;
  r.particles = n;
  r.time = sim.time();
  r.reference_loss = momentum_loss(r.time, spec.speed, rho, nu, spec.slip_length);
  std::vector<double> height(layers, 0.0), speed(layers, 0.0), count(layers, 0.0);
  double deficit_centre = 0.0, deficit_slab = 0.0, centre_particles = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double lost = mass[i] * (spec.speed - p.velocity[i].x());
    deficit_slab += lost;
    const int k = layer_of[i];
    if (k < 0 || k >= layers) continue;
    deficit_centre += lost, centre_particles += 1.0;
    height[k] += p.position[i].z(), speed[k] += p.velocity[i].x(), count[k] += 1.0;
  }
  // The centre's footprint: its particles' volume over the slab's thickness.
  r.momentum_loss_centre = deficit_centre / (centre_particles * dx * dx * dx / thickness);
  r.momentum_loss_slab = deficit_slab / (width * width);
  double squares = 0.0, counted = 0.0;
  for (int k = 0; k < layers; ++k) {
    if (count[k] == 0.0) continue;
    Layer l;
    l.height = height[k] / count[k];
    l.velocity = speed[k] / count[k];
    l.reference = velocity(l.height, r.time, spec.speed, nu, spec.slip_length);
    r.layers.push_back(l);
    if (l.height < 1.5 * delta) {
      const double e = (l.velocity - l.reference) / spec.speed;
      squares += e * e, counted += 1.0;
      r.profile_max = std::max(r.profile_max, std::abs(e));
    }
  }
  r.profile_rms = std::sqrt(squares / counted);
  const CubicSplineKernel kernel(scene.model.fluid.smoothing_ratio * dx);
  const WallBoundary wall(kernel, dx);
  double share = 0.0, weight = 0.0;  // sum_k w_k d_k / (d_k + b), sum_k w_k / (d_k + b)
  for (const Layer& l : r.layers) {
    const double w =
        2.0 * dx * (l.height * wall.viscous_weight(l.height) + wall.viscous_moment(l.height));
    share += w * l.height / (l.height + spec.slip_length);
    weight += w / (l.height + spec.slip_length);
  }
  r.effective_slip = (1.0 - share) / weight;
  r.estimate_loss = momentum_loss(r.time, spec.speed, rho, nu, r.effective_slip);
  r.lowest_layer =
      r.layers.empty() ? std::numeric_limits<double>::quiet_NaN() : r.layers.front().height;
  return r;
}

}  // namespace droplet::stokes
