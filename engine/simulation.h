// One simulation: a const Model, the solid surfaces, and the particle state it advances.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "collision/contact.h"
#include "engine/cohesion.h"
#include "engine/dfsph.h"
#include "engine/diffusion_evaporation.h"
#include "engine/hirayama_heat.h"
#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"
#include "engine/physical_tension.h"
#include "engine/sato_drag.h"
#include "engine/sph.h"
#include "engine/state_io.h"
#include "engine/time_step.h"

namespace droplet {

// Wall-clock seconds spent in each stage of step(), summed over all steps.
struct StageProfile {
  double contact = 0, neighbours = 0, density = 0, tension = 0, forces = 0, heat = 0,
         evaporation = 0, integrate = 0;
  double pressure = 0;   // the DFSPH solves (fluid.solver: dfsph; WCSPH's pressure is in density)
  double vapour = 0;     // solving the vapour field (EvaporationForm::diffusion)
  double drag = 0;       // Sato's drag and the contact-line friction, apart from integrate
  double time_step = 0;  // the time step's limits (stable_time_step)
  double checks = 0;     // particles outside the domain removed, the state checked

  // The one list of the stages, in the order run and bench print them.
  struct Stage {
    const char* name;
    double StageProfile::*seconds;
  };
  static constexpr auto stages = std::to_array<Stage>({{"contact", &StageProfile::contact},
                                                       {"neighbours", &StageProfile::neighbours},
                                                       {"density", &StageProfile::density},
                                                       {"tension", &StageProfile::tension},
                                                       {"forces", &StageProfile::forces},
                                                       {"heat", &StageProfile::heat},
                                                       {"evaporation", &StageProfile::evaporation},
                                                       {"vapour", &StageProfile::vapour},
                                                       {"integrate", &StageProfile::integrate},
                                                       {"drag", &StageProfile::drag},
                                                       {"pressure", &StageProfile::pressure},
                                                       {"time_step", &StageProfile::time_step},
                                                       {"checks", &StageProfile::checks}});
  double total() const {
    double sum = 0;
    for (const Stage& s : stages) sum += this->*s.seconds;
    return sum;
  }
  // Each stage's seconds since `earlier`.
  StageProfile since(const StageProfile& earlier) const {
    StageProfile d;
    for (const Stage& s : stages) d.*s.seconds = this->*s.seconds - earlier.*s.seconds;
    return d;
  }
};

// Thrown when the state turns non-finite or absurd; what() names the particle, field and time.
struct SimulationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Simulation {
 public:
  // `largest_drop_size` (m) only feeds the automatic sound speed. `solids` may be null.
  // `threads` (> 0) is OpenMP's thread count for this simulation's work: set for the calling
  // thread while the constructor, step() or restore_state() runs and put back after, so that
  // nothing else in the process changes and two simulations of one process keep their own
  // counts (the Python module). 0: OpenMP's count of the caller (OMP_NUM_THREADS, the cores).
  Simulation(Model model, std::unique_ptr<collision::ContactBackend> solids, Particles initial,
             double largest_drop_size, int threads = 0);

  // Advances by one adaptive time step.
  void step();

  // All the state a later step reads, for a checkpoint (cli/checkpoint.h): restored into a
  // Simulation made from the same scene, it steps on to the same bits as this one. THE place to
  // extend when a member that outlives a step is added (docs/architecture.md, "Checkpoints").
  void save_state(StateWriter& out) const;
  void restore_state(StateReader& in);  // throws StateError

  const Model& model() const { return model_; }
  const SphConstants& constants() const { return constants_; }
  const Particles& particles() const { return particles_; }
  Particles& particles_for_testing() { return particles_; }
  const NeighbourLists& neighbours() const { return neighbours_; }
  const PhysicalTension& physical_tension() const { return physical_; }
  // How many times the neighbour lists were built (once per step without a skin).
  long neighbour_builds() const { return neighbour_builds_; }
  const collision::ContactBackend* solids() const { return solids_.get(); }
  double time() const { return time_; }               // s
  double last_time_step() const { return last_dt_; }  // s
  long steps() const { return steps_; }
  std::size_t initial_count() const { return initial_count_; }
  std::size_t evaporated() const { return evaporated_; }    // erased by Step 6
  std::size_t left_domain() const { return left_domain_; }  // removed outside the domain box
  const HeatFlow& heat_total() const { return heat_total_; }
  // m/s: a particle faster than this has blown up (check_state, remove_outside_domain).
  double speed_bound() const { return speed_bound_; }
  // s: the time the state stands for, S t with evaporation by diffusion (EvaporationParams::
  // time_scale), heat_time_scale t with the paper's threshold (its heat runs that much faster).
  double physical_time() const { return physical_time_; }
  // kg gone as vapour so far: every erased particle's mass (threshold), or the integrated flux
  // plus what removed particles without a neighbour held (diffusion).
  double evaporated_mass() const { return evaporated_mass_; }
  // kg/s of physical time, the whole liquid's evaporation rate from the last solve of the
  // vapour field (diffusion; NaN with the threshold, whose erasures have no rate).
  double evaporation_rate() const;
  // J over the run (HeatForm::physical): from the air, from the solids, latent heat taken.
  const PhysicalHeatFlow& physical_heat_total() const { return physical_heat_total_; }
  // The vapour field and its last solve (null unless EvaporationForm::diffusion).
  const DiffusionEvaporation* diffusion() const { return diffusion_.get(); }
  const StageProfile& profile() const { return profile_; }
  int threads() const { return threads_; }  // as given to the constructor; 0: OpenMP's own
  // N/m, the surface tension the tension form amounts to (0: none), and the capillary limit on
  // the time step it sets, s (+inf: none) (engine/time_step.h).
  double surface_tension() const { return surface_tension_; }
  double capillary_time_step() const { return capillary_dt_; }
  // Which limit set the last step, and how many steps each limit set (by TimeStepLimit).
  TimeStepLimit last_time_step_limit() const { return last_limit_; }
  const std::array<long, kTimeStepLimits>& time_step_limit_counts() const { return limit_counts_; }
  // The DFSPH solves' iterations and errors (all zero with fluid.solver: wcsph).
  const DfsphCounts& solver_counts() const { return dfsph_.counts(); }

 private:
  void kick(double dt, bool drag = true);  // v += a dt, then (drag) the Sato drag over dt
  void apply_drag(double dt, DragUpdate update = DragUpdate::implicit);
  void drift(double dt);
  void resolve_contacts(double dt);
  void remove_outside_domain();
  void find_neighbours();
  void finish_step(double dt);
  // The next dt (stable_time_step), its limit kept and counted.
  double choose_time_step();
  void step_dfsph();
  // Density, then (DFSPH: the factors and, for dt > 0, the divergence solve over dt), tension, a.
  void compute_forces(double dt);
  void heat_and_evaporate(double dt);
  void check_state() const;
  void check_leaving() const;

  int threads_ = 0;
  Model model_;
  SphConstants constants_;
  PairCohesion cohesion_;            // TensionParams::form = conservative
  PhysicalTension physical_;         // TensionParams::form = physical
  std::vector<double> contact_cos_;  // cos(theta_e) per surface, physical form
  DfsphSolver dfsph_;                // FluidParams::solver = dfsph
  std::unique_ptr<collision::ContactBackend> solids_;
  Particles particles_;
  NeighbourGrid grid_;
  // The pairs within the support. With Verlet lists (FluidParams::neighbour_skin) these are the
  // grid's lists within support + skin (grid_ keeps the positions at their build), cut in place
  // each step (NeighbourGrid::cut); lists_valid_ says whether they still stand for these
  // particles (erasing renumbers them).
  NeighbourLists neighbours_;
  bool lists_valid_ = false;
  long neighbour_builds_ = 0;
  std::vector<Vec3> net_tension_;
  // Per-particle scratch of one pass at a time (forces, then heat): one buffer, not one each.
  std::vector<double> pass_scratch_;
  std::vector<double> line_friction_scratch_;
  // N, Abe's c near each surface (SurfaceMaterial::tension_c); empty when no surface sets one
  std::vector<double> surface_tension_c_;
  std::vector<std::uint8_t> erase_flags_;
  // s: with open surfaces, the drift over this time step is left to resolve_contacts, whose
  // sweep needs each particle's position before it (drift)
  std::optional<double> pending_drift_;
  double time_ = 0.0;
  double last_dt_ = 0.0;
  double surface_tension_ = 0.0;
  double capillary_dt_ = 0.0;
  TimeStepLimit last_limit_ = TimeStepLimit::maximum;
  std::array<long, kTimeStepLimits> limit_counts_{};
  long steps_ = 0;
  std::size_t initial_count_ = 0;
  std::size_t evaporated_ = 0;
  std::size_t left_domain_ = 0;
  HeatFlow heat_total_;
  double speed_bound_ = 0.0;  // m/s, from the initial state and the model (constant)
  PhysicalHeatFlow physical_heat_total_;
  std::unique_ptr<DiffusionEvaporation> diffusion_;  // EvaporationForm::diffusion
  double physical_time_ = 0.0;
  double evaporated_mass_ = 0.0;
  StageProfile profile_;
};

}  // namespace droplet
