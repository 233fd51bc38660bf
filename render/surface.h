// The water surface of a frame: a closed triangle mesh around the particles, from a smoothed
// particle field (docs/rendering.md).
//
//   phi(x) = sum_j dx^3 W(|x - x_j|, h)     W: the cubic B-spline kernel, support 2h, integral 1
//
// Each particle stands for a cube of volume dx^3, and W integrates to 1, so phi averages 1 inside
// a lattice of particles and 0 far from it; across a flat face, by the mirror symmetry of the
// lattice, phi = 1/2 halfway between the last particle layer and the next (empty) one. A wide
// kernel (h = 2 dx) averages the particles' disorder away, but the level 1/2 of a smoothed
// indicator shrinks a curved surface (by sigma^2 / R on a sphere, sigma^2 the kernel's variance
// per axis) and rounds edges, so by default the level is chosen per frame so that the surface
// encloses the particles' volume N dx^3 (from the grid: the level above which N dx^3 / spacing^3
// nodes lie). Taubin's lambda/mu smoothing of the mesh then removes what is left of the
// grid-scale ripple; it moves vertices only, so the mesh stays closed.
//
// The level set is extracted on a grid of spacing dx/2, padded by 2h + 2 cells beyond the
// particles so that phi = 0 (below any level) on the whole grid boundary and the surface is
// closed. Each grid cube is cut into the six tetrahedra around its main diagonal (Kuhn /
// Freudenthal), which tile space consistently, and each tetrahedron is cut by the level set
// (marching tetrahedra): no ambiguous cases, so no table choices that could leave holes between
// cubes, and vertices on shared grid edges are shared, so the mesh is watertight by
// construction.
#pragma once

#include <filesystem>
#include <span>
#include <vector>

#include "collision/triangle_mesh.h"

namespace droplet::render {

using Vec3 = Eigen::Vector3d;

struct SurfaceSettings {
  double particle_spacing = 3.3e-4;  // m, dx: volume dx^3 per particle
  double smoothing_factor = 2.0;     // h / dx: larger is smoother, but rounds edges more
  double grid_factor = 0.5;          // grid spacing / dx
  // The level of phi that is the surface; <= 0: automatic, the level at which the surface
  // encloses N dx^3 (clamped to [0.05, 0.95]).
  double iso_level = 0.0;
  int taubin_iterations = 10;  // lambda/mu pairs; 0: the raw marching-tetrahedra mesh
  double taubin_lambda = 0.5;  // shrinking step, 0 < lambda < 1
  double taubin_mu = -0.53;    // inflating step, mu < -lambda (pass band k = 0.1)
};

// Vertex normals (unit, outward) alongside the mesh, for smooth shading in POV-Ray.
struct WaterSurface {
  collision::TriangleMesh mesh;  // counter-clockwise seen from outside (the air)
  std::vector<Vec3> normals;     // one per vertex
  double iso_level = 0.0;        // the level of phi used
};

// The surface around `positions` (m); empty when there are no particles.
WaterSurface water_surface(std::span<const Vec3> positions, const SurfaceSettings& settings);

// Taubin's lambda/mu smoothing (uniform umbrella weights): `iterations` pairs of
// x += lambda L(x), x += mu L(x), L(x) = mean of the neighbours - x. A low-pass filter that,
// unlike plain Laplacian smoothing, does not shrink the mesh; connectivity is untouched.
void taubin_smooth(collision::TriangleMesh& mesh, int iterations, double lambda, double mu);

// Volume enclosed by a closed, outward-oriented mesh (divergence theorem), m^3.
double enclosed_volume(const collision::TriangleMesh& mesh);

// Every edge is shared by exactly two triangles, once in each direction (a closed, consistently
// oriented 2-manifold edge structure).
bool is_watertight(const collision::TriangleMesh& mesh);

// Binary little-endian PLY: float x y z nx ny nz per vertex (metres), int triangles.
void write_ply(const std::filesystem::path& path, const WaterSurface& surface);

}  // namespace droplet::render
