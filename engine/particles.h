// Particle state: one array per field, all of the same length, index i = one particle.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "collision/contact.h"
#include "engine/model.h"

namespace droplet {

class StateReader;
class StateWriter;

// What a particle knows of the nearest surface within the kernel support, from the last
// contact stage (Simulation::resolve_contacts) and the density pass (neighbours).
struct WallRecord {
  // m, signed distance to the nearest surface (+inf: none near)
  double distance = std::numeric_limits<double>::infinity();
  Vec3 normal = Vec3::Zero();  // unit, from that surface towards the particle
  int surface = -1;            // index of that surface, -1 if none within reach
  double neighbours = 0.0;     // lattice neighbours the solid stands in for (docs/model.md)
};

// What a particle near a surface keeps, stored only for those (NearSurface): the triangles near
// it (collision::TriangleCandidates, collision/contact.h) and where they were looked up, and
// its WallRecord.
struct NearSurfaceEntry {
  collision::TriangleCandidates candidates;
  // m: where the candidates were looked up, reused until it has moved farther from there than
  // the look-up's skin.
  Vec3 anchor = Vec3::Constant(std::numeric_limits<double>::infinity());
  WallRecord wall;
};

// The per-particle state of the contact stage, stored in full only for the particles near a
// surface: most particles of a large drop are far from every surface, and arrays of it for all
// (candidates 68 B, anchor 24 B, wall record 44 B) were a third of the memory of a step. A
// particle gets a slot when its look-up finds triangles in reach, and keeps it while it has
// some or while its wall record holds anything (a wall normal, once a surface was near, is kept
// as the last one: frames show it). A particle without a slot has no candidates, the fresh
// WallRecord, and its anchor in floats (12 B): a float anchor stands for "no triangle within
// the look-up's reach of where it was rounded from", so `within` counts the rounding against
// the distance. Which slot a particle has is no part of the state.
class NearSurface {
 public:
  std::size_t size() const { return slot_.size(); }
  // The entry of particle i, null if it has no slot: thread-safe for distinct i.
  const NearSurfaceEntry* entry(std::size_t i) const {
    return slot_[i] < 0 ? nullptr : &pool_[static_cast<std::size_t>(slot_[i])];
  }
  NearSurfaceEntry* entry(std::size_t i) {
    return slot_[i] < 0 ? nullptr : &pool_[static_cast<std::size_t>(slot_[i])];
  }
  const collision::TriangleCandidates& candidates(std::size_t i) const {
    return slot_[i] < 0 ? kNone.candidates : pool_[static_cast<std::size_t>(slot_[i])].candidates;
  }
  const WallRecord& wall(std::size_t i) const {
    return slot_[i] < 0 ? kNone.wall : pool_[static_cast<std::size_t>(slot_[i])].wall;
  }
  // Where i's triangles were last looked up: a slot's anchor, else the float one widened.
  Vec3 anchor(std::size_t i) const;
  // Whether x lies within r (m) of where i's triangles were looked up, for sure: with an anchor
  // in floats, r less a bound on its rounding (the look-up's answer holds out to r from the
  // unrounded point). With a slot, exactly |x - anchor| <= r.
  bool within(std::size_t i, const Vec3& x, double r) const {
    if (slot_[i] >= 0) return (x - pool_[static_cast<std::size_t>(slot_[i])].anchor).norm() <= r;
    return within_far(i, x, r);
  }
  // The anchor of a particle without a slot (thread-safe for distinct i).
  void set_far_anchor(std::size_t i, const Vec3& anchor);

  // Gives i a slot holding `e` (or sets the one it has). Not thread-safe (takes a slot).
  void place(std::size_t i, const NearSurfaceEntry& e);
  // Frees i's slot, its anchor kept in floats; its candidates and wall record are dropped.
  // Not thread-safe.
  void release(std::size_t i);
  // i's wall record, a slot taken for it if it has none and `w` is not the fresh record.
  // Not thread-safe when it takes a slot.
  void set_wall(std::size_t i, const WallRecord& w);
  void set_candidates(std::size_t i, const collision::TriangleCandidates& c);
  // Sets i's anchor; a particle without a slot takes one when the anchor is not a float.
  void set_anchor(std::size_t i, const Vec3& anchor);

  void resize(std::size_t n);  // new particles have no slot and an anchor far from everywhere
  void reserve(std::size_t n) {
    slot_.reserve(n);
    far_anchor_.reserve(n);
  }
  // Keeps particles source[0], source[1], ... as 0, 1, ... (Particles::erase_if).
  void keep(std::span<const std::size_t> source);
  // How many particles have a slot.
  std::size_t stored_count() const { return pool_.size() - free_.size(); }
  bool fresh(const WallRecord& w) const;  // whether w is bit for bit the fresh record

  // In particle order: the candidates, the anchors (Vec3), the wall records' four arrays.
  void save(StateWriter& out) const;
  void restore(StateReader& in);

 private:
  bool within_far(std::size_t i, const Vec3& x, double r) const {
    const std::array<float, 3>& f = far_anchor_[i];
    const Vec3 a(f[0], f[1], f[2]);
    // Each coordinate was rounded to the nearest float: off by at most 2^-24 of its magnitude
    // (2^-149 below the normal floats), so the point by at most 2^-22 of the largest. Squares
    // compared, no root: this runs for most particles at every contact stage.
    const double slack = r - a.cwiseAbs().maxCoeff() * 0x1p-22 - 1e-44;
    return slack >= 0.0 && (x - a).squaredNorm() <= slack * slack;
  }
  static const NearSurfaceEntry kNone;
  std::vector<std::int32_t> slot_;                // per particle: its slot in pool_, -1 for none
  std::vector<std::array<float, 3>> far_anchor_;  // per particle; read without a slot only
  std::vector<NearSurfaceEntry> pool_;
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
  std::vector<double> air_heat;          // W: heat the still air conducts into it (same solve)
  std::vector<int> neighbour_count;      // N_i: other fluid particles within the kernel support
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
  // The triangles near each particle, where they were looked up and its WallRecord, stored in
  // full only near a surface. Not arrays: for_each_field hands the wall record's members and
  // the anchor to its callers as arrays made for the call; resize, erase_if and checkpoints
  // take the store after the list (a new particle has no slot).
  NearSurface near_surface;

  // The members of particle i's WallRecord (NearSurface::wall).
  double wall_distance(std::size_t i) const { return near_surface.wall(i).distance; }
  const Vec3& wall_normal(std::size_t i) const { return near_surface.wall(i).normal; }
  int wall_surface(std::size_t i) const { return near_surface.wall(i).surface; }
  double wall_neighbours(std::size_t i) const { return near_surface.wall(i).neighbours; }
  // One member set, for tests and tools: not thread-safe (a particle without a slot takes one).
  void set_wall_distance(std::size_t i, double d) { set_wall(i, &WallRecord::distance, d); }
  void set_wall_normal(std::size_t i, const Vec3& n) { set_wall(i, &WallRecord::normal, n); }
  void set_wall_surface(std::size_t i, int s) { set_wall(i, &WallRecord::surface, s); }
  void set_wall_neighbours(std::size_t i, double w) { set_wall(i, &WallRecord::neighbours, w); }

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

 private:
  template <class T>
  void set_wall(std::size_t i, T WallRecord::*member, const T& value) {
    WallRecord w = near_surface.wall(i);
    w.*member = value;
    near_surface.set_wall(i, w);
  }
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

namespace detail {

// f(field, values, fresh) for one member of the particles' wall records, `values` an array of
// it made for the call; for a non-const P, what f leaves in it (at the particles' count) is
// stored back.
template <class P, class F, class T>
void wall_record_field(P& p, F& f, const ParticleField& field, T WallRecord::*member) {
  std::vector<T> values(p.size());
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = p.near_surface.wall(i).*member;
  f(field, values, WallRecord{}.*member);
  if constexpr (!std::is_const_v<P>) {
    if (values.size() != p.size()) return;
    for (std::size_t i = 0; i < values.size(); ++i) {
      WallRecord w = p.near_surface.wall(i);
      w.*member = values[i];
      p.near_surface.set_wall(i, w);
    }
  }
}

// The same for the anchors of the triangle look-ups (NearSurface::anchor).
template <class P, class F>
void anchor_field(P& p, F& f, const ParticleField& field) {
  std::vector<Vec3> values(p.size());
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = p.near_surface.anchor(i);
  f(field, values, Vec3(Vec3::Constant(std::numeric_limits<double>::infinity())));
  if constexpr (!std::is_const_v<P>) {
    if (values.size() != p.size()) return;
    for (std::size_t i = 0; i < values.size(); ++i) p.near_surface.set_anchor(i, values[i]);
  }
}

template <bool kNearSurface, class P, class F>
void field_list(P& p, F&& f) {
  using enum InFrames;
  const Vec3 zero = Vec3::Zero();
  // In frames, in the frames' order (the points last).
  f(ParticleField{"temperature", "degC", point_data}, p.temperature, 0.0);
  f(ParticleField{"velocity", "m/s", point_data}, p.velocity, zero);
  f(ParticleField{"density", "kg/m^3", point_data}, p.density, 0.0);
  f(ParticleField{"pressure", "Pa", point_data}, p.pressure, 0.0);
  f(ParticleField{"neighbour_count", "N_i", point_data}, p.neighbour_count, 0);
  if constexpr (kNearSurface) {
    wall_record_field(p, f, ParticleField{"wall_neighbours", "lattice sites", point_data},
                      &WallRecord::neighbours);
    wall_record_field(p, f, ParticleField{"wall_distance", "m", point_data, true},
                      &WallRecord::distance);
    wall_record_field(p, f, ParticleField{"wall_normal", "", point_data}, &WallRecord::normal);
    wall_record_field(p, f, ParticleField{"wall_surface", "index", point_data},
                      &WallRecord::surface);
  }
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
  if constexpr (kNearSurface) anchor_field(p, f, ParticleField{"probe_anchor", "m", no});
  // (The candidates, in NearSurface, follow the list in Particles' own functions.)
}

}  // namespace detail

// Calls f(field, array, fresh) for every per-particle array of `p` (Particles or const
// Particles), with the value a new particle starts with. The one list of particle fields:
// resize, add, erase_if and checkpoints (engine/particles.cpp), the frames written and read back
// and droplet export (io/frame_io.h for_each_frame_field), `render --color-by` (cli/render.cpp),
// the Python module's field() and docs/architecture.md's table of fields go through it, in its
// order. A new field is its array in Particles and one line in detail::field_list
// (docs/architecture.md). An array the model does not use (ParticleField::stored false) is
// empty. The wall record's members and the anchor (NearSurface) come as arrays made for the
// call, stored back when P is not const.
template <class P, class F>
void for_each_field(P& p, F&& f) {
  detail::field_list<true>(p, f);
}

// The list's fields that are arrays of Particles, without those of NearSurface (the wall
// record's members and the anchor): Particles' own resize, erase_if and checkpoint, which take
// the store as a whole.
template <class P, class F>
void for_each_stored_array(P& p, F&& f) {
  detail::field_list<false>(p, f);
}

}  // namespace droplet
