#include "engine/time_step.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "engine/parallel.h"

namespace droplet {

namespace {

constexpr double kPi = std::numbers::pi;

// The largest c (N) of the model and of its surfaces (SurfaceMaterial::tension_c, < 0: unset).
double largest_tension_c(const Model& model) {
  double c = std::abs(model.tension.c);
  for (const SurfaceMaterial& m : model.surfaces) c = std::max(c, m.tension_c);
  return c;
}

// Eq. 1 (docs/model.md, section 1, "Time step"): particle centres fill the half-space below a
// flat surface at the continuum density n, scaled so that the bulk counts the full lattice's
// N_lattice neighbours. A particle at depth s (0 <= s <= H = 2h) then counts
//     N(s) = n (4/3 pi H^3 - V_cap(H - s)),   V_cap(t) = pi t^2 (3H - t) / 3,
// and feels F(N) = ramp(N) c / N into the liquid. A surface of radius R bends away from the
// tangent plane by r^2 / (2R), which takes n pi (H^2 - s^2)^2 / (4R) more neighbours from the
// particle at depth s; its pull grows by |dF/dN| times that. Summed over the depth (per unit
// area), that is the pressure the curvature adds inside, 2 gamma / R, so
//     gamma = (1/2) int_0^H n |dF/dN|(N(s)) pi (H^2 - s^2)^2 / 4 ds
// plus, with the hard switch at N (ramp 0), the layer the switch moves by, n (c / N) times the
// lost count at the switch's depth s* over dN/ds = n pi (H^2 - s*^2).
double abe_surface_tension(double c, double support, int lattice_count, int threshold,
                           double ramp) {
  if (c <= 0.0 || threshold <= 0) return 0.0;
  const double H = support;
  const double ball = 4.0 / 3.0 * kPi * H * H * H;
  const double n = lattice_count / ball;
  auto count = [&](double s) {
    const double t = H - s;
    return n * (ball - kPi * t * t * (3.0 * H - t) / 3.0);
  };
  auto lost_per_curvature = [&](double s) {  // extra neighbours lost, times R
    const double a2 = H * H - s * s;
    return n * kPi * a2 * a2 / 4.0;
  };
  const double N = threshold;
  auto slope = [&](double neighbours) {  // |dF/dN| of F = ramp(N) c / N, without the switch
    if (neighbours >= N) return 0.0;
    if (ramp > 0.0 && neighbours > N - ramp) return c * N / (ramp * neighbours * neighbours);
    return c / (neighbours * neighbours);
  };
  constexpr int kPoints = 4096;  // midpoint rule over the depth
  const double ds = H / kPoints;
  double pressure_per_curvature = 0.0;  // Delta p times R
  for (int q = 0; q < kPoints; ++q) {
    const double s = (q + 0.5) * ds;
    pressure_per_curvature += n * slope(count(s)) * lost_per_curvature(s) * ds;
  }
  // The hard switch: F falls from c / N to 0 where N(s*) = N, inside the support.
  if (ramp <= 0.0 && count(0.0) < N && N < count(H)) {
    double lo = 0.0, hi = H;  // N(s) grows with s
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (count(mid) < N ? lo : hi) = mid;
    }
    const double s = 0.5 * (lo + hi);
    pressure_per_curvature += n * (c / N) * lost_per_curvature(s) / (n * kPi * (H * H - s * s));
  }
  return 0.5 * pressure_per_curvature;
}

// The pairwise cohesion (engine/cohesion.h): a pair potential with u'(r) = 2 kappa s(r / H)
// (attractive where s > 0). Kirkwood & Buff (1949) for a sharp planar surface of a fluid of
// number density n = 1 / dx^3: gamma = (pi / 8) n^2 int_0^H r^4 u'(r) dr.
double cohesion_surface_tension(double c, double spacing, double support,
                                const PairCohesion& cohesion) {
  if (c <= 0.0) return 0.0;
  const double n = 1.0 / (spacing * spacing * spacing);
  const double kappa = cohesion.kappa_per_c() * c;
  constexpr int kPoints = 4096;
  const double dr = support / kPoints;
  double moment = 0.0;
  for (int q = 0; q < kPoints; ++q) {
    const double r = (q + 0.5) * dr;
    moment += r * r * r * r * 2.0 * kappa * cohesion.profile(r) * dr;
  }
  return std::max(0.0, kPi / 8.0 * n * n * moment);
}

}  // namespace

const char* time_step_limit_name(TimeStepLimit limit) {
  switch (limit) {
    case TimeStepLimit::sound:
      return "sound";
    case TimeStepLimit::flow:
      return "flow";
    case TimeStepLimit::force:
      return "force";
    case TimeStepLimit::viscous:
      return "viscous";
    case TimeStepLimit::capillary:
      return "capillary";
    case TimeStepLimit::maximum:
      return "maximum";
  }
  return "?";
}

double equivalent_surface_tension(const Model& model, const SphConstants& k,
                                  const PairCohesion& cohesion) {
  const double c = largest_tension_c(model);
  switch (model.tension.form) {
    case TensionForm::paper:
      return abe_surface_tension(c, k.kernel.support(),
                                 lattice_neighbour_count(model.fluid.smoothing_ratio),
                                 k.neighbour_threshold, model.tension.threshold_ramp);
    case TensionForm::conservative:
      return cohesion_surface_tension(c, model.fluid.particle_spacing, k.kernel.support(),
                                      cohesion);
    case TensionForm::physical:
      return model.tension.surface_tension;
  }
  return 0.0;
}

double capillary_time_step(const Model& model, double surface_tension) {
  if (!(surface_tension > 0.0)) return std::numeric_limits<double>::infinity();
  const double dx = model.fluid.particle_spacing;
  return std::sqrt(model.fluid.rest_density * dx * dx * dx / (2.0 * kPi * surface_tension));
}

TimeStepChoice stable_time_step(const Model& model, const SphConstants& k, const Particles& p,
                                double capillary_dt) {
  double v_max = 0.0, a_max = 0.0;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for reduction(max             \
                                   : v_max, a_max) \
    schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t i = 0; i < n; ++i) {
    v_max = std::max(v_max, p.velocity[static_cast<std::size_t>(i)].norm());
    a_max = std::max(a_max, p.acceleration[static_cast<std::size_t>(i)].norm());
  }
  const FluidParams& f = model.fluid;
  const double h = k.kernel.h();
  // The first of the smallest wins, in this order (ties keep the earlier name).
  const double inf = std::numeric_limits<double>::infinity();
  // WCSPH: sound crosses h in 1 / cfl steps; DFSPH has no sound speed, the flow itself does.
  TimeStepChoice choice =
      f.solver == PressureSolver::dfsph
          ? TimeStepChoice{v_max > 0.0 ? f.cfl * h / v_max : inf, TimeStepLimit::flow}
          : TimeStepChoice{f.cfl * h / (k.sound_speed + v_max), TimeStepLimit::sound};
  auto limit = [&](double dt, TimeStepLimit which) {
    if (dt < choice.dt) choice = {dt, which};
  };
  if (a_max > 0.0) limit(0.25 * std::sqrt(h / a_max), TimeStepLimit::force);
  // Monaghan's artificial viscosity acts as nu_art = alpha c0 h / 10 in 3D (Monaghan 1992).
  const double nu = f.kinematic_viscosity + f.viscosity_alpha * k.sound_speed * h / 10.0;
  if (nu > 0.0) limit(0.125 * h * h / nu, TimeStepLimit::viscous);
  limit(capillary_dt, TimeStepLimit::capillary);
  limit(f.max_time_step, TimeStepLimit::maximum);
  return choice;
}

}  // namespace droplet
