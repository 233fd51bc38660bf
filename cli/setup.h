// From a scene description to a ready simulation: surfaces built or loaded, drops seeded.
#pragma once

#include <memory>
#include <vector>

#include "collision/triangle_mesh.h"
#include "engine/simulation.h"
#include "scenes/scene.h"

namespace droplet {

struct BuiltScene {
  std::vector<collision::TriangleMesh> surfaces;  // in metres, as the simulation sees them
  std::unique_ptr<Simulation> simulation;
};

// Throws scenes::SceneError (bad parameters) or collision::MeshError (bad mesh file).
BuiltScene build_scene(const scenes::Scene& scene);

// The triangle mesh of one surface of a scene, transformed into place.
collision::TriangleMesh build_surface(const scenes::SurfaceSpec& spec);

}  // namespace droplet
