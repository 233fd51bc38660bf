// Particle state: one array per field, all of the same length, index i = one particle.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "collision/contact.h"
#include "engine/model.h"

namespace droplet {

class StateReader;
class StateWriter;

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
  std::vector<int> drop_label;    // connected drop the particle belongs to (0..drops-1)
  std::vector<std::uint32_t> id;  // stable id, survives erasure
  // The triangles near where a particle was when they were last looked up (collision/contact.h):
  // reused until it has moved farther from that anchor than the look-up's skin.
  std::vector<Vec3> probe_anchor;  // m
  std::vector<collision::TriangleCandidates> probe_candidates;

  std::uint32_t next_id = 0;  // id the next added particle gets

  std::size_t size() const { return position.size(); }
  void resize(std::size_t n);
  // Appends one particle at rest state with the given position, velocity, temperature, mass.
  void add(const Vec3& x, const Vec3& v, double temperature_c, double mass_kg);
  // Removes every particle whose flag is set, keeping the order of the rest (all fields in step).
  // Returns how many were removed.
  std::size_t erase_if(std::span<const std::uint8_t> remove);
  // Every array (the same list resize and erase_if go through) and next_id, for a checkpoint
  // (engine/state_io.h): a field added to that list is saved and restored with no more code.
  void save(StateWriter& out) const;
  void restore(StateReader& in);  // throws StateError for arrays of another layout or length
};

}  // namespace droplet
