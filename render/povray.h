// A POV-Ray 3.7 scene of one frame: the water surface as a smooth mesh2 of refracting water
// (ior 1.33), the solid surfaces as grey mesh2, a camera, two lights, a floor plane and a sky.
//
// Coordinates are written in millimetres with y and z exchanged: POV-Ray is left-handed with y
// up, our frame is right-handed with z up, and swapping two axes is exactly that change (the
// picture is not mirrored). The file includes nothing (no colors.inc), so povray alone, without
// its include files, renders it.
#pragma once

#include <filesystem>
#include <vector>

#include "collision/triangle_mesh.h"
#include "render/raster.h"
#include "render/surface.h"

namespace droplet::render {

struct PovrayFrame {
  Camera camera;                   // as the pseudo-colour images
  int width = 1280, height = 720;  // for the camera's aspect ratio
  double time = 0.0;               // s, in a comment
};

void write_povray_scene(const std::filesystem::path& path, const PovrayFrame& frame,
                        const WaterSurface& water,
                        const std::vector<collision::TriangleMesh>& surfaces);

}  // namespace droplet::render
