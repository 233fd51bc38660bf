#include "engine/particles.h"

#include <limits>

#include "engine/state_io.h"

namespace droplet {

namespace {

// Every per-particle array, so resize, erase and checkpoints can never forget one.
template <typename P, typename F>
void for_each_field(P& p, F&& f) {
  f(p.position);
  f(p.velocity);
  f(p.acceleration);
  f(p.density);
  f(p.pressure);
  f(p.temperature);
  f(p.mass);
  f(p.vapour_flux);
  f(p.air_heat);
  f(p.neighbour_count);
  f(p.wall_neighbours);
  f(p.wall_distance);
  f(p.wall_normal);
  f(p.wall_surface);
  f(p.in_contact);
  f(p.tension);
  f(p.line_friction);
  f(p.drop_label);
  f(p.id);
  f(p.probe_anchor);
  f(p.probe_candidates);
}

}  // namespace

void Particles::resize(std::size_t n) {
  for_each_field(*this, [n](auto& field) { field.resize(n); });
}

void Particles::add(const Vec3& x, const Vec3& v, double temperature_c, double mass_kg) {
  resize(size() + 1);
  const std::size_t i = size() - 1;
  position[i] = x;
  velocity[i] = v;
  acceleration[i].setZero();
  density[i] = 0.0;
  pressure[i] = 0.0;
  temperature[i] = temperature_c;
  mass[i] = mass_kg;
  vapour_flux[i] = 0.0;
  air_heat[i] = 0.0;
  neighbour_count[i] = 0;
  wall_neighbours[i] = 0.0;
  wall_distance[i] = std::numeric_limits<double>::infinity();
  wall_normal[i].setZero();
  wall_surface[i] = -1;
  in_contact[i] = 0;
  tension[i].setZero();
  line_friction[i] = 0.0;
  drop_label[i] = 0;
  id[i] = next_id++;
  // Far from everywhere, so the first contact stage looks its triangles up.
  probe_anchor[i] = Vec3::Constant(std::numeric_limits<double>::max());
  probe_candidates[i] = {};
}

void Particles::save(StateWriter& out) const {
  for_each_field(*this, [&](const auto& field) { out.array(field); });
  out.value(next_id);
}

void Particles::restore(StateReader& in) {
  for_each_field(*this, [&](auto& field) { in.array(field); });
  in.value(next_id);
  bool same_length = true;
  for_each_field(*this,
                 [&](const auto& field) { same_length = same_length && field.size() == size(); });
  if (!same_length) in.fail("particle arrays of different lengths");
}

std::size_t Particles::erase_if(std::span<const std::uint8_t> remove) {
  const std::size_t n = size();
  std::vector<std::size_t> source;
  source.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!remove[i]) source.push_back(i);
  }
  const std::size_t kept = source.size();
  if (kept == n) return 0;
  for_each_field(*this, [&](auto& field) {
    for (std::size_t k = 0; k < kept; ++k) field[k] = field[source[k]];
    field.resize(kept);
  });
  return n - kept;
}

}  // namespace droplet
