#include "engine/particles.h"

#include "engine/state_io.h"

#include <type_traits>

namespace droplet {

const collision::TriangleCandidates CandidateStore::kNone{};

void CandidateStore::set(std::size_t i, const collision::TriangleCandidates& c) {
  if (c.count == 0) {
    clear(i);
    return;
  }
  if (slot_[i] < 0) {
    if (free_.empty()) {
      slot_[i] = static_cast<std::int32_t>(pool_.size());
      pool_.emplace_back();
    } else {
      slot_[i] = free_.back();
      free_.pop_back();
    }
  }
  pool_[static_cast<std::size_t>(slot_[i])] = c;
}

void CandidateStore::clear(std::size_t i) {
  if (slot_[i] < 0) return;
  free_.push_back(slot_[i]);
  slot_[i] = -1;
}

void CandidateStore::resize(std::size_t n) {
  for (std::size_t i = n; i < slot_.size(); ++i) clear(i);
  slot_.resize(n, -1);
}

void CandidateStore::keep(std::span<const std::size_t> source) {
  // The slots of the particles not kept go free; the kept ones move down with their slots.
  std::vector<std::uint8_t> kept(slot_.size(), 0);
  for (const std::size_t k : source) kept[k] = 1;
  for (std::size_t i = 0; i < slot_.size(); ++i)
    if (!kept[i]) clear(i);
  for (std::size_t k = 0; k < source.size(); ++k) slot_[k] = slot_[source[k]];
  slot_.resize(source.size());
}

void CandidateStore::save(StateWriter& out) const {
  out.value(std::uint64_t(size()));
  out.value(std::uint32_t(sizeof(collision::TriangleCandidates)));
  for (std::size_t i = 0; i < size(); ++i) out.value((*this)[i]);
}

void CandidateStore::restore(StateReader& in) {
  std::vector<collision::TriangleCandidates> all;
  in.array(all);
  slot_.assign(all.size(), -1);
  pool_.clear();
  free_.clear();
  for (std::size_t i = 0; i < all.size(); ++i) set(i, all[i]);
}

void Particles::resize(std::size_t n) {
  for_each_field(*this, [n](const ParticleField& f, auto& array, const auto& fresh) {
    if (f.stored) array.resize(n, fresh);
  });
  probe_candidates.resize(n);
}

void Particles::reserve(std::size_t n) {
  for_each_field(*this, [n](const ParticleField& f, auto& array, const auto&) {
    if (f.stored) array.reserve(n);
  });
  probe_candidates.reserve(n);
}

Particles::InUse arrays_used(const Model& model) {
  return {.vapour = model.evaporation.form == EvaporationForm::diffusion,
          .line_friction = model.drag.contact_line_friction > 0.0,
          .continuity = density_by_continuity(model)};
}

void Particles::use(const InUse& use) {
  const std::size_t n = size();
  in_use = use;
  for_each_field(*this, [n](const ParticleField& f, auto& array, const auto& fresh) {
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
  for_each_field(*this,
                 [&](const ParticleField&, const auto& array, const auto&) { out.array(array); });
  probe_candidates.save(out);
  out.value(next_id);
}

void Particles::restore(StateReader& in) {
  for_each_field(*this, [&](const ParticleField&, auto& array, const auto&) { in.array(array); });
  probe_candidates.restore(in);
  in.value(next_id);
  bool same_length = true;
  for_each_field(*this, [&](const ParticleField& f, const auto& array, const auto&) {
    same_length = same_length && array.size() == (f.stored ? size() : 0);
  });
  same_length = same_length && probe_candidates.size() == size();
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
  for_each_field(*this, [&](const ParticleField& f, auto& array, const auto&) {
    if (!f.stored) return;
    for (std::size_t k = 0; k < kept; ++k) array[k] = array[source[k]];
    array.resize(kept);
  });
  probe_candidates.keep(source);
  return n - kept;
}

}  // namespace droplet
