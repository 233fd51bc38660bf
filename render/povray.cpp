#include "render/povray.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "render/image.h"

namespace droplet::render {

namespace {

constexpr double kMillimetres = 1000.0;

// <x, z, y> in mm: our right-handed z-up to POV-Ray's left-handed y-up.
std::string pov_vector(const Vec3& v, double scale = kMillimetres) {
  char text[96];
  std::snprintf(text, sizeof text, "<%.6g,%.6g,%.6g>", scale * v.x(), scale * v.z(), scale * v.y());
  return text;
}

void write_mesh2(std::ostream& out, const collision::TriangleMesh& mesh,
                 const std::vector<Vec3>* normals) {
  out << "mesh2 {\n  vertex_vectors { " << mesh.vertices.size();
  for (const Vec3& v : mesh.vertices) out << ",\n    " << pov_vector(v);
  out << "\n  }\n";
  if (normals != nullptr) {
    out << "  normal_vectors { " << normals->size();
    for (const Vec3& n : *normals) out << ",\n    " << pov_vector(n, 1.0);
    out << "\n  }\n";
  }
  out << "  face_indices { " << mesh.triangles.size();
  for (const Eigen::Vector3i& t : mesh.triangles)
    out << ",\n    <" << t[0] << ',' << t[1] << ',' << t[2] << '>';
  out << "\n  }\n";
}

}  // namespace

void write_povray_scene(const std::filesystem::path& path, const PovrayFrame& frame,
                        const WaterSurface& water,
                        const std::vector<collision::TriangleMesh>& surfaces) {
  std::ostringstream out;
  const Camera& c = frame.camera;
  const double aspect = static_cast<double>(frame.width) / frame.height;
  // POV-Ray's angle is the horizontal field of view; ours is vertical.
  const double half_v = 0.5 * c.fov_deg * std::numbers::pi / 180.0;
  const double fov_h = 2.0 * std::atan(std::tan(half_v) * aspect) * 180.0 / std::numbers::pi;
  const Vec3 view = c.look_at - c.eye;
  const double distance = view.norm();

  // The lowest point of the solid (or the water), for the floor under everything.
  double floor_z = std::numeric_limits<double>::infinity();
  for (const auto& mesh : surfaces)
    for (const Vec3& v : mesh.vertices) floor_z = std::min(floor_z, v.z());
  for (const Vec3& v : water.mesh.vertices) floor_z = std::min(floor_z, v.z());
  if (!std::isfinite(floor_z)) floor_z = c.look_at.z();
  floor_z -= 0.002;

  char comment[96];
  std::snprintf(comment, sizeof comment, "// droplet frame, t = %.6g s; units mm, y up\n",
                frame.time);
  out << comment << "#version 3.7;\n"
      << "global_settings { assumed_gamma 1.0 max_trace_level 20 }\n"
      << "camera {\n  perspective\n  location " << pov_vector(c.eye) << "\n  sky "
      << pov_vector(c.up, 1.0) << "\n  right x*" << aspect << "\n  angle " << fov_h
      << "\n  look_at " << pov_vector(c.look_at)
      << "\n}\n"
      // A key light above and behind the camera's left, and a dimmer fill from the right.
      << "light_source { " << pov_vector(c.eye + 2.0 * distance * Vec3(-0.4, -0.3, 1.0))
      << " color rgb <1,1,1> }\n"
      << "light_source { " << pov_vector(c.eye + 2.0 * distance * Vec3(0.6, 0.2, 0.5))
      << " color rgb <0.35,0.35,0.4> shadowless }\n"
      << "sky_sphere { pigment { gradient y color_map { [0 color rgb <0.85,0.89,0.95>] "
         "[1 color rgb <0.45,0.6,0.85>] } } }\n"
      << "plane { y, " << kMillimetres * floor_z
      << " pigment { checker color rgb <0.82,0.82,0.8> color rgb <0.62,0.62,0.6> scale 2 } "
         "finish { diffuse 0.8 } }\n";
  for (const auto& mesh : surfaces) {
    if (mesh.triangles.empty()) continue;
    write_mesh2(out, mesh, nullptr);
    out << "  texture { pigment { color rgb <0.62,0.64,0.66> } finish { diffuse 0.75 specular 0.15 "
           "} }\n"
        << "}\n";
  }
  if (!water.mesh.triangles.empty()) {
    write_mesh2(out, water.mesh, &water.normals);
    // A closed mesh with an inside: POV-Ray then treats it as a solid with an interior (ior).
    out << "  inside_vector <0,1,0>\n";
    out << "  material {\n"
        << "    texture { pigment { color rgbf <0.96,0.98,1.0,0.92> }\n"
        << "              finish { ambient 0 diffuse 0.05 reflection { 0.03, 0.9 fresnel on }\n"
        << "                       specular 0.9 roughness 0.002 conserve_energy } }\n"
        << "    interior { ior 1.33 fade_distance 2 fade_power 1001 fade_color <0.85,0.93,1.0> }\n"
        << "  }\n}\n";
  }
  write_file_whole(path, out.view());
}

}  // namespace droplet::render
