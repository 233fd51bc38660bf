#include "render/surface.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "render/image.h"

namespace droplet::render {

namespace {

// Cubic B-spline (Monaghan), 3D, support 2h, integral 1.
double cubic_spline(double r, double h) {
  const double q = r / h;
  const double sigma = 1.0 / (std::numbers::pi * h * h * h);
  if (q < 1.0) return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
  if (q < 2.0) {
    const double t = 2.0 - q;
    return sigma * 0.25 * t * t * t;
  }
  return 0.0;
}

// Corner c of a cube (bits: x = 1, y = 2, z = 4). The six tetrahedra around the diagonal 0-7:
// 0, one axis, two axes, 7, for each order of the axes. Any two corners of one tetrahedron are
// ordered (one's bits contain the other's), so every tetrahedron edge runs from a grid node
// towards +x/+y/+z and is named by its lower node and the bits of the step.
constexpr int kTetrahedra[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                   {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

struct Grid {
  Vec3 origin;
  double spacing = 0;
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> phi;
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
  Vec3 node(int i, int j, int k) const { return origin + spacing * Vec3(i, j, k); }
};

// The level set phi = level of `grid` by marching tetrahedra, with a unit normal per vertex from
// -grad phi, and |grad phi| (1/m) per vertex in `slope`.
WaterSurface extract(const Grid& grid, double level, std::vector<double>& slope) {
  WaterSurface out;
  out.mesh.name = "water";
  out.iso_level = level;
  slope.clear();
  // The gradient of phi at a node by central differences (every cut edge is at least two cells
  // from the grid's boundary, so both neighbours exist). Normals from it are smooth across the
  // surface; normals averaged from the triangles are not, as marching tetrahedra makes slivers.
  auto gradient = [&](int i, int j, int k) {
    auto at = [&](int a, int b, int c) {
      return static_cast<double>(
          grid.phi[grid.index(std::clamp(a, 0, grid.nx - 1), std::clamp(b, 0, grid.ny - 1),
                              std::clamp(c, 0, grid.nz - 1))]);
    };
    return Vec3(at(i + 1, j, k) - at(i - 1, j, k), at(i, j + 1, k) - at(i, j - 1, k),
                at(i, j, k + 1) - at(i, j, k - 1));
  };
  // One vertex per cut tetrahedron edge, shared by every tetrahedron around that edge.
  std::unordered_map<std::uint64_t, int> edge_vertex;
  auto vertex_on = [&](std::size_t low_node, int step_bits, const Eigen::Vector3i& a,
                       const Eigen::Vector3i& b, double phi_a, double phi_b) {
    const std::uint64_t key = static_cast<std::uint64_t>(low_node) * 8 + step_bits;
    const auto [it, added] =
        edge_vertex.try_emplace(key, static_cast<int>(out.mesh.vertices.size()));
    if (added) {
      const double t = std::clamp((level - phi_a) / (phi_b - phi_a), 0.0, 1.0);
      const Vec3 xa = grid.node(a.x(), a.y(), a.z()), xb = grid.node(b.x(), b.y(), b.z());
      out.mesh.vertices.push_back(xa + t * (xb - xa));
      const Vec3 ga = gradient(a.x(), a.y(), a.z()), gb = gradient(b.x(), b.y(), b.z());
      const Vec3 n = -(ga + t * (gb - ga));  // phi falls outwards
      out.normals.push_back(n.squaredNorm() > 0 ? Vec3(n.normalized()) : Vec3(0, 0, 1));
      slope.push_back(n.norm() / (2.0 * grid.spacing));
    }
    return it->second;
  };

  for (int k = 0; k + 1 < grid.nz; ++k)
    for (int j = 0; j + 1 < grid.ny; ++j)
      for (int i = 0; i + 1 < grid.nx; ++i) {
        std::size_t node[8];
        double phi[8];
        bool inside[8];
        int inside_count = 0;
        for (int c = 0; c < 8; ++c) {
          node[c] = grid.index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          phi[c] = grid.phi[node[c]];
          inside[c] = phi[c] >= level;
          inside_count += inside[c];
        }
        if (inside_count == 0 || inside_count == 8) continue;
        auto corner_index = [&](int c) {
          return Eigen::Vector3i(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        };
        auto corner = [&](int c) {
          const Eigen::Vector3i n = corner_index(c);
          return grid.node(n.x(), n.y(), n.z());
        };
        for (const auto& tet : kTetrahedra) {
          int in[4], out_[4], n_in = 0, n_out = 0;
          for (int v : tet) (inside[v] ? in[n_in++] : out_[n_out++]) = v;
          if (n_in == 0 || n_out == 0) continue;
          auto cut = [&](int a, int b) {  // vertex on the edge between corners a and b
            const int low = (a & b) == a ? a : b, high = low == a ? b : a;
            return vertex_on(node[low], high ^ low, corner_index(a), corner_index(b), phi[a],
                             phi[b]);
          };
          auto mid = [&](int a, int b) -> Vec3 { return 0.5 * (corner(a) + corner(b)); };
          // Orientation from the edge midpoints (never degenerate), so that every triangle faces
          // from the inside corners to the outside ones.
          Vec3 in_centre = Vec3::Zero(), out_centre = Vec3::Zero();
          for (int q = 0; q < n_in; ++q) in_centre += corner(in[q]) / n_in;
          for (int q = 0; q < n_out; ++q) out_centre += corner(out_[q]) / n_out;
          const Vec3 outward = out_centre - in_centre;
          auto emit = [&](int va, int vb, int vc, const Vec3& ma, const Vec3& mb, const Vec3& mc) {
            if ((mb - ma).cross(mc - ma).dot(outward) < 0) std::swap(vb, vc);
            out.mesh.triangles.emplace_back(va, vb, vc);
          };
          if (n_in == 1 || n_out == 1) {
            // One corner apart from the other three: a triangle around it.
            const int apart = n_in == 1 ? in[0] : out_[0];
            int others[3], n = 0;
            for (int v : tet)
              if (v != apart) others[n++] = v;
            emit(cut(apart, others[0]), cut(apart, others[1]), cut(apart, others[2]),
                 mid(apart, others[0]), mid(apart, others[1]), mid(apart, others[2]));
          } else {
            // Two and two: a quadrilateral a0b0, a0b1, a1b1, a1b0, split along a0b0-a1b1.
            const int a0 = in[0], a1 = in[1], b0 = out_[0], b1 = out_[1];
            const int q[4] = {cut(a0, b0), cut(a0, b1), cut(a1, b1), cut(a1, b0)};
            const Vec3 m[4] = {mid(a0, b0), mid(a0, b1), mid(a1, b1), mid(a1, b0)};
            emit(q[0], q[1], q[2], m[0], m[1], m[2]);
            emit(q[0], q[2], q[3], m[0], m[2], m[3]);
          }
        }
      }

  return out;
}

}  // namespace

WaterSurface water_surface(std::span<const Vec3> positions, const SurfaceSettings& settings) {
  if (positions.empty()) {
    WaterSurface none;
    none.mesh.name = "water";
    return none;
  }
  const double dx = settings.particle_spacing;
  const double h = settings.smoothing_factor * dx;
  const double support = 2.0 * h;
  const double volume = dx * dx * dx;

  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& x : positions) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  Grid grid;
  grid.spacing = settings.grid_factor * dx;
  const double pad = support + 2.0 * grid.spacing;
  grid.origin = lo - Vec3::Constant(pad);
  const Vec3 size = hi - lo + Vec3::Constant(2.0 * pad);
  grid.nx = static_cast<int>(std::ceil(size.x() / grid.spacing)) + 1;
  grid.ny = static_cast<int>(std::ceil(size.y() / grid.spacing)) + 1;
  grid.nz = static_cast<int>(std::ceil(size.z() / grid.spacing)) + 1;
  grid.phi.assign(static_cast<std::size_t>(grid.nx) * grid.ny * grid.nz, 0.0f);

  // Scatter each particle's kernel onto the nodes within its support.
  const int reach = static_cast<int>(std::ceil(support / grid.spacing));
  for (const Vec3& x : positions) {
    const Vec3 g = (x - grid.origin) / grid.spacing;
    const int ci = static_cast<int>(std::lround(g.x())), cj = static_cast<int>(std::lround(g.y())),
              ck = static_cast<int>(std::lround(g.z()));
    for (int k = std::max(ck - reach, 0); k <= std::min(ck + reach, grid.nz - 1); ++k)
      for (int j = std::max(cj - reach, 0); j <= std::min(cj + reach, grid.ny - 1); ++j)
        for (int i = std::max(ci - reach, 0); i <= std::min(ci + reach, grid.nx - 1); ++i) {
          const double r2 = (grid.node(i, j, k) - x).squaredNorm();
          if (r2 < support * support)
            grid.phi[grid.index(i, j, k)] +=
                static_cast<float>(volume * cubic_spline(std::sqrt(r2), h));
        }
  }

  // The level: given, or automatic. Automatic starts from the level above which N dx^3 /
  // spacing^3 nodes lie (each node standing for a cell of spacing^3), then corrects it by Newton
  // steps on the enclosed volume of the final (smoothed) mesh, dV/dlevel = -sum of area /
  // |grad phi| over the surface, until within 0.2% of N dx^3 (at most three steps). The node count
  // alone is biased where a flat face lies along a grid plane (a block: 4%).
  const double target = static_cast<double>(positions.size()) * volume;
  double level = settings.iso_level;
  const bool automatic = level <= 0.0;
  if (automatic) {
    const double cells = target / (grid.spacing * grid.spacing * grid.spacing);
    const std::size_t count =
        std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(cells)), 1, grid.phi.size());
    std::vector<float> sorted = grid.phi;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(count - 1),
                     sorted.end(), std::greater<float>());
    level = static_cast<double>(sorted[count - 1]);
  }
  constexpr double kLowest = 0.05, kHighest = 0.95;  // automatic levels are kept in between
  level = std::clamp(level, kLowest, kHighest);
  std::vector<double> slope;
  WaterSurface out;
  for (int attempt = 0;; ++attempt) {
    out = extract(grid, level, slope);
    taubin_smooth(out.mesh, settings.taubin_iterations, settings.taubin_lambda, settings.taubin_mu);
    if (!automatic || attempt == 3 || out.mesh.triangles.empty()) break;
    const double enclosed = enclosed_volume(out.mesh);
    if (std::abs(enclosed - target) <= 0.002 * target) break;
    double rate = 0.0;  // -dV/dlevel, m^3
    for (const Eigen::Vector3i& t : out.mesh.triangles) {
      const Vec3& p0 = out.mesh.vertices[t[0]];
      const double area =
          0.5 * (out.mesh.vertices[t[1]] - p0).cross(out.mesh.vertices[t[2]] - p0).norm();
      double inverse_slope = 0.0;
      for (int c = 0; c < 3; ++c)
        inverse_slope += slope[t[c]] > 0 ? 1.0 / (3.0 * slope[t[c]]) : 0.0;
      rate += area * inverse_slope;
    }
    if (!(rate > 0.0)) break;
    const double next = std::clamp(level + (enclosed - target) / rate, kLowest, kHighest);
    if (next == level) break;
    level = next;
  }
  return out;
}

void taubin_smooth(collision::TriangleMesh& mesh, int iterations, double lambda, double mu) {
  if (iterations <= 0 || mesh.vertices.empty()) return;
  // Each vertex's neighbours, once each (an edge appears in two triangles).
  const std::size_t n = mesh.vertices.size();
  std::vector<std::vector<int>> neighbours(n);
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      const int a = t[c], b = t[(c + 1) % 3];
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  for (auto& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  std::vector<Vec3> moved(n);
  auto step = [&](double factor) {
    for (std::size_t v = 0; v < n; ++v) {
      if (neighbours[v].empty()) {
        moved[v] = mesh.vertices[v];
        continue;
      }
      Vec3 mean = Vec3::Zero();
      for (int w : neighbours[v]) mean += mesh.vertices[w];
      mean /= static_cast<double>(neighbours[v].size());
      moved[v] = mesh.vertices[v] + factor * (mean - mesh.vertices[v]);
    }
    mesh.vertices.swap(moved);
  };
  for (int i = 0; i < iterations; ++i) {
    step(lambda);
    step(mu);
  }
}

double enclosed_volume(const collision::TriangleMesh& mesh) {
  double six_volume = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    six_volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  }
  return six_volume / 6.0;
}

bool is_watertight(const collision::TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  // Directed edge (a, b) -> how often; closed and consistently oriented: each directed edge once,
  // and its reverse once.
  std::map<std::pair<int, int>, int> directed;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) {
      const int a = t[c], b = t[(c + 1) % 3];
      if (a == b) return false;
      if (++directed[{a, b}] > 1) return false;
    }
  }
  for (const auto& [edge, count] : directed) {
    if (!directed.contains({edge.second, edge.first})) return false;
  }
  return true;
}

void write_ply(const std::filesystem::path& path, const WaterSurface& surface) {
  static_assert(std::endian::native == std::endian::little, "PLY written as the host's floats");
  std::ostringstream out;
  out << "ply\nformat binary_little_endian 1.0\ncomment droplet water surface, metres\n"
      << "element vertex " << surface.mesh.vertices.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "element face " << surface.mesh.triangles.size() << "\n"
      << "property list uchar int vertex_indices\nend_header\n";
  for (std::size_t i = 0; i < surface.mesh.vertices.size(); ++i) {
    const Vec3& x = surface.mesh.vertices[i];
    const Vec3& n = surface.normals[i];
    const float values[6] = {static_cast<float>(x.x()), static_cast<float>(x.y()),
                             static_cast<float>(x.z()), static_cast<float>(n.x()),
                             static_cast<float>(n.y()), static_cast<float>(n.z())};
    out.write(reinterpret_cast<const char*>(values), sizeof values);
  }
  for (const Eigen::Vector3i& t : surface.mesh.triangles) {
    const char three = 3;
    const std::int32_t indices[3] = {t[0], t[1], t[2]};
    out.write(&three, 1);
    out.write(reinterpret_cast<const char*>(indices), sizeof indices);
  }
  write_file_whole(path, out.view());
}

}  // namespace droplet::render
