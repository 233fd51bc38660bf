// Heat in physical units (HeatForm::physical, docs/model.md, section 5c): each particle holds
// the energy m_i c_p T_i (J; c_p of water), and over a step of physical time dt it gains
//
//   from the air     Q_air,i dt        conduction through the still air (the vapour grid's
//                                      operator with the temperature, Particles::air_heat), or
//                                      h A_i (T_air - T_i) dt with a given coefficient h
//   from the solid   G_s A_s,i (T_s - T_i) dt   G_s the surface's conductance (W/(m^2 K)),
//                                      taken implicitly (exactly exponential: no overshoot)
//   by conduction    sum_j 2 k V_i V_j (T_j - T_i) (-W'(r_ij) r_ij) / (r_ij^2 + eta^2) dt
//                                      (Cleary & Monaghan 1999, J. Comput. Phys. 148:227, equal
//                                      conductivities; pairwise, so it only moves heat), in as
//                                      many explicit substeps as its stability needs
//   as latent heat   -L(T_i) dm_i       for the mass dm_i it loses to evaporation
//
// The areas come from the geometry, not from a count of neighbours, so a temperature does not
// depend on the spacing at fixed physics: A_i = V_i |grad C_i| / S_C (the colour gradient,
// with the wall's share counted as liquid so the footprint is not surface) and
// A_s,i = V_i G(d_i) / S_G (the wall's density gradient, §2), each normalised so that a flat
// lattice's particles add up to exactly its area (S_C and S_G, sums over one column).
#pragma once

#include <span>
#include <vector>

#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"
#include "engine/sph.h"

namespace droplet {

// Sums over one call, J.
struct PhysicalHeatFlow {
  double from_air = 0.0;
  double from_solid = 0.0;
  double latent = 0.0;       // taken out (positive while evaporating)
  int conduction_steps = 0;  // substeps the conduction took
};

class PhysicalHeat {
 public:
  PhysicalHeat(const SphConstants& k, double particle_spacing, double rest_density);

  // m^2: the footprint particle i stands for on its nearest surface (0 beyond the support).
  double contact_area(const SphConstants& k, const Particles& p, std::size_t i) const;
  // m^2 per particle: its share of the liquid-air surface from the colour gradient.
  void surface_areas(const SphConstants& k, const NeighbourLists& nl, const Particles& p,
                     std::vector<double>& area) const;

  // One step of physical time `physical_dt` (s). `loss` (kg per particle) is the mass each is
  // about to lose to evaporation (engine/evaporation.h); its latent heat is taken here and the
  // temperature is that of what remains. `air_heat_coefficient` W/(m^2 K): 0 = Particles::
  // air_heat (the grid's conduction). Reads mass, position, density, wall_*, air_heat; writes
  // temperature.
  PhysicalHeatFlow apply(const Model& model, const SphConstants& k, std::span<const double> loss,
                         double physical_dt, const NeighbourLists& nl, Particles& p,
                         std::vector<double>& scratch) const;

  double surface_normalisation() const { return surface_sum_; }  // S_C
  double contact_normalisation() const { return contact_sum_; }  // S_G

 private:
  double rest_density_;
  double surface_sum_ = 0.0;
  double contact_sum_ = 0.0;
};

}  // namespace droplet
