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
  // One per surface: what the import found and cleaned (for a generated plate only the edge
  // counts); bounds in metres after scale and up axis, before position and rotation.
  std::vector<collision::MeshReport> reports;
  // One per surface: the index of the scene surface (scenes::Scene::surfaces) it came from. A
  // mesh with material_overrides becomes several surfaces (the materials without an override,
  // then one per override), each with its own SurfaceMaterial in the simulation's model.
  std::vector<std::size_t> surface_spec;
  std::unique_ptr<Simulation> simulation;
};

// Cells per side of a generated slope plate (2 triangles each): 8 x 8 = 128 triangles.
inline constexpr int kSlopePlateCells = 8;

// Throws scenes::SceneError (bad parameters) or collision::MeshError (bad mesh file).
// `slope_cells` only changes how finely slope plates are cut (`droplet bench --plate-cells`).
BuiltScene build_scene(const scenes::Scene& scene, int slope_cells = kSlopePlateCells);

// The triangle mesh of one surface of a scene, transformed into place, with its report.
// A mesh error is a collision::MeshError naming the file (a MeshSelectionError for parts /
// materials the file does not have).
collision::ImportedMesh import_surface(const scenes::SurfaceSpec& spec,
                                      int slope_cells = kSlopePlateCells);
collision::TriangleMesh build_surface(const scenes::SurfaceSpec& spec,
                                      int slope_cells = kSlopePlateCells);

}  // namespace droplet
