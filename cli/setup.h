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

// Cells per side of a generated slope plate (2 triangles each): 8 x 8 = 128 triangles.
inline constexpr int kSlopePlateCells = 8;

// Throws scenes::SceneError (bad parameters) or collision::MeshError (bad mesh file).
// `slope_cells` only changes how finely slope plates are cut (`droplet bench --plate-cells`).
BuiltScene build_scene(const scenes::Scene& scene, int slope_cells = kSlopePlateCells);

// The triangle mesh of one surface of a scene, transformed into place.
collision::TriangleMesh build_surface(const scenes::SurfaceSpec& spec,
                                      int slope_cells = kSlopePlateCells);

}  // namespace droplet
