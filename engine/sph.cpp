#include "engine/sph.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "engine/pair_lanes.h"
#include "engine/parallel.h"

namespace droplet {

namespace {

constexpr double kPairwiseStiffness = 5.0;

// The sound speed a drop of this size needs for density errors of about 1%: ten times the
// fastest free-fall speed over its size, and a Tait pressure able to carry the surface pressure
// Abe's force builds, c / (N dx^2) with N about 40 at the surface (docs/model.md).
double automatic_sound_speed(const Model& model, double largest_drop_size) {
  const double g = model.fluid.gravity.norm();
  const double dx = model.fluid.particle_spacing;
  const double rho0 = model.fluid.rest_density;
  const double gravity_speed = 10.0 * std::sqrt(2.0 * g * std::max(largest_drop_size, dx));
  double c = std::abs(model.tension.c);
  for (const SurfaceMaterial& m : model.surfaces) c = std::max(c, m.tension_c);  // < 0: unset
  double tension_pressure = c / (40.0 * dx * dx);
  // The physical form's pressure at the particle scale, gamma / dx: the curvature read from
  // the particles has noise of order 1 / dx, and the fluid must stay stiff against it (a free
  // drop at R = 13 dx shed particles with the drop's own Laplace pressure 2 gamma / R here).
  if (model.tension.form == TensionForm::physical) {
    tension_pressure = model.tension.surface_tension / dx;
  }
  // The balanced pairs hold stresses of several gamma / dx inside the liquid (their attractive
  // and repulsive parts cancel only in sum, in the lattice's virial); stiff=1 vs 5 measured in
  // docs/validation.md.
  if (uses_pairwise_physical(model)) tension_pressure *= kPairwiseStiffness;
  const double tension_speed = std::sqrt(100.0 * tension_pressure / rho0);
  return std::max({gravity_speed, tension_speed, 1e-3});
}

}  // namespace

int lattice_neighbour_count(double smoothing_ratio) {
  const double reach = 2.0 * smoothing_ratio;  // support in units of dx
  const int m = static_cast<int>(std::ceil(reach));
  int count = 0;
  for (int z = -m; z <= m; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x)
        if ((x || y || z) && x * x + y * y + z * z < reach * reach) ++count;
  return count;
}

double lattice_particle_mass(const FluidParams& fluid) {
  return fluid.rest_density * std::pow(fluid.particle_spacing, 3);
}

SphConstants::SphConstants(const Model& model, double largest_drop_size)
    : kernel(model.fluid.smoothing_ratio * model.fluid.particle_spacing),
      wall(kernel, model.fluid.particle_spacing, model.fluid.wall_density),
      particle_mass(lattice_particle_mass(model.fluid)),
      sound_speed(model.fluid.sound_speed > 0 ? model.fluid.sound_speed
                                              : automatic_sound_speed(model, largest_drop_size)),
      tait_stiffness(model.fluid.rest_density * sound_speed * sound_speed / model.fluid.tait_gamma),
      neighbour_threshold(model.tension.neighbour_threshold > 0
                              ? model.tension.neighbour_threshold
                              : static_cast<int>(std::lround(
                                    0.75 * lattice_neighbour_count(model.fluid.smoothing_ratio)))),
      contact_distance(model.fluid.particle_spacing),
      contact_radius(0.5 * model.fluid.particle_spacing) {}

namespace {

// (rho / rho0)^gamma; the default gamma = 7 by three multiplications instead of std::pow.
double tait_ratio(double ratio, double gamma) {
  if (gamma == 7.0) {
    const double r2 = ratio * ratio;
    return r2 * r2 * r2 * ratio;
  }
  return std::pow(ratio, gamma);
}

// The density and force passes: their pair loops are written once (engine/sph_pairs.inl)
// and built twice, for baseline x86-64 and for AVX2, chosen at run time (pair_code()). Both
// give the same bits (engine/pair_lanes.h).

// mass / particle_mass of each particle into `scale`: exactly 1 for a particle of the seeded
// mass (x / x is 1 in IEEE arithmetic), so 1 * w leaves every pair term's bits as they were.
// Returns whether any differs from 1; while none does, the passes skip the multiplications
// (the same bits; with the weights always on, bench_engine density and forces at 100k took
// 9-10 % more CPU time, 1 thread).
// Whether some particle's mass / particle_mass differs from 1, as fill_mass_scale finds it:
// while none does, no array of the weights is kept (8 bytes a particle).
bool masses_differ(const SphConstants& k, const Particles& p) {
  const auto n = static_cast<std::int64_t>(p.size());
  const double m0 = k.particle_mass;
  bool unequal = false;  // an or: the same whatever the thread count
#pragma omp parallel for schedule(static) reduction(|| : unequal) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii)
    unequal = unequal || p.mass[static_cast<std::size_t>(ii)] / m0 != 1.0;
  return unequal;
}

bool fill_mass_scale(const SphConstants& k, const Particles& p, double* scale) {
  const auto n = static_cast<std::int64_t>(p.size());
  const double m0 = k.particle_mass;
  bool unequal = false;  // an or: the same whatever the thread count
#pragma omp parallel for schedule(static) reduction(|| : unequal) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    scale[i] = p.mass[i] / m0;
    unequal = unequal || scale[i] != 1.0;
  }
  return unequal;
}

struct DensityPass {
  const Model& model;
  const SphConstants& k;
  const NeighbourLists& nl;
  Particles& p;
  const double* mass_scale;  // mass / particle_mass of each particle; null: all 1
  double rho0 = model.fluid.rest_density;
  double inv_rho0 = 1.0 / rho0;
  double gamma = model.fluid.tait_gamma;
  double w0 = k.kernel.value(0.0);
  const double* position = packed_xyz(p.position);  // x, y, z of each particle in turn
  // The squared distance that pads a group of pairs to whole lanes: r = 4h, where the kernel
  // is 0.
  double pad_r2 = 4.0 * k.kernel.support() * k.kernel.support();
  bool equation_of_state = true;
  bool continuity = density_by_continuity(model);

  // Density, pressure, N_i and the wall share of i from its kernel sum over its neighbours
  // (each term weighted by m_j / particle_mass).
  [[gnu::always_inline]] inline void finish(std::size_t i, double w_sum,
                                            std::size_t neighbours) const {
    // 1 * w0 is w0: the same bits without the weights.
    double rho =
        continuity ? p.fluid_density[i]
                   : k.particle_mass * ((mass_scale != nullptr ? mass_scale[i] * w0 : w0) + w_sum);
    // A particle without a slot in NearSurface has the fresh WallRecord: no surface near, and
    // 0 wall neighbours already.
    NearSurfaceEntry* const entry = p.near_surface.entry(i);
    if (entry != nullptr) {
      const double d = entry->wall.distance;
      const bool near_wall = entry->wall.surface >= 0 && d < k.kernel.support();
      // A carried density takes what the kernel lacks for liquid moving with the particle, the
      // wall's side as much as the air's: adding the wall's share would compress every particle
      // that reaches the wall by it (a drop so seeded left the plate, docs/validation.md).
      if (near_wall && !continuity) rho += rho0 * k.wall.density_fraction(d);
      entry->wall.neighbours = near_wall ? k.wall.neighbour_share(d) : 0.0;
    }
    p.density[i] = rho;
    p.neighbour_count[i] = static_cast<int>(neighbours);
    // Summed density: clamped at zero, since the sum reads low at a free surface (a negative
    // pressure there would be a tension of the kernel's, not the liquid's); cohesion comes from
    // the tension force. Carried density: a free surface keeps rho0, and the liquid holds
    // itself together under tension.
    if (equation_of_state) {
      const double tait = k.tait_stiffness * (tait_ratio(rho * inv_rho0, gamma) - 1.0);
      p.pressure[i] = continuity ? tait : std::max(0.0, tait);
    }
  }
};

struct ForcePass {
  const Model& model;
  const SphConstants& k;
  const NeighbourLists& nl;
  std::span<const Vec3> net_tension;
  Particles& p;
  const double* pressure_term;  // p / rho^2 of each particle
  const double* inv_density;    // 1 / rho
  const double* mass_scale;     // mass / particle_mass; null (not read) when all are 1
  Vec3 gravity;
  double m = k.particle_mass;
  double h = k.kernel.h();
  double eta2 = kLaminarEtaSquared * h * h;
  // Monaghan's term -alpha c0 mu / rho_mean with mu = h v.x / (r^2 + eta^2), rho_mean the
  // pair's mean density: -2 alpha c0 h min(v.x, 0) / ((r^2 + eta^2) (rho_i + rho_j)).
  double viscosity_scale = -2.0 * model.fluid.viscosity_alpha * k.sound_speed * h;
  double nu = model.fluid.kinematic_viscosity;
  double rho0 = model.fluid.rest_density;
  double wall_pressure_factor = model.fluid.wall_pressure == WallPressure::consistent ? 1.0 : 2.0;
  bool wall_viscous = model.fluid.wall_slip != WallSlip::free;
  double slip_length =
      model.fluid.wall_slip == WallSlip::navier ? model.fluid.wall_slip_length : 0.0;
  const double* position = packed_xyz(p.position);  // x, y, z of each particle in turn
  const double* velocity = packed_xyz(p.velocity);

  // Morris's pair term with the wall continuum (docs/model.md, section 2): the continuum at
  // rho0 behind the wall, its velocity extrapolated from v_i so that the liquid's is b du/dn at
  // the wall, tangential only (the wall's normal viscous stress is that of an impermeable wall,
  // 2 mu du_n/dn, about zero; the pressure and the contacts hold the normal motion). d is taken
  // at least dx/2, where the contacts keep the particles, so that no slip's 1/d stays finite.
  Vec3 wall_viscous_acceleration(std::size_t i, double d) const {
    const Vec3& n = p.wall_normal(i);
    const Vec3& v = p.velocity[i];
    const Vec3 tangential = v - v.dot(n) * n;
    const double weight = k.wall.viscous_coefficient(std::max(d, k.contact_radius), slip_length);
    return -(nu * (1.0 + rho0 * inv_density[i]) * weight) * tangential;
  }

  // The acceleration of i from its two pair sums, the wall, gravity and the tension.
  [[gnu::always_inline]] inline void finish(std::size_t i, const Vec3& pressure_sum,
                                            const Vec3& laminar_sum) const {
    const double pi_term = pressure_term[i];
    Vec3 a = gravity - m * pressure_sum + (m * nu) * laminar_sum;
    const WallRecord& wall = p.near_surface.wall(i);
    const double d = wall.distance;
    if (wall.surface >= 0 && d < k.kernel.support()) {
      a += wall_pressure_factor * pi_term * rho0 * k.wall.density_gradient(d) * wall.normal;
      if (wall_viscous) a += wall_viscous_acceleration(i, d);
    }
    if (p.tension[i].squaredNorm() > 0.0)
      a += (p.tension[i] - net_tension[p.drop_label[i]]) / p.mass[i];
    p.acceleration[i] = a;
  }
};

namespace baseline {
using Lanes = Lanes2;
#include "engine/sph_pairs.inl"
}  // namespace baseline

DROPLET_AVX2_BEGIN
namespace avx2 {
using Lanes = Lanes4;
#include "engine/sph_pairs.inl"
}  // namespace avx2
DROPLET_AVX2_END

}  // namespace

PairCode pair_code() {
  static const PairCode code = [] {
    const char* baseline = std::getenv("DROPLET_BASELINE_X86");
    if (baseline != nullptr && *baseline != '\0' && std::string(baseline) != "0")
      return PairCode::baseline;
    return __builtin_cpu_supports("avx2") ? PairCode::avx2 : PairCode::baseline;
  }();
  return code;
}

void compute_density(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                     Particles& p, std::vector<double>& scratch, PairCode code,
                     bool equation_of_state) {
  // The weights only when some differ (density<false> reads none).
  const bool scaled = masses_differ(k, p);
  if (scaled) fill_mass_scale(k, p, fresh_scratch(scratch, p.size()));
  DensityPass pass{model, k, nl, p, scaled ? scratch.data() : nullptr};
  pass.equation_of_state = equation_of_state;
  const auto one = code == PairCode::avx2
                       ? (scaled ? avx2::density<true> : avx2::density<false>)
                       : (scaled ? baseline::density<true> : baseline::density<false>);
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) one(pass, static_cast<std::size_t>(ii));
}

void advance_continuity_density(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                                double dt, Particles& p, std::vector<double>& scratch) {
  const auto n = static_cast<std::int64_t>(p.size());
  double* const rate = fresh_scratch(scratch, p.size());
  const double support = k.kernel.support();
  const double diffusion = model.fluid.density_diffusion * k.kernel.h() * k.sound_speed;
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3 xi = p.position[i];
    const Vec3 vi = p.velocity[i];
    const double rho_i = p.fluid_density[i];
    double sum = 0.0;
    for (std::uint32_t j : nl.of(i)) {
      const Vec3 d = xi - p.position[j];
      const double r = d.norm();
      if (r <= 0.0 || r >= support) continue;
      const double slope = k.kernel.derivative(r) / r;  // grad W = slope d; slope < 0
      const double mj = p.mass[j];
      sum += mj * slope * (vi - p.velocity[j]).dot(d);
      sum -= diffusion * 2.0 * (p.fluid_density[j] - rho_i) * slope * mj / p.fluid_density[j];
    }
    rate[i] = sum;
  }
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    p.fluid_density[i] += dt * rate[i];
  }
}

void compute_fluid_forces(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                          std::span<const Vec3> net_tension, Particles& p, double gravity_scale,
                          std::vector<double>& scratch, PairCode code, bool with_pressure) {
  const auto n = static_cast<std::int64_t>(p.size());
  // Per particle once, rather than per pair: p / rho^2 and 1 / rho (the pair loop is bound by
  // divisions; docs/performance.md).
  // The weights only when some differ (forces<false> reads none).
  const bool scaled = masses_differ(k, p);
  double* const pressure_term = fresh_scratch(scratch, (scaled ? 3 : 2) * p.size());
  double* const inv_density = pressure_term + p.size();
  double* const mass_scale = scaled ? pressure_term + 2 * p.size() : nullptr;
  if (scaled) fill_mass_scale(k, p, mass_scale);
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    inv_density[i] = 1.0 / p.density[i];
    pressure_term[i] = with_pressure ? p.pressure[i] * inv_density[i] * inv_density[i] : 0.0;
  }
  const ForcePass pass{model,       k,          nl,
                       net_tension, p,          pressure_term,
                       inv_density, mass_scale, gravity_scale * model.fluid.gravity};
  const auto one = code == PairCode::avx2
                       ? (scaled ? avx2::forces<true> : avx2::forces<false>)
                       : (scaled ? baseline::forces<true> : baseline::forces<false>);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) one(pass, static_cast<std::size_t>(ii));
}

}  // namespace droplet
