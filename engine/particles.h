// Particle state: one array per field, all of the same length, index i = one particle.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "collision/contact.h"
#include "engine/model.h"

namespace droplet {

class StateReader;
class StateWriter;

// The triangles near each particle (collision::TriangleCandidates, 68 bytes), stored only for
// the particles that have some: most particles of a large drop are far from every surface, and
// one array of candidates for all was a tenth of the memory of a step. A particle without a
// slot has none (count 0). Which slot a particle has is no part of the state: a checkpoint
// writes the candidates in particle order, as one array.
class CandidateStore {
 public:
  std::size_t size() const { return slot_.size(); }
  // The candidates of particle i (count 0 if it has none stored).
  const collision::TriangleCandidates& operator[](std::size_t i) const {
    return slot_[i] < 0 ? kNone : pool_[static_cast<std::size_t>(slot_[i])];
  }
  // Those of i to be updated in place, null if it has no slot: thread-safe for distinct i.
  collision::TriangleCandidates* stored(std::size_t i) {
    return slot_[i] < 0 ? nullptr : &pool_[static_cast<std::size_t>(slot_[i])];
  }
  // Sets i's candidates: a slot for some, none for count 0. Not thread-safe (takes a slot).
  void set(std::size_t i, const collision::TriangleCandidates& c);
  void clear(std::size_t i);   // no candidates; not thread-safe
  void resize(std::size_t n);  // new particles have none
  void reserve(std::size_t n) { slot_.reserve(n); }
  // Keeps particles source[0], source[1], ... as 0, 1, ... (Particles::erase_if).
  void keep(std::span<const std::size_t> source);
  // How many particles have a slot.
  std::size_t stored_count() const { return pool_.size() - free_.size(); }

  void save(StateWriter& out) const;  // the bytes of StateWriter::array of size() candidates
  void restore(StateReader& in);

 private:
  static const collision::TriangleCandidates kNone;
  std::vector<std::int32_t> slot_;  // per particle: its slot in pool_, -1 for none
  std::vector<collision::TriangleCandidates> pool_;
  std::vector<std::int32_t> free_;  // slots of pool_ no particle has
};

struct Particles {
  std::vector<Vec3> position;       // m
  std::vector<Vec3> velocity;       // m/s
  std::vector<Vec3> acceleration;   // m/s^2, all forces of the last force pass
  std::vector<double> density;      // kg/m^3, SPH sum plus the wall's share
  std::vector<double> pressure;     // Pa, Tait equation of state
  std::vector<double> temperature;  // degC
  std::vector<double> mass;         // kg; rho_0 dx^3 when seeded (lattice_particle_mass)
  // kg/s of physical time: vapour leaving this particle, from the last solve of the vapour
  // field (EvaporationForm::diffusion; 0 otherwise)
  std::vector<double> vapour_flux;
  std::vector<double> air_heat;      // W: heat the still air conducts into it (same solve)
  std::vector<int> neighbour_count;  // N_i: other fluid particles within the kernel support
  std::vector<double>
      wall_neighbours;                // lattice neighbours the solid stands in for (docs/model.md)
  std::vector<double> wall_distance;  // m, signed distance to the nearest surface (+inf: none near)
  std::vector<Vec3> wall_normal;      // unit, from that surface towards the particle
  std::vector<int> wall_surface;      // index of that surface, -1 if none within reach
  std::vector<std::uint8_t> in_contact;  // 1 while touching a solid surface (gets Q_is)
  std::vector<Vec3> tension;  // N, Abe's raw force F_i (before the per-drop net-force removal)
  // kg/s, the contact-line friction coefficient spread onto this particle from the contact line
  // near it (DragParams::contact_line_friction; 0 without it)
  std::vector<double> line_friction;
  // kg/m^3, the liquid's share of the density carried by the continuity equation
  // (FluidParams::density_form continuity; the wall's share is added to it each step)
  std::vector<double> fluid_density;
  std::vector<int> drop_label;    // connected drop the particle belongs to (0..drops-1)
  std::vector<std::uint32_t> id;  // stable id, survives erasure
  // The triangles near where a particle was when they were last looked up (collision/contact.h):
  // reused until it has moved farther from that anchor than the look-up's skin.
  std::vector<Vec3> probe_anchor;  // m
  // Not an array, so not in for_each_field's list: resize, erase_if and checkpoints take it
  // after the list (a new particle has none).
  CandidateStore probe_candidates;

  std::uint32_t next_id = 0;  // id the next added particle gets

  // Arrays only some models read, left empty by the others: vapour_flux and air_heat with
  // evaporation by diffusion, line_friction with a contact-line friction (24 bytes a particle
  // otherwise). An array not stored stands for every particle having its fresh value (0), and
  // is written so to frames (for_each_frame_field). All are stored until use() says otherwise.
  struct InUse {
    bool vapour = true;         // vapour_flux, air_heat
    bool line_friction = true;  // line_friction
    bool continuity = true;     // fluid_density
  };
  InUse in_use;
  // Stores the arrays `use` names (fresh for every particle) and empties the others.
  void use(const InUse& use);

  std::size_t size() const { return position.size(); }
  // New particles get each field's fresh value (for_each_field below).
  void resize(std::size_t n);
  // Room for n particles in every array, so that adding them one by one does not grow each
  // array by doubling (the freed smaller copies stay resident in the heap).
  void reserve(std::size_t n);
  // Appends one particle with the given position, velocity, temperature and mass, the next id,
  // and every other field fresh.
  void add(const Vec3& x, const Vec3& v, double temperature_c, double mass_kg);
  // Removes every particle whose flag is set, keeping the order of the rest (all fields in step).
  // Returns how many were removed.
  std::size_t erase_if(std::span<const std::uint8_t> remove);
  // Every array of for_each_field, in its order, and next_id, for a checkpoint
  // (engine/state_io.h): a field added to that list is saved and restored with no more code.
  void save(StateWriter& out) const;
  void restore(StateReader& in);  // throws StateError for arrays of another layout or length
};

// The arrays a model uses (Particles::use): only evaporation by diffusion writes and reads
// vapour_flux and air_heat, only a contact-line friction line_friction (apply_sato_drag).
Particles::InUse arrays_used(const Model& model);

// Where a particle array goes in an output frame (io/frame_io.h writes and reads them).
enum class InFrames : std::uint8_t {
  no,          // a cache or what every step makes anew: not written; read back fresh
  point_data,  // a <PointData> array of its name
  points,      // the frame's <Points> (position)
};

// What the list in for_each_field says of one per-particle array.
struct ParticleField {
  const char* name;  // in frames, droplet export, `render --color-by`, the Python module's field()
  const char* unit;  // "" = none; also the unit of the colour bar's title
  InFrames frames;
  // +infinity in memory is written to frames as -1 (kFarFromWalls, io/frame_io.h), so that every
  // number in a frame is finite (wall_distance where no surface is within reach).
  bool far_as_minus_one = false;
  // false: the model does not use it and the array is empty, every particle has its fresh value
  // (Particles::use).
  bool stored = true;
  bool coordinates() const { return frames == InFrames::points; }
};

// Calls f(field, array, fresh) for every per-particle array of `p` (Particles or const
// Particles), with the value a new particle starts with. The one list of particle fields:
// resize, add, erase_if and checkpoints (engine/particles.cpp), the frames written and read back
// and droplet export (io/frame_io.h for_each_frame_field), `render --color-by` (cli/render.cpp),
// the Python module's field() and docs/architecture.md's table of fields go through it, in its
// order. A new field is its array in Particles and one line here (docs/architecture.md). An
// array the model does not use (ParticleField::stored false) is empty.
template <class P, class F>
void for_each_field(P& p, F&& f) {
  using enum InFrames;
  const Vec3 zero = Vec3::Zero();
  const double none_near = std::numeric_limits<double>::infinity();
  // In frames, in the frames' order (the points last).
  f(ParticleField{"temperature", "degC", point_data}, p.temperature, 0.0);
  f(ParticleField{"velocity", "m/s", point_data}, p.velocity, zero);
  f(ParticleField{"density", "kg/m^3", point_data}, p.density, 0.0);
  f(ParticleField{"pressure", "Pa", point_data}, p.pressure, 0.0);
  f(ParticleField{"neighbour_count", "N_i", point_data}, p.neighbour_count, 0);
  f(ParticleField{"wall_neighbours", "lattice sites", point_data}, p.wall_neighbours, 0.0);
  f(ParticleField{"wall_distance", "m", point_data, true}, p.wall_distance, none_near);
  f(ParticleField{"wall_normal", "", point_data}, p.wall_normal, zero);
  f(ParticleField{"wall_surface", "index", point_data}, p.wall_surface, -1);
  f(ParticleField{"in_contact", "0/1", point_data}, p.in_contact, std::uint8_t{0});
  f(ParticleField{"tension", "N", point_data}, p.tension, zero);
  f(ParticleField{"drop_label", "label", point_data}, p.drop_label, 0);
  f(ParticleField{"id", "id", point_data}, p.id, std::uint32_t{0});  // add() numbers them
  f(ParticleField{"mass", "kg", point_data}, p.mass, 0.0);
  f(ParticleField{"vapour_flux", "kg/s", point_data, false, p.in_use.vapour}, p.vapour_flux, 0.0);
  f(ParticleField{"air_heat", "W", point_data, false, p.in_use.vapour}, p.air_heat, 0.0);
  f(ParticleField{"line_friction", "kg/s", point_data, false, p.in_use.line_friction},
    p.line_friction, 0.0);
  f(ParticleField{"position", "m", points}, p.position, zero);
  // Not in frames: every force pass makes the acceleration anew, and the probe cache is looked
  // up afresh where it is fresh.
  f(ParticleField{"acceleration", "m/s^2", no}, p.acceleration, zero);
  // Not in frames: a resumed run reads it from the checkpoint (0 until the first step sets it).
  f(ParticleField{"fluid_density", "kg/m^3", no, false, p.in_use.continuity}, p.fluid_density, 0.0);
  // Far from everywhere, so that the first contact stage looks its triangles up.
  f(ParticleField{"probe_anchor", "m", no}, p.probe_anchor,
    Vec3(Vec3::Constant(std::numeric_limits<double>::max())));
  // (probe_candidates, a CandidateStore, follows the list in Particles' own functions.)
}

}  // namespace droplet
