// One pseudo-colour picture of a frame: the solid surfaces in grey, the particles as shaded
// spheres coloured by a value, a colour bar with its units and the simulated time.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "collision/triangle_mesh.h"
#include "render/image.h"
#include "render/raster.h"

namespace droplet::render {

struct PictureSettings {
  int width = 1280, height = 720;  // pixels
  Camera camera;
  double value_min = 0.0, value_max = 1.0;  // colour bar range (fixed over a run)
  std::string value_title = "temperature (degC)";
  double time = 0.0;                 // s, written in the corner
  double particle_radius = 1.65e-4;  // m, half the particle spacing: touching spheres
  double checker_m = 1e-3;           // m, the checker on solid surfaces (1 mm); 0: plain
};

// NaN values are drawn in kNoValue grey. positions and values have the same length.
Image draw_particles(const PictureSettings& settings, std::span<const Vec3> positions,
                     std::span<const double> values,
                     const std::vector<collision::TriangleMesh>& surfaces);

// Text scale that keeps labels readable: 2 at 720 pixels high, at least 1.
int text_scale_for(int height);

// "t = 0.350 s": as many decimals as a frame interval needs to tell frames apart (3).
std::string time_text(double time_s);

}  // namespace droplet::render
