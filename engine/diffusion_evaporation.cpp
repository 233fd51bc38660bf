#include "engine/diffusion_evaporation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/vapour_properties.h"

namespace droplet {

namespace {

// The grid's outer faces lie this many times the liquid's largest half-extent beyond its
// centre. With the Robin condition the far field's error falls as (R / L)^2 (the monopole is
// exact); tests/test_vapour_field.cpp measures it (docs/validation.md, "Vapour field").
constexpr double kFarDistanceRatio = 6.0;
// Nested levels around the core, each reaching 4 of its cells (twice the width of the level
// inside) beyond the next finer one: a cell at distance r from the liquid is r/4 to r/8 wide,
// where u ~ 1/r varies slowly. On the exact sphere and caps of tests/test_vapour_field.cpp the
// fluxes match (or beat) the stretched grid's with 2-3 times fewer cells; on a spread film 6
// times fewer, where a tensor product carries the film's fine columns and rows to the far faces
// (docs/performance.md, "The vapour solve on nested grids").
constexpr int kNestedMargin = 4;
// The liquid's extent moved by this many cells since the last solve: solve again. Half a cell:
// a drop's flux changed by 0.2-1.1 % from solve to solve at a quarter (the 1 uL scene's first
// 0.05 s, the drop oscillating, so that the changes average out over the oscillation).
constexpr double kRefreshMove = 0.5;

}  // namespace

DiffusionEvaporation::DiffusionEvaporation(const Model& model, const SphConstants& k)
    : heat_(k, model.fluid.particle_spacing, model.fluid.rest_density),
      removal_mass_(model.evaporation.removal_fraction * k.particle_mass) {}

void DiffusionEvaporation::build_grid(const Model& model, const SphConstants& k,
                                      const collision::ContactBackend* solids, const Particles& p) {
  const double dx = model.fluid.particle_spacing;
  const double cell =
      model.evaporation.vapour_cell_size > 0.0 ? model.evaporation.vapour_cell_size : dx;
  Vec3 lo = p.position[0], hi = p.position[0];
  for (const Vec3& x : p.position) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const double extent = (hi - lo).maxCoeff();
  // Room to move and spread before the grid has to be laid out again, per axis: a drop that
  // spreads into a film needs room along the plate, not above it, and the core's fine cells
  // over the whole box are most of the solve's cost.
  // The fine cells themselves only within a reach of some particle (the levels beyond them
  // follow): a film's fine cells stay a few cells above it, and drops apart keep the air between
  // them coarse. Room to move: 3 % of the extent, at least two cells, before the grid is laid
  // out again (with the last field carried over, a layout costs less than the fine cells a
  // wider room would hold: on the 1 uL scene 21.2 s CPU in all at 3 %, 28.8 s at 10 %).
  const double reach = k.kernel.support() + std::max(2.0 * cell, 0.03 * extent);
  const Vec3 slack = ((0.25 * (hi - lo)).cwiseMax(2.0 * cell) + Vec3::Constant(k.kernel.support()))
                         .cwiseMax(reach + cell);
  const Vec3 core_lo = lo - slack, core_hi = hi + slack;
  VapourGridLayout layout;
  layout.cell_size = cell;
  layout.nested_margin = kNestedMargin;
  layout.far_distance = kFarDistanceRatio * 0.5 * (extent + dx);
  layout.far_field = FarField::robin;
  // A plate along a grid axis: its faces on the plate, so that no cell straddles it.
  std::optional<GridPlane> plane;
  for (int a = 0; a < 3 && !plane; ++a) {
    bool along = true;
    std::size_t contacts = 0;
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (std::size_t i = 0; i < p.size() && along; ++i) {
      if (!p.in_contact[i] || p.wall_surface(i) < 0) continue;
      along = std::abs(p.wall_normal(i)[a]) >= 1.0 - 1e-9;
      const double q = (p.position[i] - p.wall_distance(i) * p.wall_normal(i))[a];
      low = std::min(low, q), high = std::max(high, q);
      ++contacts;
    }
    if (along && contacts > 0 && high - low < 1e-3 * dx) plane = GridPlane{a, 0.5 * (low + high)};
  }
  built_ = GridBuild{core_lo, core_hi, layout, plane.has_value(), plane.value_or(GridPlane{}),
                     reach,   {}};
  built_.points.reserve(3 * p.size());
  for (const Vec3& x : p.position) built_.points.insert(built_.points.end(), {x[0], x[1], x[2]});
  std::optional<VapourGrid> old = std::move(grid_);
  grid_.emplace(core_lo, core_hi, layout, solids, plane, p.position, reach);
  // The last fields, carried to the new cells (the value of the old cell holding each new
  // cell's centre) as the warm start: a film that spreads is laid out again often, and a cold
  // start costs several warm solves.
  for (std::vector<double>* field :
       {&vapour_field_, &heat_field_, &vapour_previous_, &heat_previous_}) {
    if (!old || field->size() != old->cell_count()) {
      field->clear();
      continue;
    }
    std::vector<double> carried(grid_->cell_count(), 0.0);
    for (std::size_t c = 0; c < carried.size(); ++c) {
      const std::int32_t from = old->locate(grid_->cell_centre(c));
      if (from >= 0) carried[c] = (*field)[static_cast<std::size_t>(from)];
    }
    field->swap(carried);
  }
  ++info_.grid_builds;
}

void DiffusionEvaporation::solve(const Model& model, const SphConstants& k,
                                 const collision::ContactBackend* solids, Particles& p) {
  std::fill(p.vapour_flux.begin(), p.vapour_flux.end(), 0.0);
  std::fill(p.air_heat.begin(), p.air_heat.end(), 0.0);
  steps_since_solve_ = 0;
  if (p.size() == 0) return;
  at_solve_ = liquid(model, p);
  if (!grid_ || !grid_->holds(p.position, k.kernel.support())) build_grid(model, k, solids, p);
  // The far field's 1/r about the liquid's centre of mass, on the plate for a drop on one.
  Vec3 centre = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) centre += p.mass[i] * p.position[i], mass += p.mass[i];
  centre /= mass;
  grid_->sample_particles(p, k.kernel, model.fluid.rest_density, centre);
  const std::vector<GridInterface>& faces = grid_->interfaces();

  const double t_air = model.heat.air_temperature;
  const double c_far = model.heat.relative_humidity * water::saturation_concentration(t_air);
  const double diffusivity = water::vapour_diffusivity(t_air);
  surface_value_.resize(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    surface_value_[f] = water::saturation_concentration(faces[f].temperature) - c_far;
  }
  extrapolate(vapour_field_, vapour_previous_);
  const GridSolve vapour = grid_->solve(surface_value_, vapour_field_, kSolveTolerance);
  info_.total_flux = 0.0;
  for (std::size_t f = 0; f < faces.size(); ++f) {  // serial, in interface order
    const double flux = diffusivity * vapour.flux[f];
    p.vapour_flux[static_cast<std::size_t>(faces[f].particle)] += flux;
    info_.total_flux += flux;
  }
  info_.iterations = vapour.iterations;
  info_.air_cells = grid_->air_cells();
  info_.interfaces = faces.size();
  ++info_.solves;

  info_.air_heat = 0.0;
  if (model.evaporation.heat_form == HeatForm::physical && model.heat.air_heat_transfer <= 0.0) {
    // Conduction through the same still air: T - T_air obeys the same equation.
    for (std::size_t f = 0; f < faces.size(); ++f) surface_value_[f] = faces[f].temperature - t_air;
    extrapolate(heat_field_, heat_previous_);
    const GridSolve heat = grid_->solve(surface_value_, heat_field_, kSolveTolerance);
    const double conductivity = water::air_conductivity(t_air);
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const double into_liquid = -conductivity * heat.flux[f];  // W
      p.air_heat[static_cast<std::size_t>(faces[f].particle)] += into_liquid;
      info_.air_heat += into_liquid;
    }
  }
}

// The warm start: the last solution plus the change since the one before (`previous`, then set
// to the last). A film that spreads changes its field the same way from solve to solve, most
// of it in the far field, which CG corrects slowest; extrapolated, the start already holds most
// of that. It only moves where CG starts: the solution is the same to the tolerance. On the 1 uL
// scene (a film, 0.06 s, one run each on the same path): 1003 iterations in 78 solves against
// 1396 in 79 from the last solution alone.
void DiffusionEvaporation::extrapolate(std::vector<double>& field, std::vector<double>& previous) {
  if (previous.size() != field.size()) {
    previous = field;
    return;
  }
  for (std::size_t c = 0; c < field.size(); ++c) {
    const double last = field[c];
    field[c] += last - previous[c];
    previous[c] = last;
  }
}

// Every member a checkpoint keeps, in the order it keeps them, for both directions: `io` is a
// StateWriter (`self` const) or a StateReader, whose value() and array() take the same
// arguments. Field by field: padding holds no defined bytes.
template <typename Io, typename Self>
void DiffusionEvaporation::state_fields(Io& io, Self& self) {
  for (int a = 0; a < 3; ++a) io.value(self.built_.core_lo[a]), io.value(self.built_.core_hi[a]);
  io.value(self.built_.layout.cell_size);
  io.value(self.built_.layout.stretch);
  io.value(self.built_.layout.far_distance);
  io.value(self.built_.layout.far_field);
  io.value(self.built_.layout.nested_margin);
  io.value(self.built_.has_plane);
  io.value(self.built_.plane.axis);
  io.value(self.built_.plane.coordinate);
  io.value(self.built_.reach);
  io.array(self.built_.points);
  io.array(self.vapour_field_);
  io.array(self.heat_field_);
  io.array(self.vapour_previous_);
  io.array(self.heat_previous_);
  io.value(self.steps_since_solve_);
  io.value(self.at_solve_.mass);
  io.value(self.at_solve_.difference);
  io.value(self.at_solve_.coldest);
  io.value(self.at_solve_.hottest);
  for (int a = 0; a < 3; ++a) io.value(self.at_solve_.lo[a]), io.value(self.at_solve_.hi[a]);
  io.value(self.info_.total_flux);
  io.value(self.info_.air_heat);
  io.value(self.info_.iterations);
  io.value(self.info_.air_cells);
  io.value(self.info_.interfaces);
  io.value(self.info_.solves);
  io.value(self.info_.grid_builds);
}

void DiffusionEvaporation::save_state(StateWriter& out) const {
  out.value(grid_.has_value());
  state_fields(out, *this);
}

void DiffusionEvaporation::restore_state(StateReader& in, const collision::ContactBackend* solids) {
  const bool has_grid = in.value<bool>();
  state_fields(in, *this);
  grid_.reset();
  if (has_grid) {
    // The same grid as the run had: its classification is a function of these and the solids;
    // the liquid is sampled afresh at every solve.
    if (built_.points.size() % 3 != 0) in.fail("liquid points of the vapour grid not in threes");
    std::vector<Vec3> points(built_.points.size() / 3);
    for (std::size_t i = 0; i < points.size(); ++i)
      points[i] = Vec3(built_.points[3 * i], built_.points[3 * i + 1], built_.points[3 * i + 2]);
    grid_.emplace(built_.core_lo, built_.core_hi, built_.layout, solids,
                  built_.has_plane ? std::optional<GridPlane>(built_.plane) : std::nullopt, points,
                  built_.reach);
    auto fits = [&](const std::vector<double>& f) {
      return f.empty() || f.size() == grid_->cell_count();
    };
    if (vapour_field_.size() != grid_->cell_count() || !fits(heat_field_) ||
        !fits(vapour_previous_) || !fits(heat_previous_)) {
      in.fail("a vapour field of another size than its grid");
    }
  }
}

DiffusionEvaporation::Liquid DiffusionEvaporation::liquid(const Model& model,
                                                          const Particles& p) const {
  Liquid l;
  if (p.size() == 0) return l;
  double heat = 0.0;
  l.lo = l.hi = p.position[0];
  l.coldest = l.hottest = p.temperature[0];
  for (std::size_t i = 0; i < p.size(); ++i) {
    l.mass += p.mass[i];
    heat += p.mass[i] * p.temperature[i];
    l.lo = l.lo.cwiseMin(p.position[i]), l.hi = l.hi.cwiseMax(p.position[i]);
    l.coldest = std::min(l.coldest, p.temperature[i]);
    l.hottest = std::max(l.hottest, p.temperature[i]);
  }
  const double t_air = model.heat.air_temperature;
  l.difference = water::saturation_concentration(heat / l.mass) -
                 model.heat.relative_humidity * water::saturation_concentration(t_air);
  return l;
}

// The field is quasi-steady: it follows the liquid, so it needs solving again only when the
// liquid has changed. The fixed interval alone either wastes solves on a drop at rest (the
// solve is most of the run's cost) or misses a drop that moves.
bool DiffusionEvaporation::solve_due(const Model& model, const Particles& p) const {
  if (!grid_ || steps_since_solve_ >= model.evaporation.vapour_refresh_steps) return true;
  if (p.size() == 0) return false;
  const double change = model.evaporation.vapour_refresh_change;
  const Liquid now = liquid(model, p);
  // The grid resolves the liquid to a cell: half of one is a move it sees (kRefreshMove).
  const double cell = model.evaporation.vapour_cell_size > 0.0 ? model.evaporation.vapour_cell_size
                                                               : model.fluid.particle_spacing;
  const double moved = std::max((now.lo - at_solve_.lo).cwiseAbs().maxCoeff(),
                                (now.hi - at_solve_.hi).cwiseAbs().maxCoeff());
  // A film's flux grows with its radius: a move of `change` of the extent changes it by about
  // as much as a change of `change` in the mass does.
  const double extent = (at_solve_.hi - at_solve_.lo).maxCoeff();
  // A particle's own surface concentration, not only the mean's: between solves each particle
  // keeps its flux and its air heat in watts, so one that has warmed or cooled on its own (a
  // satellite drop, a corner of a film) is no longer paid for and, left for the fixed
  // interval, runs away (heat_form physical: a satellite at 35 degC air heated from 25.5 to
  // 132 degC by a held condensing flux and air heat, docs/validation.md "Evaporative
  // cooling"). Its extremes stand for it: a local excursion moves one of them first. At the
  // paper's heat every temperature stays put and this never fires.
  const auto c_sat = water::saturation_concentration;
  const double tolerance = change * std::abs(at_solve_.difference);
  return std::abs(now.mass - at_solve_.mass) > change * at_solve_.mass ||
         std::abs(now.difference - at_solve_.difference) > tolerance ||
         std::abs(c_sat(now.hottest) - c_sat(at_solve_.hottest)) > tolerance ||
         std::abs(c_sat(now.coldest) - c_sat(at_solve_.coldest)) > tolerance ||
         moved > std::max(kRefreshMove * cell, change * extent);
}

DiffusionEvaporation::Step DiffusionEvaporation::advance(const Model& model, const SphConstants& k,
                                                         double dt, const NeighbourLists& nl,
                                                         Particles& p,
                                                         std::vector<std::uint8_t>& flags,
                                                         std::vector<double>& scratch) {
  Step out;
  ++steps_since_solve_;
  const double physical_dt = model.evaporation.time_scale * dt;
  mass_loss(p, physical_dt, loss_);
  if (model.evaporation.heat_form == HeatForm::physical) {
    out.heat = heat_.apply(model, k, loss_, physical_dt, nl, p, scratch);
  }
  out.mass = apply_mass_loss(loss_, removal_mass_, k.kernel, nl, p, flags);
  return out;
}

}  // namespace droplet
