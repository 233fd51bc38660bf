#include "setup/setup.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>

#include <unistd.h>

#include "engine/seeding.h"

namespace droplet {

collision::ImportedMesh import_surface(const scenes::SurfaceSpec& spec, int slope_cells) {
  using Kind = scenes::SurfaceSpec::Kind;
  if (spec.kind == Kind::slope) {
    // Fine enough that no triangle is much larger than a drop (FCL then gets tight boxes).
    collision::TriangleMesh plate = collision::make_slope_plate(
        spec.slope_deg, spec.length, spec.width, Vec3::Zero(), slope_cells);
    collision::MeshReport report = collision::analyse_mesh(plate);
    collision::transform_mesh(plate, 1.0, spec.rotation_deg, spec.position);
    return {std::move(plate), std::move(report)};
  }
  collision::MeshImportOptions options;
  options.scale = spec.scale;
  options.up_axis =
      spec.up_axis == scenes::SurfaceSpec::UpAxis::y ? collision::UpAxis::y : collision::UpAxis::z;
  options.parts = spec.parts;
  options.materials = spec.materials;
  collision::ImportedMesh imported = collision::import_mesh(spec.mesh, options);
  // Already in metres and z up: only rotation and position are left.
  collision::transform_mesh(imported.mesh, 1.0, spec.rotation_deg, spec.position);
  return imported;
}

collision::TriangleMesh build_surface(const scenes::SurfaceSpec& spec, int slope_cells) {
  return import_surface(spec, slope_cells).mesh;
}

namespace {

// The triangles of `mesh` whose material name passes `keep`, as a mesh of their own (only the
// vertices they use), keeping the part of each triangle.
collision::TriangleMesh material_subset(const collision::TriangleMesh& mesh,
                                        const std::function<bool(const std::string&)>& keep,
                                        const std::string& name) {
  collision::TriangleMesh out;
  out.name = name;
  out.part_names = mesh.part_names;
  out.material_names = mesh.material_names;
  std::vector<int> index(mesh.vertices.size(), -1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (!keep(mesh.material_names[static_cast<std::size_t>(mesh.part[t])])) continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      int& v = index[static_cast<std::size_t>(mesh.triangles[t][k])];
      if (v < 0) {
        v = static_cast<int>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[static_cast<std::size_t>(mesh.triangles[t][k])]);
      }
      tri[k] = v;
    }
    out.triangles.push_back(tri);
    out.part.push_back(mesh.part[t]);
  }
  return out;
}

// The report of a subset: its own edges and triangle counts, the import's clean-up counts.
collision::MeshReport subset_report(const collision::TriangleMesh& subset,
                                    const collision::MeshReport& whole) {
  collision::MeshReport r = collision::analyse_mesh(subset);
  r.welded = whole.welded;
  r.dropped = whole.dropped;
  r.weld_tolerance = whole.weld_tolerance;
  r.parts = whole.parts;
  for (collision::MeshPart& p : r.parts) p.triangles = 0;
  for (const int p : subset.part) ++r.parts[static_cast<std::size_t>(p)].triangles;
  for (collision::MeshPart& p : r.parts) p.selected = p.selected && p.triangles > 0;
  return r;
}

}  // namespace

double estimated_particles(const scenes::Scene& scene) {
  const double dx = scene.model.fluid.particle_spacing;
  double total = 0.0;
  for (const scenes::DropSpec& drop : scene.drops) {
    if (drop.shape == scenes::DropSpec::Shape::sphere) {
      const double sites = drop.radius / dx + 1.0;  // the sites of the rim's cells too
      total += 4.0 / 3.0 * std::numbers::pi * sites * sites * sites;
    } else {
      total += std::floor(drop.box_size.x() / dx) * std::floor(drop.box_size.y() / dx) *
               std::floor(drop.box_size.z() / dx);
    }
  }
  return total;
}

std::size_t default_max_particles() {
  const double memory = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
  const double fit = 0.5 * memory / kBytesPerParticle;
  return static_cast<std::size_t>(
      std::clamp(fit, 1e4, double(std::numeric_limits<std::int32_t>::max())));
}

namespace {

void check_particle_budget(const scenes::Scene& scene, std::size_t max_particles) {
  const double limit =
      double(max_particles > 0
                 ? std::min<std::size_t>(max_particles, std::numeric_limits<std::int32_t>::max())
                 : default_max_particles());
  const double count = estimated_particles(scene);
  if (count <= limit) return;
  std::ostringstream text;
  text.precision(3);
  text << (scene.source.empty() ? std::string("<default scene>") : scene.source.string())
       << ": drops would seed about " << count
       << " particles at fluid.particle_spacing = " << scene.model.fluid.particle_spacing << " m (";
  for (std::size_t i = 0; i < scene.drops.size(); ++i) {
    const scenes::DropSpec& d = scene.drops[i];
    text << (i ? ", " : "") << "drops[" << i << "].";
    if (d.shape == scenes::DropSpec::Shape::sphere) {
      text << "radius = " << d.radius << " m";
    } else {
      text << "size = [" << d.box_size.x() << ", " << d.box_size.y() << ", " << d.box_size.z()
           << "] m";
    }
  }
  text << "), about " << count * kBytesPerParticle / 1e9 << " GB; the limit is " << limit
       << " particles ("
       << (max_particles > 0 ? "--max-particles" : "half of this machine's memory")
       << (max_particles > 0 &&
                   max_particles > std::size_t(std::numeric_limits<std::int32_t>::max())
               ? ", at most 2^31 - 1"
               : "")
       << "); expected a larger fluid.particle_spacing or smaller drops, or --max-particles N to "
          "run it anyway";
  throw scenes::SceneError(text.str());
}

}  // namespace

SeedingCheck check_seeding(const std::vector<Vec3>& sites, const collision::ContactBackend* solids,
                           std::size_t surfaces, double keep_out, double reach) {
  SeedingCheck check;
  check.sites = sites.size();
  check.into.assign(surfaces, 0);
  check.behind.assign(surfaces, 0);
  for (const Vec3& x : sites) {
    const collision::SurfaceProbe probe =
        solids ? solids->probe(x, std::max(reach, keep_out)) : collision::SurfaceProbe{};
    if (probe.surface < 0) {
      ++check.seeded;
      continue;
    }
    const auto s = static_cast<std::size_t>(probe.surface);
    // As engine/seeding.cpp decides: an open surface may have fluid on either side.
    const double clearance = probe.open ? std::abs(probe.signed_distance) : probe.signed_distance;
    if (clearance < keep_out) {
      ++check.into[s];
    } else {
      ++check.seeded;
      if (probe.open && probe.signed_distance < 0) ++check.behind[s];
    }
  }
  return check;
}

std::vector<std::string> seeding_warnings(std::size_t drop, const SeedingCheck& check,
                                          const std::vector<std::size_t>& surface_spec) {
  std::vector<std::string> lines;
  const std::string where = "drops[" + std::to_string(drop) + "]: ";
  for (std::size_t s = 0; s < check.into.size(); ++s) {
    const std::string surface = "surfaces[" + std::to_string(surface_spec.at(s)) + "]";
    if (check.behind[s] > 0) {
      lines.push_back(where + std::to_string(check.behind[s]) + " of " +
                      std::to_string(check.seeded) + " particles start behind " + surface +
                      " (on its back side, e.g. under the plate); move the drop with the surface "
                      "(its position, along the surface's normal)");
    }
    if (check.into[s] > 0) {
      lines.push_back(where + std::to_string(check.into[s]) + " of " + std::to_string(check.sites) +
                      " lattice sites left out: " + surface +
                      " cuts the drop (inside it or closer than dx/2); move the drop clear of it");
    }
  }
  return lines;
}

BuiltScene build_scene(const scenes::Scene& scene, int slope_cells, std::size_t max_particles,
                       int default_threads) {
  check_particle_budget(scene, max_particles);  // before any allocation
  BuiltScene built;
  Model model = scene.model;  // model.surfaces: one per built surface (material overrides split)
  model.surfaces.clear();
  auto add = [&](collision::TriangleMesh mesh, collision::MeshReport report,
                 const SurfaceMaterial& material, std::size_t spec) {
    built.surfaces.push_back(std::move(mesh));
    built.reports.push_back(std::move(report));
    built.surface_spec.push_back(spec);
    model.surfaces.push_back(material);
  };
  for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
    const scenes::SurfaceSpec& spec = scene.surfaces[i];
    // Mesh errors name the file; these add the scene and the field they came from.
    const std::string where =
        (scene.source.empty() ? std::string("<default scene>") : scene.source.string()) +
        ": surfaces[" + std::to_string(i) + "].";
    try {
      collision::ImportedMesh imported = import_surface(spec, slope_cells);
      // After the surface's own rotation and position (a slope's length, a far position).
      if (spec.kind == scenes::SurfaceSpec::Kind::mesh) {
        collision::check_coordinate_range(imported.mesh, spec.mesh.string());
      } else {
        try {
          collision::check_coordinate_range(imported.mesh, "the plate of length, width, position");
        } catch (const collision::MeshError& e) {
          throw scenes::SceneError(where.substr(0, where.size() - 1) + ": " + e.what());
        }
      }
      if (spec.material_overrides.empty()) {
        add(std::move(imported.mesh), std::move(imported.report), spec.material, i);
        continue;
      }
      // One surface for the materials without an override, then one per override.
      const std::vector<std::string>& names = imported.mesh.material_names;
      std::vector<std::string> overridden;
      for (const auto& o : spec.material_overrides) {
        if (std::find(names.begin(), names.end(), o.name) == names.end()) {
          std::string list;
          for (const std::string& n : names)
            if (list.find("\"" + n + "\"") == std::string::npos)
              list += (list.empty() ? "\"" : ", \"") + n + "\"";
          throw collision::MeshSelectionError(spec.mesh.string() + ": has no material named \"" +
                                                  o.name + "\"; expected one of: " + list,
                                              "material_overrides");
        }
        overridden.push_back(o.name);
      }
      auto is_overridden = [&](const std::string& m) {
        return std::find(overridden.begin(), overridden.end(), m) != overridden.end();
      };
      collision::TriangleMesh rest = material_subset(
          imported.mesh, [&](const std::string& m) { return !is_overridden(m); },
          imported.mesh.name);
      if (!rest.triangles.empty()) {
        collision::MeshReport r = subset_report(rest, imported.report);
        add(std::move(rest), std::move(r), spec.material, i);
      }
      for (const auto& o : spec.material_overrides) {
        collision::TriangleMesh part = material_subset(
            imported.mesh, [&](const std::string& m) { return m == o.name; },
            imported.mesh.name + ":" + o.name);
        if (part.triangles.empty()) {
          throw collision::MeshSelectionError(
              spec.mesh.string() + ": material \"" + o.name +
                  "\" has no triangles among the selected parts / materials",
              "material_overrides");
        }
        collision::MeshReport r = subset_report(part, imported.report);
        add(std::move(part), std::move(r), o.material, i);
      }
    } catch (const collision::MeshSelectionError& e) {
      throw collision::MeshSelectionError(where + e.field + ": " + e.what(), e.field);
    } catch (const collision::MeshError& e) {
      throw collision::MeshError(where + "mesh: " + e.what());
    }
  }

  std::unique_ptr<collision::ContactBackend> solids;
  if (!built.surfaces.empty()) {
    solids = scene.collision.backend == scenes::CollisionBackend::bullet
                 ? collision::make_bullet_backend(built.surfaces)
                 : collision::make_fcl_backend(built.surfaces);
  }

  const double dx = scene.model.fluid.particle_spacing;
  const double mass = lattice_particle_mass(scene.model.fluid);
  Particles particles;
  particles.use(arrays_used(scene.model));  // none allocated that the model does not read
  {
    // Room for every lattice site before any is added (an upper bound: surfaces cut some off).
    std::size_t sites = 0;
    for (const scenes::DropSpec& drop : scene.drops)
      sites += drop.shape == scenes::DropSpec::Shape::sphere
                   ? lattice_site_count(drop.position, drop.radius, dx)
                   : lattice_site_count(drop.position, drop.box_size, dx);
    particles.reserve(sites);
  }
  double largest = 0.0;
  for (std::size_t i = 0; i < scene.drops.size(); ++i) {
    const scenes::DropSpec& drop = scene.drops[i];
    std::size_t added = 0;
    // Seeded at least the contact radius clear of every surface.
    if (drop.shape == scenes::DropSpec::Shape::sphere) {
      added = seed_sphere(drop.position, drop.radius, dx, drop.velocity, drop.temperature, mass,
                          solids.get(), 0.5 * dx, particles);
      largest = std::max(largest, 2.0 * drop.radius);
    } else {
      added = seed_box(drop.position, drop.box_size, dx, drop.velocity, drop.temperature, mass,
                       solids.get(), 0.5 * dx, particles);
      largest = std::max(largest, drop.box_size.maxCoeff());
    }
    if (solids) {
      // The same lattice without surfaces, checked against them: what the surfaces cut off or
      // have behind them (a slope turned under a drop that was placed for another angle).
      // Positions only: a second Particles here was the memory peak of a large run.
      const bool sphere = drop.shape == scenes::DropSpec::Shape::sphere;
      const std::vector<Vec3> lattice = sphere ? sphere_sites(drop.position, drop.radius, dx)
                                               : box_sites(drop.position, drop.box_size, dx);
      const double size = sphere ? 2.0 * drop.radius : drop.box_size.maxCoeff();
      const SeedingCheck check =
          check_seeding(lattice, solids.get(), built.surfaces.size(), 0.5 * dx, size);
      for (std::string& line : seeding_warnings(i, check, built.surface_spec))
        built.warnings.push_back(std::move(line));
    }
    if (added == 0) {
      throw scenes::SceneError(scene.source.string() + ": drops[" + std::to_string(i) +
                               "]: no particle could be placed (drop smaller than "
                               "fluid.particle_spacing, or entirely inside a surface)");
    }
  }
  const int threads = scene.threads > 0 ? scene.threads : default_threads;
  built.simulation = std::make_unique<Simulation>(std::move(model), std::move(solids),
                                                  std::move(particles), largest, threads);
  return built;
}

}  // namespace droplet
