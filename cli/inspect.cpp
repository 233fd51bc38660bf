#include "cli/inspect.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <sstream>

namespace droplet {

namespace {

std::string vec_text(const Vec3& v) {
  std::ostringstream s;
  s.precision(6);
  // + 0.0 turns -0 into 0.
  s << "[" << v.x() + 0.0 << ", " << v.y() + 0.0 << ", " << v.z() + 0.0 << "]";
  return s.str();
}

std::string number(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}

std::string plural(std::size_t n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string quoted_or_unnamed(const std::string& s) {
  return s.empty() ? "(unnamed)" : "\"" + s + "\"";
}

// Factor by which a mesh of largest extent `size` exceeds the domain before we warn: a drop
// domain is a few cm, and a mm file read as m comes out 1000 times too large.
constexpr double kFarLargerFactor = 10.0;

}  // namespace

void print_mesh_report(const collision::MeshReport& r, std::ostream& out,
                       const std::string& indent) {
  out << indent << "parts (assimp meshes): " << r.parts.size() << "\n";
  std::vector<std::string> materials;
  for (const collision::MeshPart& p : r.parts) {
    out << indent << "  " << quoted_or_unnamed(p.name) << ", material "
        << quoted_or_unnamed(p.material) << ": " << plural(p.triangles, "triangle", "triangles")
        << (p.selected ? "" : " (not selected)") << "\n";
    if (std::find(materials.begin(), materials.end(), p.material) == materials.end())
      materials.push_back(p.material);
  }
  out << indent << "materials: ";
  for (std::size_t i = 0; i < materials.size(); ++i)
    out << (i ? ", " : "") << quoted_or_unnamed(materials[i]);
  out << "\n";
  out << indent << "triangles: " << r.triangles << " (dropped " << r.dropped
      << " without area), vertices: " << r.vertices << " (welded " << r.welded
      << " duplicates closer than " << number(r.weld_tolerance) << " m)\n";
  out << indent << "bounding box: " << vec_text(r.bounds_min) << " .. " << vec_text(r.bounds_max)
      << " m, size " << vec_text(r.bounds_max - r.bounds_min) << " m\n";
  out << indent << "holes: " << r.holes << " boundary " << (r.holes == 1 ? "loop" : "loops") << " ("
      << plural(r.boundary_edges, "boundary edge", "boundary edges")
      << "; an open sheet has 1, its rim), non-manifold edges: " << r.non_manifold_edges
      << " (not repaired)\n";
}

std::vector<std::string> surface_warnings(const Vec3& lo, const Vec3& hi, const Model& model,
                                          const std::string& label) {
  std::vector<std::string> warnings;
  const double size = (hi - lo).maxCoeff();
  const double domain = (model.domain_max - model.domain_min).maxCoeff();
  const double dx = model.fluid.particle_spacing;
  if (size > kFarLargerFactor * domain) {
    warnings.push_back(label + " is " + number(size) + " m across, " + number(size / domain) +
                       " times the domain (" + number(domain) +
                       " m): is the file in mm or cm? set units: mm (or scale)");
  }
  if (size < dx) {
    warnings.push_back(label + " is only " + number(size) +
                       " m across, less than one particle spacing (" + number(dx) +
                       " m): a drop cannot sit on it; check units / scale");
  }
  if ((hi.array() < model.domain_min.array()).any() ||
      (lo.array() > model.domain_max.array()).any()) {
    warnings.push_back(label + " lies entirely outside the domain " + vec_text(model.domain_min) +
                       " .. " + vec_text(model.domain_max) +
                       " m, where particles are removed: no drop can reach it");
  }
  return warnings;
}

void describe_surfaces(const BuiltScene& built, const scenes::Scene& scene, std::ostream& log) {
  for (std::size_t i = 0; i < built.surfaces.size(); ++i) {
    const collision::TriangleMesh& mesh = built.surfaces[i];
    const Vec3 lo = mesh.bounds_min(), hi = mesh.bounds_max();
    log << "surface " << i << " (" << mesh.name << "): " << mesh.triangles.size()
        << " triangles, bounds " << vec_text(lo) << " .. " << vec_text(hi) << " m\n";
    const std::size_t spec = i < built.surface_spec.size() ? built.surface_spec[i] : i;
    if (spec < scene.surfaces.size() &&
        scene.surfaces[spec].kind == scenes::SurfaceSpec::Kind::mesh && i < built.reports.size()) {
      const collision::MeshReport& r = built.reports[i];
      log << "  cleaned: welded " << r.welded << " duplicate vertices, dropped " << r.dropped
          << " triangles without area; " << plural(r.holes, "boundary loop", "boundary loops")
          << " (" << plural(r.boundary_edges, "edge", "edges") << "), " << r.non_manifold_edges
          << " non-manifold edges\n";
      if (r.parts.size() > 1) {
        log << "  parts:";
        for (const collision::MeshPart& p : r.parts) {
          if (!p.selected) continue;
          log << " " << quoted_or_unnamed(p.name) << " (" << quoted_or_unnamed(p.material) << ", "
              << p.triangles << ")";
        }
        log << "\n";
      }
    }
    const std::string label = "surface " + std::to_string(i) + " (" + mesh.name + ")";
    for (const std::string& w : surface_warnings(lo, hi, scene.model, label))
      log << "warning: " << w << "\n";
  }
}

int inspect_command(const std::string& file, const std::string& units, const std::string& up_axis,
                    std::ostream& out, std::ostream& err) {
  const std::array<std::pair<const char*, double>, 4> scales = {
      {{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"in", 0.0254}}};
  collision::MeshImportOptions options;
  const auto unit =
      std::find_if(scales.begin(), scales.end(), [&](const auto& s) { return units == s.first; });
  if (unit == scales.end()) {
    err << "error: --units: expected one of m | cm | mm | in, got \"" << units << "\"\n";
    return 1;
  }
  options.scale = unit->second;
  if (up_axis != "y" && up_axis != "z") {
    err << "error: --up-axis: expected y or z, got \"" << up_axis << "\"\n";
    return 1;
  }
  options.up_axis = up_axis == "y" ? collision::UpAxis::y : collision::UpAxis::z;
  try {
    const collision::ImportedMesh imported = collision::import_mesh(file, options);
    out << "file: " << file << " (units " << units << ", up axis " << up_axis << ")\n";
    print_mesh_report(imported.report, out);
    return 0;
  } catch (const std::exception& e) {  // MeshError names the file
    err << "error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace droplet
