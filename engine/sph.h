// Weakly compressible SPH after Monaghan (1992): density by summation, Tait equation of state,
// symmetric pressure gradient, Monaghan artificial viscosity plus Morris laminar viscosity.
#pragma once

#include <span>
#include <vector>

#include "engine/kernel.h"
#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"
#include "engine/wall_boundary.h"

namespace droplet {

// kg, rho_0 dx^3: the mass of a particle seeded on the lattice.
double lattice_particle_mass(const FluidParams& fluid);

// Quantities derived once from the Model (and the drops it starts with).
struct SphConstants {
  CubicSplineKernel kernel;
  WallBoundary wall;
  // kg, rho_0 dx^3, what a seeded particle weighs (Particles::mass; it may shrink from there).
  // The passes sum mass / particle_mass per pair, exactly 1 while a particle has its seeded
  // mass, so they give the bits of a single mass then.
  double particle_mass;
  double sound_speed;       // m/s, c_0
  double tait_stiffness;    // Pa, B = rho_0 c_0^2 / gamma
  int neighbour_threshold;  // the paper's N, resolved
  double contact_distance;  // m, a particle closer than this to a surface touches it (dx)
  double contact_radius;    // m, particles are kept at least this far from a surface (dx/2)

  SphConstants(const Model& model, double largest_drop_size);
};

// Neighbours of a full, unperturbed lattice within the kernel support (self excluded).
int lattice_neighbour_count(double smoothing_ratio);

// Which instructions the density and force passes run on: AVX2 where the CPU has it, else
// baseline x86-64; DROPLET_BASELINE_X86=1 in the environment forces the baseline. Both give
// the same bits (engine/pair_lanes.h), which `SphPasses.Avx2AndBaselineGiveTheSameBits` checks.
enum class PairCode { baseline, avx2 };
PairCode pair_code();

// Reads position, mass, wall_distance. Writes density, pressure (the Tait equation, unless
// `equation_of_state` is false: DFSPH solves for it), neighbour_count, wall_neighbours.
// `scratch` holds per-particle mass / particle_mass when some mass differs (kept by the caller).
void compute_density(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                     Particles& p, std::vector<double>& scratch, PairCode code = pair_code(),
                     bool equation_of_state = true);

// FluidParams::density_form continuity: advances each particle's fluid_density over dt by the
// continuity equation, d rho_i/dt = sum_j m_j (v_i - v_j) . grad W_ij, with Molteni &
// Colagrossi's density diffusion (delta h c0 sum_j 2 (rho_j - rho_i) (-W'_ij / r_ij) V_j),
// at the present positions and velocities. The wall's share is not carried: compute_density
// adds it to fluid_density from the present wall distance.
void advance_continuity_density(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                                double dt, Particles& p, std::vector<double>& scratch);

// Reads position, velocity, mass, density, pressure, wall_*, tension. Writes acceleration:
// gravity + pressure + viscosity + wall pressure (+ wall viscosity, FluidParams::wall_slip)
// + (tension - net_tension[drop]) / m_i.
// `gravity_scale` multiplies model.fluid.gravity (FluidParams::gravity_ramp_time).
// `scratch` holds per-particle p / rho^2, 1 / rho and, when some mass differs, mass /
// particle_mass (kept by the caller from step to step).
// With `with_pressure` false the pressure and wall terms are left out (DFSPH applies them).
void compute_fluid_forces(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                          std::span<const Vec3> net_tension, Particles& p, double gravity_scale,
                          std::vector<double>& scratch, PairCode code = pair_code(),
                          bool with_pressure = true);

}  // namespace droplet
