// What an imported mesh holds and what its import cleaned: `droplet inspect MESH`, and the
// lines `droplet run` prints for each surface of a scene.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "collision/triangle_mesh.h"
#include "scenes/scene.h"
#include "setup/setup.h"

namespace droplet {

// The report of one import as lines, each prefixed by `indent`: parts with their materials
// and triangle counts, materials, triangles and vertices with what was cleaned, bounding box
// in metres, boundary edges and loops, non-manifold edges.
void print_mesh_report(const collision::MeshReport& report, std::ostream& out,
                       const std::string& indent = "");

// Warnings about a surface placed in a scene (bounds in metres, as the simulation sees it):
// far larger than the domain (a file in mm read as m), smaller than one particle spacing, or
// entirely outside the domain. `label` names the surface ("surface 0 (plate)").
std::vector<std::string> surface_warnings(const Vec3& lo, const Vec3& hi, const Model& model,
                                          const std::string& label);

// What `droplet run` prints per surface once the scene is built: triangles and bounds, and
// for a mesh file what was cleaned, holes and non-manifold edges, and the warnings above.
void describe_surfaces(const BuiltScene& built, const scenes::Scene& scene, std::ostream& log);

// `droplet inspect FILE [--units m|cm|mm|in] [--up-axis y|z]`: prints the report of `file` to
// `out` and returns 0, or prints "error: ..." (naming the file) to `err` and returns 1.
int inspect_command(const std::string& file, const std::string& units, const std::string& up_axis,
                    std::ostream& out, std::ostream& err);

}  // namespace droplet
