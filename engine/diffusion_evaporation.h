// Evaporation by vapour diffusion in the step (EvaporationForm::diffusion, docs/model.md,
// section 5b): the vapour grid around the liquid (engine/vapour_field.h), solved again every
// EvaporationParams::vapour_refresh_steps steps, gives each surface particle its flux
// (Particles::vapour_flux, kg/s) and, with the physical heat and no fixed coefficient, the heat
// the still air conducts to it (Particles::air_heat, W); every step then takes S dt of mass
// (engine/evaporation.h) and, with the physical heat, of heat (engine/physical_heat.h).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "collision/contact.h"
#include "engine/evaporation.h"
#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"
#include "engine/physical_heat.h"
#include "engine/sph.h"
#include "engine/state_io.h"
#include "engine/vapour_field.h"

namespace droplet {

// What the last solve of the vapour field found.
struct VapourSolveInfo {
  double total_flux = 0.0;     // kg/s, physical: the whole liquid's evaporation rate
  double air_heat = 0.0;       // W into the liquid from the still air (0 without that solve)
  int iterations = 0;          // of the vapour solve's CG
  std::size_t air_cells = 0;   // unknowns of the grid
  std::size_t interfaces = 0;  // liquid-air links
  long solves = 0;             // so far
  long grid_builds = 0;        // so far (the liquid left the grid's core)
};

class DiffusionEvaporation {
 public:
  // CG's relative residual (in the preconditioner's norm, VapourGrid::solve) in the step. The
  // field is solved again when the liquid has changed by vapour_refresh_change (1 %), so the
  // rate carries errors of that order between solves; a solve's error a tenth of it, 1e-3 of
  // the total, adds nothing one can see. On the 1 uL scene to t = 0.2 s (every 8th of the
  // warm-started solves, 31, 26-90k unknowns, against solves to 1e-11): at 3e-5 the total flux
  // is within 5.6e-4, each link's within 1.1 % of the mean link flux, in 22 iterations on
  // average; at 1e-5 within 2.4e-4 (29.5), at 1e-6 within 2e-5 (44).
  static constexpr double kSolveTolerance = 3e-5;

  DiffusionEvaporation(const Model& model, const SphConstants& k);

  // Whether the vapour field is to be solved before this step's exchange: never solved yet;
  // the liquid's mass or its surface concentration (at the mass-weighted mean temperature, or
  // at the hottest or the coldest particle's) changed by more than
  // EvaporationParams::vapour_refresh_change since the last solve, or its bounding box moved by
  // more than half a grid cell and more than vapour_refresh_change of its extent; or
  // EvaporationParams::vapour_refresh_steps steps since it.
  bool solve_due(const Model& model, const Particles& p) const;
  // Solves the vapour field (and the still air's heat) for the particles as they are now:
  // writes vapour_flux and air_heat; lays the grid out again when the liquid left its core.
  void solve(const Model& model, const SphConstants& k, const collision::ContactBackend* solids,
             Particles& p);

  // One flow step of dt (s): mass and (HeatForm::physical) heat over the physical time S dt,
  // with the fluxes of the last solve. Removes particles that have fallen below the removal
  // mass (their mass passed on); returns what moved.
  struct Step {
    MassExchange mass;
    PhysicalHeatFlow heat;
  };
  Step advance(const Model& model, const SphConstants& k, double dt, const NeighbourLists& nl,
               Particles& p, std::vector<std::uint8_t>& flags, std::vector<double>& scratch);

  // The grid's layout, its warm starts and the step count since the last solve, for a
  // checkpoint (Simulation::save_state): restored, the next solves give the same bits.
  void save_state(StateWriter& out) const;
  void restore_state(StateReader& in, const collision::ContactBackend* solids);

  const VapourSolveInfo& last_solve() const { return info_; }
  const VapourGrid* grid() const { return grid_ ? &*grid_ : nullptr; }
  double removal_mass() const { return removal_mass_; }  // kg

 private:
  // The members save_state and restore_state keep, written once for both (engine/state_io.h).
  template <typename Io, typename Self>
  static void state_fields(Io& io, Self& self);

  void build_grid(const Model& model, const SphConstants& k,
                  const collision::ContactBackend* solids, const Particles& p);

  // What the grid was built from (build_grid), so that a checkpoint can build it again.
  struct GridBuild {
    Vec3 core_lo = Vec3::Zero(), core_hi = Vec3::Zero();
    VapourGridLayout layout;
    bool has_plane = false;
    GridPlane plane;
    double reach = 0.0;          // m: the fine cells within this of a particle...
    std::vector<double> points;  // ... at these positions (x, y, z), the particles' then
  };

  PhysicalHeat heat_;
  GridBuild built_;
  double removal_mass_;
  std::optional<VapourGrid> grid_;
  std::vector<double> vapour_field_;  // c - c_inf per cell, kg/m^3: the warm start
  std::vector<double> heat_field_;    // T - T_air per cell, K
  // The solutions before the last ones (extrapolate): empty before the second solve.
  std::vector<double> vapour_previous_, heat_previous_;
  static void extrapolate(std::vector<double>& field, std::vector<double>& previous);
  std::vector<double> surface_value_;
  std::vector<double> loss_;
  long steps_since_solve_ = 0;
  // The liquid as the last solve saw it: what solve_due compares with.
  struct Liquid {
    double mass = 0.0;        // kg
    double difference = 0.0;  // kg/m^3: c_sat(mass-weighted mean T) - c_inf
    double coldest = 0.0;     // degC, the least and the largest particle temperature
    double hottest = 0.0;
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  };
  Liquid liquid(const Model& model, const Particles& p) const;
  Liquid at_solve_;
  VapourSolveInfo info_;
};

}  // namespace droplet
