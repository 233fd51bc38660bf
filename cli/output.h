// What a run leaves in its output folder:
//   frames/frame_NNNNN.vtp  particles with their fields (VTK PolyData, one file per frame)
//   droplet.pvd             the frame series with times, for ParaView
//   surfaces.vtp            the solid surfaces
//   series.csv              one row per frame (columns in docs/scene-format.md)
//   scene.yaml              the scene as run, every default filled in
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "collision/triangle_mesh.h"
#include "engine/measure.h"
#include "engine/simulation.h"
#include "scenes/scene.h"

namespace droplet {

// One row of series.csv.
struct FrameSummary {
  double time = 0;               // s
  std::size_t particles = 0;
  std::size_t evaporated = 0;
  std::size_t left_domain = 0;
  double temp_mean = 0, temp_min = 0, temp_max = 0;  // degC
  Vec3 centroid = Vec3::Zero();  // m
  double speed_mean = 0;         // m/s, mean particle speed
  Vec3 centroid_velocity = Vec3::Zero();  // m/s, mean particle velocity
  std::size_t contact_particles = 0;  // touching a surface
  std::size_t surface_particles = 0;  // N_i < N
  double kinetic_energy = 0;     // J
  // Contact angles, base radius, height, wetted area and volume of the largest drop
  // (engine/measure.h); NaN where undefined, written as `nan`.
  DropMeasures drop;
};

FrameSummary summarize(const Simulation& sim);

void write_particles_vtp(const std::filesystem::path& path, const Particles& p);
void write_surfaces_vtp(const std::filesystem::path& path,
                        const std::vector<collision::TriangleMesh>& surfaces);

class RunOutput {
 public:
  RunOutput(std::filesystem::path dir, const scenes::Scene& scene,
            const std::vector<collision::TriangleMesh>& surfaces);
  void write_frame(const Simulation& sim);
  const std::filesystem::path& dir() const { return dir_; }
  int frames() const { return frame_; }

 private:
  void write_pvd() const;

  std::filesystem::path dir_;
  std::ofstream series_;
  std::vector<std::pair<double, std::string>> frame_files_;
  int frame_ = 0;
};

}  // namespace droplet
