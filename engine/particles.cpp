#include "engine/particles.h"

#include "engine/state_io.h"

#include <bit>
#include <cmath>
#include <type_traits>

namespace droplet {

const NearSurfaceEntry NearSurface::kNone{};

namespace {

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a[0], b[0]) && same_bits(a[1], b[1]) && same_bits(a[2], b[2]);
}

}  // namespace

bool NearSurface::fresh(const WallRecord& w) const {
  return same_bits(w.distance, kNone.wall.distance) && same_bits(w.normal, kNone.wall.normal) &&
         w.surface == kNone.wall.surface && same_bits(w.neighbours, kNone.wall.neighbours);
}

Vec3 NearSurface::anchor(std::size_t i) const {
  if (slot_[i] >= 0) return pool_[static_cast<std::size_t>(slot_[i])].anchor;
  const std::array<float, 3>& a = far_anchor_[i];
  return Vec3(a[0], a[1], a[2]);
}

void NearSurface::set_far_anchor(std::size_t i, const Vec3& a) {
  far_anchor_[i] = {static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2])};
}

void NearSurface::place(std::size_t i, const NearSurfaceEntry& e) {
  if (slot_[i] < 0) {
    if (free_.empty()) {
      slot_[i] = static_cast<std::int32_t>(pool_.size());
      pool_.emplace_back();
    } else {
      slot_[i] = free_.back();
      free_.pop_back();
    }
  }
  pool_[static_cast<std::size_t>(slot_[i])] = e;
}

void NearSurface::release(std::size_t i) {
  if (slot_[i] < 0) return;
  set_far_anchor(i, pool_[static_cast<std::size_t>(slot_[i])].anchor);
  free_.push_back(slot_[i]);
  slot_[i] = -1;
}

void NearSurface::set_wall(std::size_t i, const WallRecord& w) {
  if (NearSurfaceEntry* e = entry(i)) {
    e->wall = w;
  } else if (!fresh(w)) {
    place(i, {.candidates = {}, .anchor = anchor(i), .wall = w});
  }
}

void NearSurface::set_candidates(std::size_t i, const collision::TriangleCandidates& c) {
  if (NearSurfaceEntry* e = entry(i)) {
    e->candidates = c;
  } else if (c.count != 0) {
    place(i, {.candidates = c, .anchor = anchor(i), .wall = {}});
  }
}

void NearSurface::set_anchor(std::size_t i, const Vec3& a) {
  if (NearSurfaceEntry* e = entry(i)) {
    e->anchor = a;
    return;
  }
  set_far_anchor(i, a);
  if (!same_bits(anchor(i), a)) place(i, {.candidates = {}, .anchor = a, .wall = {}});
}

void NearSurface::resize(std::size_t n) {
  for (std::size_t i = n; i < slot_.size(); ++i) release(i);
  slot_.resize(n, -1);
  const float far = std::numeric_limits<float>::infinity();
  far_anchor_.resize(n, {far, far, far});
}

void NearSurface::keep(std::span<const std::size_t> source) {
  // The slots of the particles not kept go free; the kept ones move down with their slots.
  std::vector<std::uint8_t> kept(slot_.size(), 0);
  for (const std::size_t k : source) kept[k] = 1;
  for (std::size_t i = 0; i < slot_.size(); ++i)
    if (!kept[i]) release(i);
  for (std::size_t k = 0; k < source.size(); ++k) {
    slot_[k] = slot_[source[k]];
    far_anchor_[k] = far_anchor_[source[k]];
  }
  slot_.resize(source.size());
  far_anchor_.resize(source.size());
}

void NearSurface::save(StateWriter& out) const {
  const std::size_t n = size();
  out.value(std::uint64_t(n));
  out.value(std::uint32_t(sizeof(collision::TriangleCandidates)));
  for (std::size_t i = 0; i < n; ++i) out.value(candidates(i));
  std::vector<Vec3> anchors(n);
  for (std::size_t i = 0; i < n; ++i) anchors[i] = anchor(i);
  out.array(anchors);
  // The records' members as four arrays (a WallRecord has padding, which is no state).
  std::vector<double> distance(n), neighbours(n);
  std::vector<Vec3> normal(n);
  std::vector<int> surface(n);
  for (std::size_t i = 0; i < n; ++i) {
    const WallRecord& w = wall(i);
    distance[i] = w.distance, normal[i] = w.normal, surface[i] = w.surface;
    neighbours[i] = w.neighbours;
  }
  out.array(distance);
  out.array(normal);
  out.array(surface);
  out.array(neighbours);
}

void NearSurface::restore(StateReader& in) {
  std::vector<collision::TriangleCandidates> all;
  in.array(all);
  std::vector<Vec3> anchors;
  in.array(anchors);
  std::vector<double> distance, neighbours;
  std::vector<Vec3> normal;
  std::vector<int> surface;
  in.array(distance);
  in.array(normal);
  in.array(surface);
  in.array(neighbours);
  const std::size_t n = all.size();
  if (anchors.size() != n || distance.size() != n || normal.size() != n || surface.size() != n ||
      neighbours.size() != n)
    in.fail("near-surface arrays of different lengths");
  slot_.clear();
  far_anchor_.clear();
  pool_.clear();
  free_.clear();
  resize(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    set_anchor(i, anchors[i]);
    set_candidates(i, all[i]);
    set_wall(i, {.distance = distance[i],
                 .normal = normal[i],
                 .surface = surface[i],
                 .neighbours = neighbours[i]});
  }
}

void Particles::resize(std::size_t n) {
  for_each_stored_array(*this, [n](const ParticleField& f, auto& array, const auto& fresh) {
    if (f.stored) array.resize(n, fresh);
  });
  near_surface.resize(n);
}

void Particles::reserve(std::size_t n) {
  for_each_stored_array(*this, [n](const ParticleField& f, auto& array, const auto&) {
    if (f.stored) array.reserve(n);
  });
  near_surface.reserve(n);
}

Particles::InUse arrays_used(const Model& model) {
  return {.vapour = model.evaporation.form == EvaporationForm::diffusion,
          .line_friction = model.drag.contact_line_friction > 0.0,
          .continuity = density_by_continuity(model)};
}

void Particles::use(const InUse& use) {
  const std::size_t n = size();
  in_use = use;
  for_each_stored_array(*this, [n](const ParticleField& f, auto& array, const auto& fresh) {
    if (!f.stored) {
      std::remove_cvref_t<decltype(array)>().swap(array);  // its memory back
    } else if (array.size() != n) {
      array.assign(n, fresh);  // was not stored: every particle had the fresh value
    }
  });
}

void Particles::add(const Vec3& x, const Vec3& v, double temperature_c, double mass_kg) {
  resize(size() + 1);
  const std::size_t i = size() - 1;
  position[i] = x;
  velocity[i] = v;
  temperature[i] = temperature_c;
  mass[i] = mass_kg;
  id[i] = next_id++;
}

void Particles::save(StateWriter& out) const {
  for_each_stored_array(
      *this, [&](const ParticleField&, const auto& array, const auto&) { out.array(array); });
  near_surface.save(out);
  out.value(next_id);
}

void Particles::restore(StateReader& in) {
  for_each_stored_array(*this,
                        [&](const ParticleField&, auto& array, const auto&) { in.array(array); });
  near_surface.restore(in);
  in.value(next_id);
  bool same_length = true;
  for_each_stored_array(*this, [&](const ParticleField& f, const auto& array, const auto&) {
    same_length = same_length && array.size() == (f.stored ? size() : 0);
  });
  same_length = same_length && near_surface.size() == size();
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
  for_each_stored_array(*this, [&](const ParticleField& f, auto& array, const auto&) {
    if (!f.stored) return;
    for (std::size_t k = 0; k < kept; ++k) array[k] = array[source[k]];
    array.resize(kept);
  });
  near_surface.keep(source);
  return n - kept;
}

}  // namespace droplet
