#include "cli/setup.h"

#include <algorithm>
#include <string>
#include <utility>

#include "engine/seeding.h"

namespace droplet {

collision::ImportedMesh import_surface(const scenes::SurfaceSpec& spec) {
  using Kind = scenes::SurfaceSpec::Kind;
  if (spec.kind == Kind::slope) {
    // Fine enough that no triangle is much larger than a drop (FCL then gets tight boxes).
    collision::TriangleMesh plate = collision::make_slope_plate(
        spec.slope_deg, spec.length, spec.width, Vec3::Zero(), 8);
    collision::MeshReport report = collision::analyse_mesh(plate);
    collision::transform_mesh(plate, 1.0, spec.rotation_deg, spec.position);
    return {std::move(plate), std::move(report)};
  }
  collision::MeshImportOptions options;
  options.scale = spec.scale;
  options.up_axis = spec.up_axis == scenes::SurfaceSpec::UpAxis::y ? collision::UpAxis::y
                                                                   : collision::UpAxis::z;
  options.parts = spec.parts;
  options.materials = spec.materials;
  collision::ImportedMesh imported = collision::import_mesh(spec.mesh, options);
  // Already in metres and z up: only rotation and position are left.
  collision::transform_mesh(imported.mesh, 1.0, spec.rotation_deg, spec.position);
  return imported;
}

collision::TriangleMesh build_surface(const scenes::SurfaceSpec& spec) {
  return import_surface(spec).mesh;
}

BuiltScene build_scene(const scenes::Scene& scene) {
  BuiltScene built;
  for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
    // Mesh errors name the file; these add the scene and the field they came from.
    const std::string where = (scene.source.empty() ? std::string("<default scene>") : scene.source.string()) +
                              ": surfaces[" + std::to_string(i) + "].";
    try {
      collision::ImportedMesh imported = import_surface(scene.surfaces[i]);
      built.surfaces.push_back(std::move(imported.mesh));
      built.reports.push_back(std::move(imported.report));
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
  Particles particles;
  double largest = 0.0;
  for (std::size_t i = 0; i < scene.drops.size(); ++i) {
    const scenes::DropSpec& drop = scene.drops[i];
    std::size_t added = 0;
    // Seeded at least the contact radius clear of every surface.
    if (drop.shape == scenes::DropSpec::Shape::sphere) {
      added = seed_sphere(drop.position, drop.radius, dx, drop.velocity, drop.temperature,
                          solids.get(), 0.5 * dx, particles);
      largest = std::max(largest, 2.0 * drop.radius);
    } else {
      added = seed_box(drop.position, drop.box_size, dx, drop.velocity, drop.temperature,
                       solids.get(), 0.5 * dx, particles);
      largest = std::max(largest, drop.box_size.maxCoeff());
    }
    if (added == 0) {
      throw scenes::SceneError(scene.source.string() + ": drops[" + std::to_string(i) +
                               "]: no particle could be placed (drop smaller than "
                               "fluid.particle_spacing, or entirely inside a surface)");
    }
  }
  built.simulation = std::make_unique<Simulation>(scene.model, std::move(solids),
                                                  std::move(particles), largest);
  return built;
}

}  // namespace droplet
