#include "cli/setup.h"

#include <algorithm>

#include "engine/seeding.h"

namespace droplet {

collision::TriangleMesh build_surface(const scenes::SurfaceSpec& spec, int slope_cells) {
  using Kind = scenes::SurfaceSpec::Kind;
  if (spec.kind == Kind::slope) {
    // Fine enough that no triangle is much larger than a drop (FCL then gets tight boxes).
    collision::TriangleMesh plate = collision::make_slope_plate(
        spec.slope_deg, spec.length, spec.width, Vec3::Zero(), slope_cells);
    collision::transform_mesh(plate, 1.0, spec.rotation_deg, spec.position);
    return plate;
  }
  collision::TriangleMesh mesh = collision::load_mesh(spec.mesh);
  collision::transform_mesh(mesh, spec.scale, spec.rotation_deg, spec.position);
  return mesh;
}

BuiltScene build_scene(const scenes::Scene& scene, int slope_cells) {
  BuiltScene built;
  for (const scenes::SurfaceSpec& spec : scene.surfaces) built.surfaces.push_back(build_surface(spec, slope_cells));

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
