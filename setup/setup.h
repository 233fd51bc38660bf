// From a scene description to a ready simulation: surfaces built or loaded, drops seeded.
#pragma once

#include <memory>
#include <string>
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
  // A drop seeded into or behind a surface, one line each (seeding_warnings); the run prints them.
  std::vector<std::string> warnings;
  std::unique_ptr<Simulation> simulation;
};

// Where a drop's lattice sites lie against the surfaces (per built surface): `into` sites were
// left out, inside a closed surface or within the keep-out distance of one (the surface cuts
// the drop); `behind` particles were seeded on the back side of an open surface (its normal
// points away from them: under the plate instead of on it).
struct SeedingCheck {
  std::size_t sites = 0;                  // lattice sites of the drop, with no surface
  std::size_t seeded = 0;                 // particles placed
  std::vector<std::size_t> into, behind;  // per built surface
};

// The check of one drop's lattice `sites` against `solids` (null: none), as the seeding decides
// (engine/seeding.h: closer than `keep_out`, or behind a closed surface, is left out). `reach`
// (m) bounds how far from a surface a site is still counted behind it.
SeedingCheck check_seeding(const std::vector<Vec3>& sites, const collision::ContactBackend* solids,
                           std::size_t surfaces, double keep_out, double reach);

// "drops[i]: ..." lines for a check with any site into or behind a surface, naming each surface
// as the scene does (surfaces[j], through `surface_spec`), the counts and what to do.
std::vector<std::string> seeding_warnings(std::size_t drop, const SeedingCheck& check,
                                          const std::vector<std::size_t>& surface_spec);

// Cells per side of a generated slope plate (2 triangles each): 8 x 8 = 128 triangles.
inline constexpr int kSlopePlateCells = 8;

// Memory a particle takes in a run, all arrays, neighbour lists and scratch together: 1.5 kB
// measured (maximum resident size of runs of 4169 and 33401 particles), rounded up.
inline constexpr double kBytesPerParticle = 2048;

// The particles the drops of `scene` seed at most (a lattice site per dx^3 within each sphere
// or box, none taken away by surfaces), computed without seeding them.
double estimated_particles(const scenes::Scene& scene);
// Half of this machine's memory at kBytesPerParticle each, at most 2^31 - 1 (the neighbour
// lists index particles with 32 bits).
std::size_t default_max_particles();

// Throws scenes::SceneError (bad parameters) or collision::MeshError (bad mesh file).
// `slope_cells` only changes how finely slope plates are cut (`droplet bench --plate-cells`).
// Before anything is built or seeded, a scene whose drops would seed more than `max_particles`
// (0: default_max_particles()) is refused with a SceneError naming the count, the memory, the
// limit and the override (`--max-particles`). The Simulation runs with scene.threads threads,
// or with `default_threads` for a scene with threads: 0 (0 too: OpenMP's own count), passed to
// it (Simulation's constructor), not set for the process.
BuiltScene build_scene(const scenes::Scene& scene, int slope_cells = kSlopePlateCells,
                       std::size_t max_particles = 0, int default_threads = 0);

// The triangle mesh of one surface of a scene, transformed into place, with its report.
// A mesh error is a collision::MeshError naming the file (a MeshSelectionError for parts /
// materials the file does not have).
collision::ImportedMesh import_surface(const scenes::SurfaceSpec& spec,
                                       int slope_cells = kSlopePlateCells);
collision::TriangleMesh build_surface(const scenes::SurfaceSpec& spec,
                                      int slope_cells = kSlopePlateCells);

}  // namespace droplet
