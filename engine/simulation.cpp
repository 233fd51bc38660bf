#include "engine/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "engine/abe_tension.h"
#include "engine/parallel.h"
#include "engine/sato_drag.h"

#include <omp.h>

namespace droplet {

namespace {

// Adds the wall-clock time of its scope to one StageProfile entry.
class StageTimer {
 public:
  explicit StageTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// OpenMP's thread count for the calling thread while one call of a Simulation runs, the one
// before put back after (omp_set_num_threads sets the caller's count for the parallel regions
// it starts). 0: left as it is.
class ThreadCount {
 public:
  explicit ThreadCount(int threads) : saved_(omp_get_max_threads()), set_(threads > 0) {
    if (set_) omp_set_num_threads(threads);
  }
  ~ThreadCount() {
    if (set_) omp_set_num_threads(saved_);
  }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;

 private:
  int saved_;
  bool set_;
};

// Abe's c in newtons for this spacing (TensionParams::c_per_length).
Model with_tension_in_newtons(Model model) {
  model.tension.c = model.tension.c_at(model.fluid.particle_spacing);
  model.tension.c_per_length = 0.0;
  return model;
}

// The fastest a particle of a droplet scene can physically move, from energy: its start speed,
// a fall across the whole domain, and all the surface energy of a drop of one particle turned
// into its speed (water, sigma / rho = 0.0728 / 1000 m^3/s^2: v^2 = 12 sigma / (rho dx)); five
// times that for the transients of the numerics. model.tension_c = 1 sent the default drop's
// particles out of the domain at 19 m/s (the bound is 11 m/s there).
double physical_speed_bound(const Model& model, const Particles& initial) {
  double start2 = 0.0;
  for (const Vec3& v : initial.velocity) start2 = std::max(start2, v.squaredNorm());
  const double fall2 =
      2.0 * model.fluid.gravity.norm() * (model.domain_max - model.domain_min).norm();
  constexpr double kWaterTensionPerDensity = 0.0728 / 1000.0;  // m^3/s^2
  const double capillary2 = 12.0 * kWaterTensionPerDensity / model.fluid.particle_spacing;
  return 5.0 * std::sqrt(start2 + fall2 + capillary2);
}

}  // namespace

Simulation::Simulation(Model model, std::unique_ptr<collision::ContactBackend> solids,
                       Particles initial, double largest_drop_size, int threads)
    : threads_(threads),
      model_(with_tension_in_newtons(std::move(model))),
      constants_(model_, largest_drop_size),
      cohesion_(constants_.kernel.support(), model_.fluid.particle_spacing,
                constants_.neighbour_threshold,
                uses_pairwise_physical(model_) ? PairCohesion::Profile::balanced
                                               : PairCohesion::Profile::akinci),
      physical_(constants_.kernel, constants_.wall, model_.fluid.particle_spacing),
      dfsph_(model_, constants_),
      solids_(std::move(solids)),
      particles_(std::move(initial)),
      surface_tension_(equivalent_surface_tension(model_, constants_, cohesion_)),
      capillary_dt_(droplet::capillary_time_step(model_, surface_tension_)),
      initial_count_(particles_.size()),
      speed_bound_(physical_speed_bound(model_, particles_)) {
  const ThreadCount thread_count(threads_);
  if (solids_ && solids_->surface_count() != model_.surfaces.size()) {
    throw std::invalid_argument("Simulation: one SurfaceMaterial per collision surface expected");
  }
  particles_.use(arrays_used(model_));  // the arrays the model does not read left empty
  grid_.compact_lists(model_.fluid.neighbour_lists == NeighbourListForm::compact);
  if (model_.evaporation.form == EvaporationForm::diffusion) {
    diffusion_ = std::make_unique<DiffusionEvaporation>(model_, constants_);
  } else if (model_.evaporation.heat_form == HeatForm::physical) {
    throw std::invalid_argument(
        "Simulation: the physical heat needs evaporation by diffusion (its air heat and latent "
        "heat come from the vapour field)");
  }
  // Abe's c near each surface, only when some surface sets its own (else the model's c for all).
  const auto sets_c = [](const SurfaceMaterial& m) { return m.tension_c >= 0.0; };
  if (std::any_of(model_.surfaces.begin(), model_.surfaces.end(), sets_c)) {
    for (const SurfaceMaterial& m : model_.surfaces)
      surface_tension_c_.push_back(sets_c(m) ? m.tension_c : model_.tension.c);
  }
  for (const SurfaceMaterial& m : model_.surfaces)
    contact_cos_.push_back(std::cos(m.contact_angle_deg * std::numbers::pi / 180.0));
  // Forces of the initial state, so the first half kick has an acceleration to use.
  resolve_contacts(0.0);
  remove_outside_domain();
  find_neighbours();
  compute_forces(0.0);
  check_state();
}

// One step, kick-drift-kick leapfrog (symplectic, second order):
void Simulation::step() {
  const ThreadCount thread_count(threads_);
  if (model_.fluid.solver == PressureSolver::dfsph) {
    step_dfsph();
    return;
  }
  const double dt = choose_time_step();
  kick(0.5 * dt);        // v += a dt/2, Sato drag over dt/2
  drift(dt);             // x += v dt
  resolve_contacts(dt);  // surfaces: distance, push-out, contact flags
  remove_outside_domain();
  find_neighbours();
  compute_forces(dt);  // density, pressure, Abe tension, a
  kick(0.5 * dt);
  heat_and_evaporate(dt);  // eqs. (4)-(7) and Step 6, or vapour diffusion (docs/model.md 5)
  finish_step(dt);
}

// The clocks and counters after a step, either solver: flow time, and the physical time the
// state stands for (heat or evaporation exchanged S times faster than the flow).
void Simulation::finish_step(double dt) {
  time_ += dt;
  physical_time_ += (diffusion_ ? model_.evaporation.time_scale : model_.heat.heat_time_scale) * dt;
  last_dt_ = dt;
  ++steps_;
  StageTimer timer(profile_.checks);
  check_state();
}

double Simulation::choose_time_step() {
  StageTimer timer(profile_.time_step);
  const TimeStepChoice choice = stable_time_step(model_, constants_, particles_, capillary_dt_);
  last_limit_ = choice.limit;
  ++limit_counts_[static_cast<std::size_t>(choice.limit)];
  return choice.dt;
}

// What outlives a step. Every Particles array (Particles::save goes through the one list of
// fields); the clock and counters; the heat totals; the Verlet lists' build positions and
// whether they still stand; the time-step limit counters. Not saved, because every step makes them
// before it reads them: neighbours_'s cut (find_neighbours),
// net_tension_, the scratch buffers, pending_drift_ (drift), erase_flags_, grid_; nor what the
// constructor derives from the model and the seeded drops (constants_, cohesion_,
// surface_tension_c_, speed_bound_, surface_tension_, capillary_dt_), nor profile_ (wall-clock
// times). A new member that a later step reads goes here and in restore_state, in the same order;
// tests/test_checkpoint.cpp fails on one left out.
void Simulation::save_state(StateWriter& out) const {
  particles_.save(out);
  out.value(time_);
  out.value(last_dt_);
  out.value(steps_);
  out.value(initial_count_);
  out.value(evaporated_);
  out.value(left_domain_);
  out.value(heat_total_);
  out.value(neighbour_builds_);
  out.value(last_limit_);
  out.value(limit_counts_);
  out.value(lists_valid_);
  // The positions of the wide lists' build (kept by the grid, in cell order): none without a skin.
  out.array(model_.fluid.neighbour_skin > 0.0 ? grid_.built_positions() : std::vector<Vec3>{});
  // DFSPH's iteration counts (reported by run and bench); its factors and pair-gradient cache
  // are made again by the first step after a restore (the lists are empty then), from the
  // same positions, so they need not be kept. Only with dfsph: a wcsph checkpoint is unchanged.
  if (model_.fluid.solver == PressureSolver::dfsph) out.value(dfsph_.counts());
  out.value(physical_time_);
  out.value(evaporated_mass_);
  // Field by field: the struct's padding holds no defined bytes.
  out.value(physical_heat_total_.from_air);
  out.value(physical_heat_total_.from_solid);
  out.value(physical_heat_total_.latent);
  out.value(physical_heat_total_.conduction_steps);
  if (diffusion_) diffusion_->save_state(out);
}

void Simulation::restore_state(StateReader& in) {
  const ThreadCount thread_count(threads_);
  particles_.restore(in);
  in.value(time_);
  in.value(last_dt_);
  in.value(steps_);
  in.value(initial_count_);
  in.value(evaporated_);
  in.value(left_domain_);
  in.value(heat_total_);
  in.value(neighbour_builds_);
  in.value(last_limit_);
  in.value(limit_counts_);
  in.value(lists_valid_);
  std::vector<Vec3> listed_position;
  in.array(listed_position);
  if (model_.fluid.solver == PressureSolver::dfsph) {
    DfsphCounts counts;
    in.value(counts);
    dfsph_.restore_counts(counts);
    // The lists (and DFSPH's factors) are still those of the seeded state, which may have as
    // many particles: emptied, so that the next step_dfsph makes both again from these positions.
    neighbours_ = NeighbourLists{};
  }
  in.value(physical_time_);
  in.value(evaporated_mass_);
  in.value(physical_heat_total_.from_air);
  in.value(physical_heat_total_.from_solid);
  in.value(physical_heat_total_.latent);
  in.value(physical_heat_total_.conduction_steps);
  if (diffusion_) diffusion_->restore_state(in, solids_.get());
  if (lists_valid_ && listed_position.size() != particles_.size())
    in.fail("Verlet list positions for another number of particles");
  // The grid and the wide lists again, from the positions they were built at: NeighbourGrid::build
  // is a function of the positions and the radius alone (its list order does not depend on the
  // thread count), so these are the lists the run had, pair for pair and in the same order.
  // Not counted in neighbour_builds_: the run being resumed counted them. Also when they no longer
  // stand (particles were erased since): the grid keeps the positions a checkpoint saves.
  if (!listed_position.empty() && model_.fluid.neighbour_skin > 0.0) {
    const double support = constants_.kernel.support();
    grid_.build(listed_position, support + model_.fluid.neighbour_skin * support, neighbours_);
  }
  if (solids_ && solids_->surface_count() != model_.surfaces.size())
    in.fail("another set of surfaces");
}

// One DFSPH step (engine/dfsph.h): symplectic Euler, the pressure solved for twice.
void Simulation::step_dfsph() {
  // Particles erased at the end of the last step: the lists and factors are of the old ones.
  const bool uncut = model_.fluid.neighbour_skin > 0.0 && neighbours_.row.empty();
  if (neighbours_.offset.size() != particles_.size() + 1 || uncut) {
    find_neighbours();
    StageTimer timer(profile_.pressure);
    compute_density(model_, constants_, neighbours_, particles_, pass_scratch_, pair_code(), false);
    dfsph_.compute_factors(neighbours_, particles_);
  }
  const double dt = choose_time_step();
  kick(dt, false);  // v += a dt with the forces other than pressure
  {
    StageTimer timer(profile_.pressure);
    dfsph_.correct_density(neighbours_, particles_, dt);  // so that the density after is rho0
  }
  apply_drag(dt, DragUpdate::exact);  // on the velocity the step moves with, as WCSPH's
  drift(dt);                          // x += v dt
  resolve_contacts(dt);
  remove_outside_domain();
  find_neighbours();
  compute_forces(dt);  // density, factors, divergence solve, tension, a (no pressure)
  heat_and_evaporate(dt);
  finish_step(dt);
}

void Simulation::kick(double dt, bool drag) {
  {
    StageTimer timer(profile_.integrate);
    const auto n = static_cast<std::int64_t>(particles_.size());
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
    for (std::int64_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      particles_.velocity[k] += dt * particles_.acceleration[k];
    }
  }
  if (drag) apply_drag(dt);
}

void Simulation::apply_drag(double dt, DragUpdate update) {
  StageTimer timer(profile_.drag);
  apply_sato_drag(model_.drag, model_.fluid.particle_spacing, constants_.neighbour_threshold, dt,
                  particles_, update);
  if (model_.tension.form == TensionForm::physical) {
    physical_.apply_line_friction(model_.tension.line_friction, dt, particles_);
  }
}

void Simulation::drift(double dt) {
  // The open-surface sweep needs where each particle was before the drift: resolve_contacts,
  // which comes next, drifts each particle itself, so that no array of them is kept (24 bytes
  // a particle). x += v dt either way, the same bits.
  if (solids_ && solids_->has_open_surfaces()) {
    pending_drift_ = dt;
    return;
  }
  StageTimer timer(profile_.integrate);
  const auto n = static_cast<std::int64_t>(particles_.size());
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    particles_.position[k] += dt * particles_.velocity[k];
  }
}

namespace {

// What the contact stage keeps of a particle (its candidates, their anchor, its wall record) is
// stored only for particles near a surface (NearSurface), and slots are taken and given back
// after its parallel loop: a particle that gets its first candidates uses an entry of its own
// until then, kept by its thread here; one that has no candidates and the fresh wall record
// gives its slot back then.
class SlotChanges {
 public:
  explicit SlotChanges(std::size_t threads) : fresh_(threads), emptied_(threads) {}
  // After particle i's look-up at x found `found`: its entry (its slot's, or a new one kept
  // here), null if it has none now. `entry` is its slot's, null without one.
  NearSurfaceEntry* looked_up(NearSurface& near, std::size_t i, NearSurfaceEntry* entry,
                              const collision::TriangleCandidates& found, const Vec3& x,
                              std::size_t thread) {
    if (entry != nullptr) {
      entry->candidates = found;
      entry->anchor = x;
      // Nothing in reach and no surface ever near: the slot goes free (the anchor kept in
      // floats), and the particle has no candidates now.
      if (found.count != 0 || !near.fresh(entry->wall)) return entry;
      emptied_[thread].push_back(i);
      return nullptr;
    }
    if (found.count == 0) {
      near.set_far_anchor(i, x);
      return nullptr;
    }
    fresh_[thread].push_back({i, {.candidates = found, .anchor = x, .wall = {}}});
    return &fresh_[thread].back().entry;
  }
  void apply(NearSurface& near) const {
    for (std::size_t t = 0; t < fresh_.size(); ++t) {
      for (const Fresh& f : fresh_[t]) near.place(f.particle, f.entry);
      for (const std::size_t i : emptied_[t]) near.release(i);
    }
  }

 private:
  struct Fresh {
    std::size_t particle;
    NearSurfaceEntry entry;
  };
  std::vector<std::vector<Fresh>> fresh_;
  std::vector<std::vector<std::size_t>> emptied_;
};

}  // namespace

// Finds the nearest surface point of each particle within the kernel support, pushes particles
// closer than the contact radius back out along the normal, removes their inward normal
// velocity (keeping `restitution` of it) and damps the tangential velocity of touching
// particles at the rate `friction` over the step dt. Open surfaces are swept first: a particle
// whose drift went through one is stopped on the side it came from (docs/model.md, section 6).
void Simulation::resolve_contacts(double dt) {
  StageTimer timer(profile_.contact);
  // The drift drift() left to this loop (open surfaces only), if any.
  const std::optional<double> drift_dt = std::exchange(pending_drift_, std::nullopt);
  Particles& p = particles_;
  const double support = constants_.kernel.support();
  const double radius = constants_.contact_radius;
  // Triangles are looked up within support + skin and reused until a particle moved a skin.
  const double skin = support;
  const double reach = support + skin;
  const bool sweep = solids_ && solids_->has_open_surfaces();
  // The first open-surface crossing of the segment from -> to, from the particle's cached
  // triangles when the whole segment lies within their reach (a ball holds the segment between
  // two of its points), else from the broad phase.
  NearSurface& near = p.near_surface;
  // Whether x lies within r of where particle i's triangles were looked up: `entry` is i's
  // (stored or fresh in this loop), null without one (NearSurface::within, its anchor in floats).
  const auto within = [&](const NearSurfaceEntry* entry, std::size_t i, const Vec3& x, double r) {
    return entry != nullptr ? (x - entry->anchor).norm() <= r : near.within(i, x, r);
  };
  auto crossing = [&](const NearSurfaceEntry* entry, std::size_t i, const Vec3& from,
                      const Vec3& to) {
    const collision::TriangleCandidates& c =
        entry != nullptr ? entry->candidates : near.candidates(i);
    const bool cached =
        c.count >= 0 && within(entry, i, from, reach) && within(entry, i, to, reach);
    return cached ? solids_->first_crossing_candidates(from, to, c)
                  : solids_->first_crossing(from, to);
  };
  const auto n = static_cast<std::int64_t>(p.size());
  SlotChanges changes(static_cast<std::size_t>(omp_get_max_threads()));
#pragma omp parallel for schedule(dynamic, 64)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const auto thread = static_cast<std::size_t>(omp_get_thread_num());
    NearSurfaceEntry* entry = near.entry(i);
    p.in_contact[i] = 0;
    if (entry != nullptr) {
      entry->wall.surface = -1;
      entry->wall.distance = std::numeric_limits<double>::infinity();
    }
    if (!solids_) continue;
    const Vec3 from = p.position[i];
    if (drift_dt) p.position[i] += *drift_dt * p.velocity[i];
    if (sweep && p.position[i] != from) {
      const collision::SegmentCrossing hit = crossing(entry, i, from, p.position[i]);
      if (hit.surface >= 0) {
        // Back along the step to the contact radius from the crossed plane (or to where it
        // started, if that was closer), and no normal velocity into it.
        const double start_height = hit.fraction * (from - p.position[i]).dot(hit.normal);
        const double keep =
            start_height > radius ? hit.fraction * (1.0 - radius / start_height) : 0.0;
        p.position[i] = from + keep * (p.position[i] - from);
        const double vn = p.velocity[i].dot(hit.normal);
        const double e = model_.surfaces[static_cast<std::size_t>(hit.surface)].restitution;
        if (vn < 0.0) p.velocity[i] -= (1.0 + e) * vn * hit.normal;
      }
    }
    // An overflowed list (count < 0: more triangles in reach than it holds) stays valid too
    // until the particle has moved a skin: looking the triangles up again every step found the
    // same overflow (docs/collision.md), and would drop the nearest triangles that probe_near
    // keeps in it to answer without the tree (its probes of the tree move the anchor).
    if (!within(entry, i, p.position[i], skin)) {
      collision::TriangleCandidates found;
      solids_->find_candidates(p.position[i], reach, found);
      entry = changes.looked_up(near, i, entry, found, p.position[i], thread);
    }
    if (entry == nullptr || entry->candidates.count == 0) continue;
    collision::TriangleCandidates& candidates = entry->candidates;
    // The answer of a probe of the whole tree within the support, found with less of it.
    const collision::SurfaceProbe raw =
        solids_->probe_near(p.position[i], support, candidates, entry->anchor);
    // Two-sided for open surfaces. After the sweep no step has gone through one, so the side a
    // particle came from is the side it is on now (without open surfaces this changes nothing).
    const collision::SurfaceProbe probe = collision::seen_from(raw, p.position[i], p.position[i]);
    if (probe.surface < 0) continue;

    double d = probe.signed_distance;
    const Vec3& normal = probe.normal;
    const SurfaceMaterial& material = model_.surfaces[static_cast<std::size_t>(probe.surface)];
    if (d < radius) {
      const Vec3 pushed = p.position[i] + (radius - d) * normal;
      // In a scratch narrower than the contact radius the push-out could go through the
      // opposite wall; then the particle stays where it is, closer than the contact radius.
      if (!sweep || crossing(entry, i, p.position[i], pushed).surface < 0) {
        p.position[i] = pushed;
        d = radius;
      }
      const double vn = p.velocity[i].dot(normal);
      if (vn < 0.0) p.velocity[i] -= (1.0 + material.restitution) * vn * normal;
    }
    if (d < constants_.contact_distance) {
      p.in_contact[i] = 1;
      if (material.friction > 0.0) {
        const Vec3 tangential = p.velocity[i] - p.velocity[i].dot(normal) * normal;
        p.velocity[i] -= tangential * (material.friction * dt / (1.0 + material.friction * dt));
      }
    }
    entry->wall.surface = probe.surface;
    entry->wall.distance = d;
    entry->wall.normal = normal;
  }
  changes.apply(near);
}

void Simulation::remove_outside_domain() {
  StageTimer timer(profile_.checks);
  const Particles& p = particles_;
  erase_flags_.assign(p.size(), 0);
  std::size_t outside = 0;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) reduction(+ : outside) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3& x = p.position[i];
    const bool inside = (x.array() >= model_.domain_min.array()).all() &&
                        (x.array() <= model_.domain_max.array()).all();
    if (!inside) {
      erase_flags_[i] = 1;
      ++outside;
    }
  }
  if (outside > 0) {
    check_leaving();
    left_domain_ += particles_.erase_if(erase_flags_);
    lists_valid_ = false;
  }
}

// A particle may leave the domain (a drop sliding off a plate), but not as the debris of a
// blow-up: not with a non-finite position or velocity, nor faster than speed_bound() (the
// check at the end of the step never sees a particle erased during it).
void Simulation::check_leaving() const {
  const Particles& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!erase_flags_[i]) continue;
    const double speed = p.velocity[i].norm();
    if (p.position[i].allFinite() && std::isfinite(speed) && speed <= speed_bound_) continue;
    std::ostringstream message;
    message << "simulation blew up at t = " << time_ << " s (step " << steps_ << "): particle "
            << p.id[i] << " left the domain at (" << p.position[i].transpose() << ") m with speed "
            << speed << " m/s (bound " << speed_bound_
            << " m/s, from the start speeds, a fall across the domain and capillary speeds)";
    std::size_t leaving = 0;
    for (std::size_t k = 0; k < p.size(); ++k) leaving += erase_flags_[k];
    message << "; " << leaving << " of " << p.size() << " particles left in this step"
            << " (check model.tension_c, fluid.gravity, fluid.rest_density, fluid.sound_speed)";
    throw SimulationError(message.str());
  }
}

void Simulation::find_neighbours() {
  StageTimer timer(profile_.neighbours);
  const double support = constants_.kernel.support();
  const std::vector<Vec3>& x = particles_.position;
  const double skin = model_.fluid.neighbour_skin * support;
  if (skin <= 0.0) {
    grid_.build(x, support, neighbours_);
    ++neighbour_builds_;
    return;
  }
  // Verlet lists: the grid lists pairs within support + skin, and they still hold every pair
  // within the support while no particle has moved half the skin since (two particles closing
  // in on each other). Each step takes the pairs within the support out of them: about 90
  // distance tests per particle, against about 400 slots of a grid scan (docs/performance.md).
  // The grid keeps the positions of the build (NeighbourGrid::largest_move2).
  bool rebuild = !lists_valid_ || grid_.built_count() != x.size();
  if (!rebuild) rebuild = 4.0 * grid_.largest_move2(x) >= skin * skin;
  if (rebuild) {
    grid_.build(x, support + skin, neighbours_);
    ++neighbour_builds_;
    lists_valid_ = true;
  }
  // In place: the pairs within the support first in each row, the rest kept after them.
  grid_.cut(x, support, neighbours_);
}

void Simulation::compute_forces(double dt) {
  const bool dfsph = model_.fluid.solver == PressureSolver::dfsph;
  {
    StageTimer timer(profile_.density);
    if (density_by_continuity(model_)) {
      // Seeded at rest density: a particle not yet carried starts at rho0.
      for (double& rho : particles_.fluid_density)
        if (rho == 0.0) rho = model_.fluid.rest_density;
      if (dt > 0.0)
        advance_continuity_density(model_, constants_, neighbours_, dt, particles_, pass_scratch_);
    }
    compute_density(model_, constants_, neighbours_, particles_, pass_scratch_, pair_code(),
                    !dfsph);
  }
  if (dfsph) {
    StageTimer timer(profile_.pressure);
    dfsph_.compute_factors(neighbours_, particles_);
    if (dt > 0.0) dfsph_.correct_divergence(neighbours_, particles_, dt);
  }
  {
    StageTimer timer(profile_.tension);
    if (uses_pairwise_physical(model_)) {
      cohesion_.compute_physical(model_.tension.surface_tension, contact_cos_, neighbours_,
                                 particles_, pass_scratch_);
    } else if (model_.tension.form == TensionForm::physical) {
      physical_.compute(model_.tension.surface_tension, contact_cos_, neighbours_, particles_);
    } else if (model_.tension.form == TensionForm::conservative) {
      cohesion_.compute(model_.tension, neighbours_, particles_, surface_tension_c_, pass_scratch_);
    } else {
      compute_abe_tension(model_.tension, constants_.neighbour_threshold, neighbours_, particles_,
                          surface_tension_c_);
    }
    const int drops = label_drops(neighbours_, particles_);
    net_tension_ = net_tension_per_drop(
        model_.tension, drops, particles_,
        model_.tension.form == TensionForm::physical && !uses_pairwise_physical(model_)
            ? std::span<const Vec3>(physical_.surface_force())
            : std::span<const Vec3>());
    spread_contact_line_friction(model_.drag, constants_.kernel, model_.fluid.particle_spacing,
                                 constants_.neighbour_threshold, neighbours_, particles_,
                                 line_friction_scratch_);
  }
  StageTimer timer(profile_.forces);
  // Gravity ramped up from the start (FluidParams::gravity_ramp_time), at the step's start time.
  const double ramp = model_.fluid.gravity_ramp_time;
  const double gravity_scale = ramp > 0.0 ? std::min(1.0, time_ / ramp) : 1.0;
  compute_fluid_forces(model_, constants_, neighbours_, net_tension_, particles_, gravity_scale,
                       pass_scratch_, pair_code(), !dfsph);
}

void Simulation::heat_and_evaporate(double dt) {
  if (model_.evaporation.heat_form == HeatForm::paper) {
    StageTimer timer(profile_.heat);
    const HeatFlow flow =
        apply_hirayama_heat(model_.heat, model_.surfaces, constants_.neighbour_threshold,
                            neighbours_, dt, particles_, pass_scratch_);
    heat_total_.from_air += flow.from_air;
    heat_total_.from_solid += flow.from_solid;
    heat_total_.between_particles += flow.between_particles;
  }
  if (diffusion_) {
    if (diffusion_->solve_due(model_, particles_)) {
      StageTimer timer(profile_.vapour);
      diffusion_->solve(model_, constants_, solids_.get(), particles_);
    }
    StageTimer timer(profile_.evaporation);
    const DiffusionEvaporation::Step out = diffusion_->advance(
        model_, constants_, dt, neighbours_, particles_, erase_flags_, pass_scratch_);
    evaporated_mass_ += out.mass.evaporated + out.mass.orphaned;
    evaporated_ += out.mass.removed;
    physical_heat_total_.from_air += out.heat.from_air;
    physical_heat_total_.from_solid += out.heat.from_solid;
    physical_heat_total_.latent += out.heat.latent;
    if (out.mass.removed > 0) lists_valid_ = false;
    return;
  }
  StageTimer timer(profile_.evaporation);
  if (mark_evaporated(model_.heat, particles_, erase_flags_) > 0) {
    // Every particle here has its seeded mass: only diffusion changes it.
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      if (erase_flags_[i]) evaporated_mass_ += particles_.mass[i];
    }
    evaporated_ += particles_.erase_if(erase_flags_);
    lists_valid_ = false;
  }
}

double Simulation::evaporation_rate() const {
  return diffusion_ ? diffusion_->last_solve().total_flux
                    : std::numeric_limits<double>::quiet_NaN();
}

void Simulation::check_state() const {
  const Particles& p = particles_;
  // Beyond a few times the sound speed the weakly compressible model no longer holds, and beyond
  // the physical bound no droplet moves.
  const double speed_limit = std::min(10.0 * constants_.sound_speed, speed_bound_);
  auto bad_field = [&](std::size_t i) -> const char* {
    if (!p.position[i].allFinite()) return "position";
    if (!p.velocity[i].allFinite() || p.velocity[i].norm() > speed_limit) return "velocity";
    if (!std::isfinite(p.density[i]) || p.density[i] <= 0.0) return "density";
    if (!std::isfinite(p.temperature[i])) return "temperature";
    if (!std::isfinite(p.mass[i]) || p.mass[i] <= 0.0) return "mass";
    return nullptr;
  };
  // The lowest bad index, so the message names the same particle whatever the thread count.
  std::size_t first_bad = p.size();
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (bad_field(i) != nullptr) first_bad = std::min(first_bad, i);
  }
  if (first_bad == p.size()) return;
  const std::size_t i = first_bad;
  const std::string field = bad_field(i);
  const double value = field == "position"   ? p.position[i].norm()
                       : field == "velocity" ? p.velocity[i].norm()
                       : field == "density"  ? p.density[i]
                       : field == "mass"     ? p.mass[i]
                                             : p.temperature[i];
  std::ostringstream message;
  message << "simulation blew up at t = " << time_ << " s (step " << steps_ << "): particle "
          << p.id[i] << " has " << field << " = " << value;
  if (field == "velocity") {
    message << " m/s (limit " << speed_limit << " m/s: the least of 10 x the sound speed, "
            << 10.0 * constants_.sound_speed << " m/s, and the physical bound " << speed_bound_
            << " m/s) at (" << p.position[i].transpose()
            << ") m; the time step or the forces are too large"
               " (check model.tension_c, fluid.sound_speed, fluid.cfl)";
  }
  throw SimulationError(message.str());
}

}  // namespace droplet
