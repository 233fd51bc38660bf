// Physics regression runs of the whole step: a drop at rest on a level plate, a drop sliding
// down a slope, evaporation in warm air, and determinism.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "engine/measure.h"
#include "engine/neighbour_grid.h"
#include "scenes/scene.h"
#include "setup/setup.h"

namespace droplet {
namespace {

// A 1 mm drop at R/5 resolution (about 500 particles) keeps each run to seconds.
constexpr double kRadius = 1.0e-3;
constexpr double kSpacing = 2.0e-4;

// The plate (10 cm long) and the domain hold a drop sliding freely for 0.1 s (2.5 cm).
std::string plate_scene(double slope_deg, double end_time) {
  // The drop starts resting on the plate: its centre R + dx/2 above it along the normal.
  const double a = slope_deg * std::numbers::pi / 180.0;
  const double lift = kRadius + 0.5 * kSpacing;
  return "name: test\n"
         "time: { end: " +
         std::to_string(end_time) +
         ", output_interval: 0.1 }\n"
         "domain: { min: [-0.06, -0.03, -0.04], max: [0.06, 0.03, 0.04] }\n"
         "fluid: { particle_spacing: " +
         std::to_string(kSpacing) +
         " }\n"
         // The threshold ramp: with the paper's hard switch this drop (about 30 deg) spreads
         // into a film and tears within 1 s for some last-bit changes of the run (measured: at
         // cfl 0.2501 instead of 0.25, 93 of 515 particles left the plate by 0.8 s), so a test
         // with it would pass or fail by chance (docs/validation.md, "Contact angle against c").
         "model: { tension_c: 1.0e-5, tension_threshold_ramp: 15, remove_net_tension: true,\n"
         "         evaporation_temperature: 100 }\n"
         "drops:\n"
         "  - { radius: " +
         std::to_string(kRadius) + ", position: [" + std::to_string(lift * std::sin(a)) + ", 0, " +
         std::to_string(lift * std::cos(a)) +
         "], temperature: 20 }\n"
         "surfaces:\n"
         "  - { slope_deg: " +
         std::to_string(slope_deg) +
         ", length: 0.1, width: 0.02 }\n"
         "air: { temperature: 20 }\n";
}

double lowest_signed_distance(const Simulation& sim) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Vec3& x : sim.particles().position) {
    const auto probe = sim.solids()->probe(x, 1.0);
    lowest = std::min(lowest, probe.surface < 0 ? 1.0 : probe.signed_distance);
  }
  return lowest;
}

Vec3 centroid(const Particles& p) {
  Vec3 c = Vec3::Zero();
  for (const Vec3& x : p.position) c += x;
  return c / static_cast<double>(p.size());
}

void run_until(Simulation& sim, double end_time) {
  while (sim.time() < end_time) sim.step();
}

TEST(SimulationPhysics, DropOnLevelPlateStaysOnItAndDoesNotWander) {
  const scenes::Scene scene = scenes::parse_scene(plate_scene(0.0, 1.0), "level.yaml");
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const Vec3 start = centroid(sim.particles());
  run_until(sim, 1.0);
  // No particle below the plate: every particle stays on the front side.
  EXPECT_GT(lowest_signed_distance(sim), 0.0);
  const Vec3 drift = centroid(sim.particles()) - start;
  EXPECT_LT(std::hypot(drift.x(), drift.y()), 0.1 * kRadius) << "drift " << drift.transpose();
  EXPECT_GT(sim.particles().size(), 0u);
  std::size_t touching = 0;
  for (auto c : sim.particles().in_contact) touching += c;
  EXPECT_GT(touching, 10u);  // it sits on the plate rather than hovering
}

TEST(SimulationPhysics, ConservativeCohesionHoldsADropStillAtAHydrophobicAngle) {
  // The pairwise cohesion (model.tension_form: conservative) with the energy-consistent wall
  // push (fluid.wall_pressure: consistent), at an angle above 95 deg, where the paper's force
  // lifts a drop off or makes it jitter (docs/validation.md). At rest means: the drop keeps
  // touching the plate, keeps its shape and place, and the kinetic energy of its particles
  // stays small against the drop's weight times its radius, m g R. The bound, 0.5 %, lies
  // below the 2 % the same cohesion reaches with the mirror wall push and far below the
  // 15-19 % (peaks) of the paper's force with the threshold ramp at 124-138 deg; measured here,
  // the jitter is about 1e-6 of m g R (mean particle speed 0.1 mm/s, docs/validation.md).
  const std::string yaml =
      "time: { end: 0.2, output_interval: 0.02 }\n"
      "domain: { min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.02] }\n"
      "fluid: { particle_spacing: 2.0e-4, wall_pressure: consistent }\n"
      "model: { tension_form: conservative, tension_c: 7.0e-4, tension_wall_adhesion: 0.3,\n"
      "         evaporation_temperature: 100 }\n"
      "air: { temperature: 20 }\n"
      "drops: [ { radius: 1.0e-3, position: [0, 0, 1.1e-3], temperature: 20 } ]\n"
      "surfaces: [ { slope_deg: 0, length: 0.03, width: 0.03, temperature: 20 } ]\n";
  BuiltScene built = build_scene(scenes::parse_scene(yaml, "conservative.yaml"));
  Simulation& sim = *built.simulation;
  const MeasureSettings settings = measure_settings(sim.model(), sim.constants());
  const std::size_t initial = sim.particles().size();
  const double mass = sim.constants().particle_mass;
  const double weight_times_radius = mass * initial * 9.81 * kRadius;
  run_until(sim, 0.1);  // settled by 0.08 s in the validation runs
  const Vec3 settled = centroid(sim.particles());
  std::vector<double> angles;
  for (double t = 0.12; t <= 0.2001; t += 0.02) {
    run_until(sim, t);
    const Particles& p = sim.particles();
    ASSERT_EQ(p.size(), initial);
    double kinetic = 0.0;
    for (const Vec3& v : p.velocity) kinetic += 0.5 * mass * v.squaredNorm();
    EXPECT_LT(kinetic, 0.005 * weight_times_radius) << "t = " << t;
    const DropMeasures d = measure_drop(p, settings);
    EXPECT_EQ(d.drops, 1);
    EXPECT_GT(d.contact_particles, 10u) << "t = " << t;  // sits on the plate, not above it
    angles.push_back(d.contact_angle_deg);
  }
  const double mean = std::accumulate(angles.begin(), angles.end(), 0.0) / angles.size();
  EXPECT_GT(mean, 95.0);
  // The shape holds: every frame within 1 deg of the mean (the paper's force at these angles
  // scatters by 0.7-2.5 deg in standard error alone).
  for (double a : angles) EXPECT_NEAR(a, mean, 1.0);
  const Vec3 drift = centroid(sim.particles()) - settled;
  EXPECT_LT(std::hypot(drift.x(), drift.y()), 0.1 * kSpacing) << "drift " << drift.transpose();
}

TEST(SimulationPhysics, DropOnThirtyDegreeSlopeMovesDownTheSlope) {
  const scenes::Scene scene = scenes::parse_scene(plate_scene(30.0, 0.1), "slope.yaml");
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const Vec3 start = centroid(sim.particles());
  const std::size_t initial = sim.particles().size();
  run_until(sim, 0.1);
  ASSERT_EQ(sim.particles().size(), initial) << "particles left the plate";
  const double a = 30.0 * std::numbers::pi / 180.0;
  const Vec3 downhill(std::cos(a), 0.0, -std::sin(a));
  const double travelled = (centroid(sim.particles()) - start).dot(downhill);
  // Gravity along the slope is g sin 30 = 4.9 m/s^2: sliding freely the drop would cover
  // 25 mm in 0.1 s. Viscosity and wall friction slow it, but a drop that moves at all covers
  // more than one radius; one that is stuck or sliding sideways does not.
  EXPECT_GT(travelled, kRadius);
  EXPECT_GT(lowest_signed_distance(sim), 0.0);
}

TEST(SimulationPhysics, DropInWarmAirEvaporatesFromItsSurfaceUntilNoneIsLeft) {
  // No solid and no gravity: a free drop heated by air only.
  const std::string yaml =
      "time: { end: 100, output_interval: 1 }\n"
      "fluid: { particle_spacing: 2.0e-4, gravity: [0, 0, 0] }\n"
      "model: { tension_c: 1.0e-5, remove_net_tension: true, evaporation_temperature: 30,\n"
      "         heat_time_scale: 200 }\n"
      "air: { temperature: 40 }\n"
      "drops: [ { radius: 1.0e-3, temperature: 20 } ]\n"
      "surfaces: []\n";
  const scenes::Scene scene = scenes::parse_scene(yaml, "warm_air.yaml");
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const std::size_t initial = sim.particles().size();
  const int threshold = sim.constants().neighbour_threshold;
  bool first_checked = false;
  while (sim.particles().size() > 0 && sim.time() < 100.0) {
    // Exposure before the step, by id.
    std::map<std::uint32_t, bool> exposed;
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      exposed[p.id[i]] = p.neighbour_count[i] + p.wall_neighbours(i) < threshold;
    }
    sim.step();
    ASSERT_EQ(sim.particles().size() + sim.evaporated() + sim.left_domain(), initial);
    if (!first_checked && sim.evaporated() > 0) {
      first_checked = true;
      std::set<std::uint32_t> alive(sim.particles().id.begin(), sim.particles().id.end());
      for (const auto& [id, was_exposed] : exposed) {
        if (!alive.count(id)) {
          EXPECT_TRUE(was_exposed) << "particle " << id << " went first";
        }
      }
    }
  }
  EXPECT_TRUE(first_checked);
  EXPECT_EQ(sim.particles().size(), 0u);
  EXPECT_EQ(sim.evaporated(), initial);
}

std::vector<double> state_after(int threads, int steps,
                                scenes::CollisionBackend backend = scenes::CollisionBackend::fcl,
                                double contact_line_friction = 0.0) {
  omp_set_num_threads(threads);
  scenes::Scene scene = scenes::parse_scene(plate_scene(30.0, 1.0), "det.yaml");
  scene.collision.backend = backend;
  scene.model.drag.contact_line_friction = contact_line_friction;
  BuiltScene built = build_scene(scene);
  for (int s = 0; s < steps; ++s) built.simulation->step();
  std::vector<double> state;
  const Particles& p = built.simulation->particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    state.insert(state.end(),
                 {p.position[i].x(), p.position[i].y(), p.position[i].z(), p.velocity[i].x(),
                  p.velocity[i].y(), p.velocity[i].z(), p.temperature[i], p.density[i]});
  }
  state.push_back(built.simulation->time());
  return state;
}

// Verlet lists (fluid.neighbour_skin): after every step the lists hold exactly the pairs within
// the kernel support, as a fresh grid build finds them, while the drop slides, is pushed out of
// the plate, and loses particles to evaporation (which renumbers the rest).
// Single particles on a level plate at z = 0 (open, 10 mm square), far apart (1.5 mm > 2h) so
// that each sees only the plate: contact classification and push-out (docs/model.md section
// 6) and Step 6, one step at a time. Gravity is off: nothing but the contact moves them.
struct PlateParticles {
  Model model;
  Particles particles;
  PlateParticles() {
    model.fluid.gravity = Vec3::Zero();
    model.surfaces = {SurfaceMaterial{}};
    model.heat.air_temperature = 20.0;
  }
  double dx() const { return model.fluid.particle_spacing; }
  std::size_t add(double height, const Vec3& velocity) {
    // Over the plate, 1.5 mm from the last particle (up to six of them).
    particles.add(Vec3(-3.7e-3 + 1.5e-3 * static_cast<double>(particles.size()), 0.6e-3, height),
                  velocity, 20.0, lattice_particle_mass(model.fluid));
    return particles.size() - 1;
  }
  Simulation make(int threads = 0) {
    std::vector<collision::TriangleMesh> plate{
        collision::make_slope_plate(0, 0.01, 0.01, Vec3::Zero(), 4)};
    return Simulation(model, collision::make_fcl_backend(std::move(plate)), particles, 2e-3,
                      threads);
  }
};

// The thread count is the Simulation's own (build_scene passes scene.threads): its constructor
// and steps leave the caller's OpenMP count as it was, whichever count they run with. Each
// stage has its timer: the drag's apart from the integration's, the time step's and the
// checks' (domain, state) of their own.
TEST(SimulationStep, KeepsTheCallersThreadCountAndTimesTheDragApart) {
  PlateParticles set;
  set.add(0.75 * set.dx(), Vec3(0.2, -0.1, 0));
  set.add(3e-3, Vec3(0, 0, -0.1));
  const int before = omp_get_max_threads();
  omp_set_num_threads(3);
  for (const int threads : {0, 1, 2}) {
    Simulation sim = set.make(threads);
    EXPECT_EQ(sim.threads(), threads);
    sim.step();
    EXPECT_EQ(omp_get_max_threads(), 3) << threads;
    EXPECT_GT(sim.profile().drag, 0.0);
    EXPECT_GT(sim.profile().integrate, 0.0);
    EXPECT_GT(sim.profile().time_step, 0.0);
    EXPECT_GT(sim.profile().checks, 0.0);
  }
  omp_set_num_threads(before);
}

// Push-out: a particle closer than dx/2 goes to dx/2 along the normal and loses its inward
// normal velocity (keeping restitution e of it: v_n -> -e v_n); one at exactly dx/2 is not
// pushed (the test is d < dx/2). Contact: d < dx, so exactly dx does not touch.
TEST(SimulationStep, PushOutToHalfASpacingAndContactCloserThanOneSpacing) {
  for (double e : {0.0, 0.5}) {
    PlateParticles set;
    set.model.surfaces[0].restitution = e;
    const double dx = set.dx();
    const std::size_t pushed = set.add(0.3 * dx, Vec3(0.1, 0, -0.2));
    const std::size_t leaving = set.add(0.2 * dx, Vec3(0, 0.1, 0.3));  // moving away already
    const std::size_t at_radius = set.add(0.5 * dx, Vec3(0, 0, -0.2));
    const std::size_t at_contact = set.add(dx, Vec3::Zero());
    const std::size_t inside_contact = set.add(std::nextafter(dx, 0.0), Vec3::Zero());
    const std::size_t free = set.add(1.2 * dx, Vec3::Zero());
    const Simulation sim = set.make();  // the constructor's contact stage
    const Particles& p = sim.particles();
    EXPECT_NEAR(p.position[pushed].z(), 0.5 * dx, 1e-15);
    EXPECT_EQ(p.wall_distance(pushed), 0.5 * dx);
    EXPECT_NEAR((p.velocity[pushed] - Vec3(0.1, 0, 0.2 * e)).norm(), 0.0, 1e-15) << "e = " << e;
    EXPECT_NEAR(p.position[leaving].z(), 0.5 * dx, 1e-15);
    EXPECT_EQ(p.velocity[leaving], Vec3(0, 0.1, 0.3));  // outward: kept
    EXPECT_EQ(p.position[at_radius].z(), 0.5 * dx);
    EXPECT_EQ(p.velocity[at_radius], Vec3(0, 0, -0.2));  // not closer than dx/2: untouched
    EXPECT_EQ(p.wall_distance(at_contact), dx);
    for (std::size_t i : {pushed, leaving, at_radius, inside_contact})
      EXPECT_EQ(p.in_contact[i], 1) << i;
    for (std::size_t i : {at_contact, free}) EXPECT_EQ(p.in_contact[i], 0) << i;
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_EQ(p.wall_surface(i), 0);
      EXPECT_NEAR((p.wall_normal(i) - Vec3::UnitZ()).norm(), 0.0, 1e-12);
    }
  }
}

// Friction on a touching particle, implicit: v_t <- v_t / (1 + friction dt) over one step.
TEST(SimulationStep, FrictionDividesTheTangentialSpeedByOnePlusRateTimesStep) {
  PlateParticles set;
  set.model.surfaces[0].friction = 5000.0;  // 1/s: friction dt about 0.3
  const std::size_t touching = set.add(0.75 * set.dx(), Vec3(0.2, -0.1, 0));
  const std::size_t above = set.add(1.5 * set.dx(), Vec3(0.2, -0.1, 0));
  Simulation sim = set.make();
  sim.step();
  const double dt = sim.last_time_step();
  ASSERT_GT(5000.0 * dt, 0.1);
  const Particles& p = sim.particles();
  EXPECT_NEAR((p.velocity[touching] - Vec3(0.2, -0.1, 0) / (1.0 + 5000.0 * dt)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((p.velocity[above] - Vec3(0.2, -0.1, 0)).norm(), 0.0, 1e-12);
}

// Step 6: a particle that reaches the evaporation temperature is erased in that same step,
// even when it is the only one; the others stay.
TEST(SimulationStep, ParticleReachingTheEvaporationTemperatureIsErasedInItsStep) {
  PlateParticles set;
  set.model.heat.air_temperature = 90.0;
  set.model.heat.evaporation_temperature = 30.0;
  set.model.heat.heat_time_scale = 2000.0;  // a few degrees a step for a lone particle
  set.model.surfaces[0].conductivity_l = 0.0;
  set.add(3e-3, Vec3::Zero());  // clear of the plate's reach
  set.particles.temperature[0] = 29.9;
  set.add(3e-3, Vec3::Zero());
  set.particles.temperature[1] = 20.0;
  Simulation sim = set.make();
  const std::uint32_t cool = sim.particles().id[1];
  sim.step();
  ASSERT_GT(0.601 * 60.0 * 2000.0 * sim.last_time_step(), 0.2);  // enough to pass 30 degC
  EXPECT_EQ(sim.evaporated(), 1u);
  ASSERT_EQ(sim.particles().size(), 1u);
  EXPECT_EQ(sim.particles().id[0], cool);
  EXPECT_LT(sim.particles().temperature[0], 30.0);
}

// fluid.neighbour_lists: compact stores the same lists in one byte a neighbour: the run gives
// the same bits as with indices, step by step, through rebuilds and erasures by evaporation.
TEST(SimulationNeighbours, CompactListsGiveTheSameBitsAsIndices) {
  auto make = [](const char* form) {
    return build_scene(scenes::parse_scene(plate_scene(30.0, 1.0), "slope.yaml",
                                           {{"fluid.neighbour_lists", form},
                                            {"air.temperature", "90"},
                                            {"model.evaporation_temperature", "20.3"},
                                            {"model.heat_time_scale", "30"}}));
  };
  BuiltScene indexed = make("indices"), compact = make("compact");
  Simulation &a = *indexed.simulation, &b = *compact.simulation;
  ASSERT_FALSE(a.neighbours().compact);
  ASSERT_TRUE(b.neighbours().compact);
  int step = 0;
  for (; step < 600 && (b.evaporated() < 3 || step < 100); ++step) {
    a.step();
    b.step();
    ASSERT_EQ(a.particles().position, b.particles().position) << "step " << step;
    ASSERT_EQ(a.particles().velocity, b.particles().velocity) << "step " << step;
    ASSERT_EQ(a.particles().density, b.particles().density) << "step " << step;
    ASSERT_EQ(a.particles().temperature, b.particles().temperature) << "step " << step;
    ASSERT_EQ(a.neighbours().joined(), b.neighbours().joined()) << "step " << step;
  }
  EXPECT_GE(b.evaporated(), 3u) << step << " steps";
  EXPECT_GT(b.neighbour_builds(), 2);
}

TEST(SimulationNeighbours, VerletListsHoldExactlyThePairsWithinTheSupportAtEveryStep) {
  const scenes::Scene scene = scenes::parse_scene(plate_scene(30.0, 1.0), "slope.yaml",
                                                  {{"fluid.neighbour_skin", "0.1"},
                                                   {"air.temperature", "90"},
                                                   {"model.evaporation_temperature", "20.3"},
                                                   {"model.heat_time_scale", "30"}});
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const double support = sim.constants().kernel.support();
  auto as_sets = [](const NeighbourLists& nl, std::size_t n) {
    std::vector<std::vector<std::uint32_t>> sets(n);
    for (std::size_t i = 0; i < n; ++i) {
      sets[i].assign(nl.of(i).begin(), nl.of(i).end());
      std::sort(sets[i].begin(), sets[i].end());
    }
    return sets;
  };
  constexpr int kSteps = 400;
  int compared = 0;
  for (int step = 0; step < kSteps; ++step) {
    const std::size_t evaporated = sim.evaporated();
    sim.step();
    // Evaporation comes last in a step and renumbers the particles: the lists of that step
    // (any skin) then belong to the numbering before it, until the next step lists again.
    if (sim.evaporated() != evaporated) continue;
    ++compared;
    const std::vector<Vec3>& x = sim.particles().position;
    NeighbourLists fresh;
    NeighbourGrid().build(x, support, fresh);
    ASSERT_EQ(as_sets(sim.neighbours(), x.size()), as_sets(fresh, x.size())) << "step " << step;
  }
  // The lists were reused, and rebuilt: after erasures, and as the particles moved.
  EXPECT_GT(compared, kSteps / 2);
  EXPECT_GT(sim.evaporated(), 0u);
  EXPECT_LT(sim.neighbour_builds(), kSteps / 2);
  EXPECT_GT(sim.neighbour_builds(), 2);
}

TEST(SimulationDeterminism, SameThreadCountGivesIdenticalState) {
  const int threads = std::max(2, omp_get_num_procs());
  EXPECT_EQ(state_after(threads, 300), state_after(threads, 300));
}

TEST(SimulationDeterminism, FclAndBulletGiveIdenticalState) {
  // Both backends share the exact closest-point code and break exact ties the same way; they
  // differ only in how they find the candidate triangles, so a whole run must agree bit for bit.
  EXPECT_EQ(state_after(2, 300, scenes::CollisionBackend::fcl),
            state_after(2, 300, scenes::CollisionBackend::bullet));
}

TEST(SimulationDeterminism, OneAndTwoThreadsGiveIdenticalState) {
  // Every sum runs over a particle's own neighbours in a fixed order, so the thread count
  // cannot change the result.
  EXPECT_EQ(state_after(1, 200), state_after(2, 200));
}

TEST(SimulationDeterminism, ContactLineFrictionIsTheSameOnOneAndTwoThreads) {
  // The friction is spread by a gather over each particle's own neighbour list.
  const auto one = state_after(1, 200, scenes::CollisionBackend::fcl, 1.0);
  EXPECT_EQ(one, state_after(2, 200, scenes::CollisionBackend::fcl, 1.0));
  EXPECT_NE(one, state_after(1, 200));  // and it does act
}

// Per-surface wettability on the committed two-material plate: the drop beads up when it runs
// from the steel onto the PTFE, whose tension_c is 3x the model's (scenes/two_materials.yaml).
// Measured: cap angle 46-64 deg at 0.05-0.08 s on the steel, 58-150 deg (mean 99) at 0.09-0.16 s
// on the PTFE, against 31-38 deg there with the model's c. Margin: the PTFE mean must be 20 deg
// above the steel mean (half the measured gap).
TEST(SimulationModel, DropBeadsUpOnTheLessWettableMaterial) {
  omp_set_num_threads(1);
  scenes::Scene scene =
      scenes::load_scene(std::string(DROPLET_SOURCE_DIR) + "/scenes/two_materials.yaml");
  scene.model.heat.evaporation_temperature = 100.0;
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const MeasureSettings settings = measure_settings(sim.model(), sim.constants());
  double steel = 0.0, ptfe = 0.0;
  int n_steel = 0, n_ptfe = 0;
  for (double t = 0.05; t <= 0.155; t += 0.01) {
    while (sim.time() < t) sim.step();
    const DropMeasures d = measure_drop(sim.particles(), settings);
    if (!std::isfinite(d.contact_angle_deg)) continue;
    const double x = centroid(sim.particles()).x();
    if (x < -1.0e-3) steel += d.contact_angle_deg, ++n_steel;
    if (x > 1.0e-3) ptfe += d.contact_angle_deg, ++n_ptfe;
  }
  ASSERT_GE(n_steel, 2);
  ASSERT_GE(n_ptfe, 4);
  EXPECT_GT(ptfe / n_ptfe, steel / n_steel + 20.0)
      << "steel " << steel / n_steel << " deg, ptfe " << ptfe / n_ptfe << " deg";
}

TEST(SimulationModel, TensionPerLengthIsCTimesTheSpacing) {
  // model.tension_c_per_length = s gives c = s * dx in newtons, whatever tension_c says.
  const double per_length = 0.1;  // N/m
  scenes::Scene scene = scenes::parse_scene(plate_scene(0.0, 0.01), "level.yaml");
  scene.model.tension.c = 1.0;  // ignored
  scene.model.tension.c_per_length = per_length;
  const BuiltScene built = build_scene(scene);
  EXPECT_DOUBLE_EQ(built.simulation->model().tension.c, per_length * kSpacing);
  EXPECT_EQ(built.simulation->model().tension.c_per_length, 0.0);
}

// Issue 18: model.tension_c = 1 sent every particle of the default drop out of the domain at
// 19 m/s and the run exited 0. A particle faster than the physical bound (5 x the speed start
// speeds, a fall across the domain and capillary energy can give) is a blow-up that names the
// particle, where and when, inside the domain and when it leaves it.
TEST(SimulationBlowUp, FasterThanThePhysicalBoundIsABlowUpNamingWhereAndWhen) {
  const scenes::Scene scene =
      scenes::default_scene(scenes::parse_overrides({"fluid.particle_spacing=5e-4"}));
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const double bound = sim.speed_bound();
  // 5 sqrt(2 |g| D + 12 sigma / (rho dx)) for the default domain (diagonal D) and dx = 0.5 mm.
  const double diagonal = (scene.model.domain_max - scene.model.domain_min).norm();
  EXPECT_NEAR(bound, 5.0 * std::sqrt(2.0 * 9.81 * diagonal + 12.0 * 7.28e-5 / 5e-4), 1e-9);
  ASSERT_LT(bound, 10.0 * sim.constants().sound_speed);
  sim.particles_for_testing().velocity[3] = Vec3(2.0 * bound, 0.0, 0.0);
  try {
    sim.step();
    ADD_FAILURE() << "a particle at twice the bound went on";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("simulation blew up at t = "), std::string::npos) << what;
    EXPECT_NE(what.find("has velocity = "), std::string::npos) << what;
    EXPECT_NE(what.find("the physical bound"), std::string::npos) << what;
  }

  // The same speed on the way out of the domain: not a drop sliding off, debris.
  BuiltScene again = build_scene(scene);
  Particles& p = again.simulation->particles_for_testing();
  p.position[3].x() = again.simulation->model().domain_max.x() - 1e-6;
  p.velocity[3] = Vec3(2.0 * bound, 0.0, 0.0);
  try {
    again.simulation->step();
    ADD_FAILURE() << "a particle leaving at twice the bound went unnoticed";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(" left the domain at ("), std::string::npos) << what;
    EXPECT_NE(what.find("1 of "), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace droplet
