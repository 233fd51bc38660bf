// The solve runs on one thread, whatever the thread count, so its sums are always the same
// bits (Eigen's parallel sparse products, used before, spun two threads for nine times the CPU
// time of one at 75k unknowns on a busy machine).
#include "engine/vapour_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace droplet {

namespace {

// The fraction of a link on the air side is kept at least this: a surface passing a hair from
// an air cell's centre would give it a conductance without bound (and CG a worse condition);
// moving such a surface by a hundredth of a cell changes nothing measurable.
constexpr double kThetaMin = 0.01;

// One level of a nested vapour grid (VapourGrid::build_nested): its box [lo, hi) in its own
// cells on the lattice, its cell width, and per box cell whether the level holds it and its
// cell index.
struct NestedLevel {
  long lo[3], hi[3];
  double width;
  std::vector<std::int32_t> cell;  // per box cell: its index, -1 under a finer level
  std::vector<std::uint8_t> in;    // per box cell: the level holds it (or a finer one does)
};

long floor_half(long i) { return i >= 0 ? i / 2 : -((-i + 1) / 2); }

std::size_t level_dims(const NestedLevel& l, int a) {
  return static_cast<std::size_t>(l.hi[a] - l.lo[a]);
}

// The box cell of lattice cell idx, -1 outside the level's box.
std::ptrdiff_t box_of(const NestedLevel& l, const long idx[3]) {
  for (int a = 0; a < 3; ++a)
    if (idx[a] < l.lo[a] || idx[a] >= l.hi[a]) return -1;
  return static_cast<std::ptrdiff_t>(
      static_cast<std::size_t>(idx[0] - l.lo[0]) +
      level_dims(l, 0) * (static_cast<std::size_t>(idx[1] - l.lo[1]) +
                          level_dims(l, 1) * static_cast<std::size_t>(idx[2] - l.lo[2])));
}

// The boxes of the levels, from level 0's box [lo, hi) of cells of width h: each coarser level
// `margin` of its cells beyond the finer one's box, until the faces are `far_distance` from
// `centre`; each finer box rounded out to whole cells of the next.
std::vector<NestedLevel> nested_boxes(const long lo[3], const long hi[3], double h,
                                      const Vec3& anchor, const Vec3& centre, double far_distance,
                                      long margin) {
  std::vector<NestedLevel> levels;
  levels.push_back({{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}, h, {}, {}});
  auto reaches = [&](const NestedLevel& l) {
    for (int a = 0; a < 3; ++a) {
      const double reach = std::max(far_distance, 0.0);
      if (centre[a] - (anchor[a] + static_cast<double>(l.lo[a]) * l.width) < reach) return false;
      if (anchor[a] + static_cast<double>(l.hi[a]) * l.width - centre[a] < reach) return false;
    }
    return true;
  };
  while (!reaches(levels.back())) {
    if (levels.size() >= 24) throw std::invalid_argument("VapourGrid: too many nested levels");
    const NestedLevel& fine = levels.back();
    NestedLevel coarse;
    coarse.width = 2.0 * fine.width;
    for (int a = 0; a < 3; ++a) {
      coarse.lo[a] = floor_half(fine.lo[a]) - margin;
      coarse.hi[a] = -floor_half(-fine.hi[a]) + margin;
    }
    levels.push_back(coarse);
    // The finer box in whole cells of this one.
    NestedLevel& f = levels[levels.size() - 2];
    for (int a = 0; a < 3; ++a) {
      f.lo[a] = 2 * floor_half(f.lo[a]);
      f.hi[a] = -2 * floor_half(-f.hi[a]);
    }
  }
  return levels;
}

// Level 0 with liquid points: the cells within point_reach of one (per axis).
void hold_near_points(NestedLevel& l, std::span<const Vec3> points, double point_reach,
                      const Vec3& anchor, double h) {
  l.in.assign(level_dims(l, 0) * level_dims(l, 1) * level_dims(l, 2), 0);
  for (const Vec3& x : points) {
    long first[3], last[3];
    for (int a = 0; a < 3; ++a) {
      first[a] =
          std::max(l.lo[a], static_cast<long>(std::floor((x[a] - point_reach - anchor[a]) / h)));
      last[a] = std::min(l.hi[a] - 1,
                         static_cast<long>(std::floor((x[a] + point_reach - anchor[a]) / h)));
    }
    for (long k = first[2]; k <= last[2]; ++k)
      for (long j = first[1]; j <= last[1]; ++j)
        for (long i = first[0]; i <= last[0]; ++i) {
          const long idx[3] = {i, j, k};
          l.in[static_cast<std::size_t>(box_of(l, idx))] = 1;
        }
  }
}

// A coarser level: the cells under the finer level f, then widened by `margin` along each
// axis in turn.
void hold_around_finer(NestedLevel& l, const NestedLevel& f, long margin) {
  const std::size_t nx = level_dims(l, 0), ny = level_dims(l, 1), nz = level_dims(l, 2);
  l.in.assign(nx * ny * nz, 0);
  std::size_t box = 0;
  for (long k = l.lo[2]; k < l.hi[2]; ++k)
    for (long j = l.lo[1]; j < l.hi[1]; ++j)
      for (long i = l.lo[0]; i < l.hi[0]; ++i, ++box) {
        const long fine[3] = {2 * i, 2 * j, 2 * k};
        const std::ptrdiff_t b = box_of(f, fine);
        if (b >= 0 && f.in[static_cast<std::size_t>(b)]) l.in[box] = 1;
      }
  const std::size_t n[3] = {nx, ny, nz}, stride[3] = {1, nx, nx * ny};
  for (int a = 0; a < 3; ++a) {
    std::vector<std::uint8_t> wide(l.in.size(), 0);
    for (std::size_t c = 0; c < l.in.size(); ++c) {
      if (!l.in[c]) continue;
      const std::size_t at = (c / stride[a]) % n[a];
      const std::size_t from =
          at >= static_cast<std::size_t>(margin) ? at - static_cast<std::size_t>(margin) : 0;
      const std::size_t to = std::min(n[a] - 1, at + static_cast<std::size_t>(margin));
      for (std::size_t q = from; q <= to; ++q) wide[c + q * stride[a] - at * stride[a]] = 1;
    }
    l.in.swap(wide);
  }
}

// Whole cells of the next level: a block of 2 x 2 x 2 is held whole or not at all (the box's
// bounds are even).
void hold_whole_blocks(NestedLevel& l) {
  std::vector<std::uint8_t> block(l.in.size(), 0);
  std::size_t box = 0;
  for (long k = l.lo[2]; k < l.hi[2]; ++k)
    for (long j = l.lo[1]; j < l.hi[1]; ++j)
      for (long i = l.lo[0]; i < l.hi[0]; ++i, ++box) {
        if (!l.in[box]) continue;
        const long base[3] = {2 * floor_half(i), 2 * floor_half(j), 2 * floor_half(k)};
        for (int q = 0; q < 8; ++q) {
          const long idx[3] = {base[0] + (q & 1), base[1] + ((q >> 1) & 1), base[2] + (q >> 2)};
          block[static_cast<std::size_t>(box_of(l, idx))] = 1;
        }
      }
  l.in.swap(block);
}

// Whether level `level`'s cell idx lies under the finer level.
bool covered(const std::vector<NestedLevel>& levels, std::size_t level, const long idx[3]) {
  if (level == 0) return false;
  const NestedLevel& f = levels[level - 1];
  const long fine[3] = {2 * idx[0], 2 * idx[1], 2 * idx[2]};
  const std::ptrdiff_t b = box_of(f, fine);
  return b >= 0 && f.in[static_cast<std::size_t>(b)] != 0;
}

// A level's cell, -1 under a finer level, -2 beyond the level's region.
std::int32_t cell_at(const std::vector<NestedLevel>& levels, std::size_t level, const long idx[3]) {
  const NestedLevel& l = levels[level];
  const std::ptrdiff_t box = box_of(l, idx);
  if (box < 0 || !l.in[static_cast<std::size_t>(box)]) return -2;
  return l.cell[static_cast<std::size_t>(box)];
}

// Links: from each cell up each axis to the same level's neighbour, or beyond its box to the
// coarser cell there, or (outermost) an outer face; down each axis only where it leaves the box
// (within it, the neighbour below made the link up). A neighbour under a finer level links
// from the finer side. (Link and OuterFace are VapourGrid's.)
template <class Link, class OuterFace>
void link_levels(const std::vector<NestedLevel>& levels, std::vector<Link>& links,
                 std::vector<OuterFace>& outer) {
  for (std::size_t level = 0; level < levels.size(); ++level) {
    const NestedLevel& l = levels[level];
    for (long k = l.lo[2]; k < l.hi[2]; ++k)
      for (long j = l.lo[1]; j < l.hi[1]; ++j)
        for (long i = l.lo[0]; i < l.hi[0]; ++i) {
          const long idx[3] = {i, j, k};
          const std::int32_t c = cell_at(levels, level, idx);
          if (c < 0) continue;
          for (int a = 0; a < 3; ++a) {
            for (int up = 0; up < 2; ++up) {
              long next[3] = {i, j, k};
              next[a] += up ? 1 : -1;
              std::int32_t d = cell_at(levels, level, next);
              double distance = l.width;
              if (d == -1) continue;  // a finer cell: linked from its side
              if (d == -2) {
                if (level + 1 == levels.size()) {
                  outer.push_back({static_cast<std::uint32_t>(c), std::uint8_t(a), up != 0});
                  continue;
                }
                const long coarse[3] = {floor_half(next[0]), floor_half(next[1]),
                                        floor_half(next[2])};
                d = cell_at(levels, level + 1, coarse);
                if (d < 0) throw std::logic_error("VapourGrid: levels not nested");
                distance = 1.5 * l.width;
              } else if (!up) {
                continue;  // within the box: the cell below links up to this one
              }
              Link link;
              link.lower = static_cast<std::uint32_t>(up ? c : d);
              link.upper = static_cast<std::uint32_t>(up ? d : c);
              link.axis = static_cast<std::uint8_t>(a);
              link.area = l.width * l.width;
              link.distance = distance;
              links.push_back(link);
            }
          }
        }
  }
}

}  // namespace

// The operator over the unknowns, row by row (it is symmetric, so a row is also its column):
// the off-diagonal entries in the order of the cell's links, the diagonal apart.
struct VapourGrid::Solver {
  std::vector<std::uint32_t> start;   // row r's entries: [start[r], start[r + 1])
  std::vector<std::uint32_t> middle;  // the first of row r's entries right of the diagonal
  std::vector<std::uint32_t> column;
  std::vector<double> value;
  std::vector<double> diagonal;
  std::vector<std::uint32_t> unknown_cell;  // the cell of each unknown

  // y = A x
  void multiply(const std::vector<double>& x, std::vector<double>& y) const {
    const std::size_t n = diagonal.size();
    for (std::size_t r = 0; r < n; ++r) {
      double sum = diagonal[r] * x[r];
      for (std::uint32_t e = start[r]; e < start[r + 1]; ++e) sum += value[e] * x[column[e]];
      y[r] = sum;
    }
  }
  // Conjugate gradients for A x = b preconditioned by the symmetric Gauss-Seidel sweep M, in
  // Eisenstat's form; x is the start and gets the solution. Returns the iterations.
  int eisenstat_cg(const std::vector<double>& b, std::vector<double>& x, double tolerance,
                   int max_iterations) const;
};

// The preconditioner is one symmetric Gauss-Seidel sweep, M = (D + L) D^-1 (D + U), U = L^T:
// nothing to set up (the aggregation multigrid tried before paid its hierarchy at every
// re-sample, docs/performance.md). Against Jacobi, about 2.5 times fewer iterations for about
// twice the work of one (bench/bench_vapour.cpp); incomplete Cholesky took a third of Jacobi's
// iterations but three times its CPU time, the factorisation included.
// Eisenstat (1981, SIAM J. Sci. Stat. Comput. 2:1): with A = L + D + U and M as above,
// (D + U), CG on A x = b preconditioned by M makes the same iterates as CG on
// B y = (D + L)^-1 b, B = (D + L)^-1 A (D + U)^-1, x = (D + U)^-1 y, preconditioned by D; and
// since A = (D + L) + (D + U) - D, B p = t + (D + L)^-1 (p - D t) with t = (D + U)^-1 p: one
// backward and one forward sweep an iteration, where the plain form pays both sweeps and a
// product with A (bench_vapour: 30 % less time an iteration). x follows the iterates through t.
// The iteration stops when the residual in the norm of M^-1, (r' M^-1 r)^1/2 (rz below, at no
// cost), is `tolerance` times that of b: with M close to A, close to the energy norm of the
// error, which the fluxes' error follows more closely than the plain residual's.
int VapourGrid::Solver::eisenstat_cg(const std::vector<double>& b, std::vector<double>& x,
                                     double tolerance, int max_iterations) const {
  const std::size_t n = diagonal.size();
  std::vector<double> r(n), p(n), t(n), q(n);
  // r = (D + L)^-1 (b - U x) - x, the residual of B y = c at y = (D + U) x; c = (D + L)^-1 b
  // in q for b's norm.
  double b_norm = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double upper = 0.0;
    for (std::uint32_t e = middle[i]; e < start[i + 1]; ++e) upper += value[e] * x[column[e]];
    double sum = b[i] - upper, c = b[i];
    for (std::uint32_t e = start[i]; e < middle[i]; ++e) {
      sum -= value[e] * t[column[e]];
      c -= value[e] * q[column[e]];
    }
    t[i] = sum / diagonal[i];  // (D + L)^-1 (b - U x)
    q[i] = c / diagonal[i];
    b_norm += diagonal[i] * q[i] * q[i];
  }
  double rz = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = t[i] - x[i];
    p[i] = diagonal[i] * r[i];
    rz += r[i] * p[i];
  }
  const double threshold = tolerance * tolerance * b_norm;
  int iterations = 0;
  while (rz > threshold && iterations < max_iterations) {
    for (std::size_t i = n; i-- > 0;) {  // t = (D + U)^-1 p
      double sum = p[i];
      for (std::uint32_t e = middle[i]; e < start[i + 1]; ++e) sum -= value[e] * t[column[e]];
      t[i] = sum / diagonal[i];
    }
    double pq = 0.0;
    for (std::size_t i = 0; i < n; ++i) {  // q = t + (D + L)^-1 (p - D t), into q in place
      double sum = p[i] - diagonal[i] * t[i];
      for (std::uint32_t e = start[i]; e < middle[i]; ++e) sum -= value[e] * q[column[e]];
      q[i] = sum / diagonal[i];
    }
    for (std::size_t i = 0; i < n; ++i) q[i] += t[i], pq += p[i] * q[i];
    const double alpha = rz / pq;
    double rz_new = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += alpha * t[i];
      r[i] -= alpha * q[i];
      rz_new += diagonal[i] * r[i] * r[i];
    }
    ++iterations;
    const double beta = rz_new / rz;
    rz = rz_new;
    if (rz <= threshold) break;
    for (std::size_t i = 0; i < n; ++i) p[i] = diagonal[i] * r[i] + beta * p[i];
  }
  return iterations;
}

VapourGrid::~VapourGrid() = default;
VapourGrid::VapourGrid(VapourGrid&&) noexcept = default;
VapourGrid& VapourGrid::operator=(VapourGrid&&) noexcept = default;

VapourGrid::VapourGrid(const Vec3& core_lo, const Vec3& core_hi, const VapourGridLayout& layout,
                       const collision::ContactBackend* solids, std::optional<GridPlane> plane,
                       std::span<const Vec3> liquid_points, double point_reach)
    : layout_(layout), solver_(std::make_unique<Solver>()) {
  if (!(layout.cell_size > 0.0) || !(layout.stretch >= 1.0)) {
    throw std::invalid_argument("VapourGrid: cell size must be > 0 and stretch >= 1");
  }
  if (layout.nested_margin < 0 || layout.nested_margin % 2 != 0) {
    throw std::invalid_argument("VapourGrid: nested_margin must be 0 or an even count > 0");
  }
  if (layout.nested_margin > 0) {
    build_nested(core_lo, core_hi, plane, liquid_points, point_reach);
  } else {
    build_stretched(core_lo, core_hi, plane);
  }
  finish_links();
  solid_.assign(cell_count(), 0);
  liquid_.assign(cell_count(), 0);
  unknown_.assign(cell_count(), -1);
  if (solids) classify_solids(solids);
  find_components();
}

// The parts of the cells outside the solids that links not cut by a surface join (breadth
// first, serial), and whether each has an outer face.
void VapourGrid::find_components() {
  const std::size_t n = cell_count();
  component_.assign(n, -1);
  component_open_.clear();
  std::vector<std::size_t> queue;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (solid_[seed] || component_[seed] >= 0) continue;
    const auto id = static_cast<std::int32_t>(component_open_.size());
    component_open_.push_back(0);
    queue.assign(1, seed);
    component_[seed] = id;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::size_t c = queue[q];
      for (std::uint32_t s = first_[c]; s < first_[c + 1]; ++s) {
        const Link& l = links_[adjacent_[s]];
        if (l.blocked) continue;
        const std::size_t d = l.lower == c ? l.upper : l.lower;
        if (solid_[d] || component_[d] >= 0) continue;
        component_[d] = id;
        queue.push_back(d);
      }
    }
  }
  for (const OuterFace& f : outer_) {
    if (!solid_[f.cell]) component_open_[static_cast<std::size_t>(component_[f.cell])] = 1;
  }
}

// The core, whole cells from below core_lo to above core_hi along an axis, a face on the plane
// if given: the first face and the cell count.
static std::pair<double, std::size_t> core_cells(double lo, double hi, double h,
                                                 std::optional<double> plane) {
  double origin = lo;
  if (plane) origin = *plane - std::ceil((*plane - lo) / h) * h;
  return {origin, static_cast<std::size_t>(std::max(1.0, std::ceil((hi - origin) / h)))};
}

void VapourGrid::build_stretched(const Vec3& core_lo, const Vec3& core_hi,
                                 std::optional<GridPlane> plane) {
  const double h = layout_.cell_size;
  const Vec3 centre = 0.5 * (core_lo + core_hi);
  std::vector<double> face[3];
  std::size_t n[3], first[3];
  for (int a = 0; a < 3; ++a) {
    const auto [origin, cells] = core_cells(
        core_lo[a], core_hi[a], h,
        plane && plane->axis == a ? std::optional<double>(plane->coordinate) : std::nullopt);
    std::vector<double> below, core, above;
    for (std::size_t i = 0; i <= cells; ++i) core.push_back(origin + static_cast<double>(i) * h);
    // Beyond it, cells growing by `stretch` until the far distance is reached.
    const double reach = std::max(layout_.far_distance, 0.0);
    double width = h, x = core.front();
    while (centre[a] - x < reach) {
      width *= layout_.stretch;
      x -= width;
      below.push_back(x);
    }
    width = h, x = core.back();
    while (x - centre[a] < reach) {
      width *= layout_.stretch;
      x += width;
      above.push_back(x);
    }
    std::vector<double>& f = face[a];
    f.assign(below.rbegin(), below.rend());
    first[a] = f.size();
    f.insert(f.end(), core.begin(), core.end());
    f.insert(f.end(), above.begin(), above.end());
    n[a] = f.size() - 1;
    core_origin_[a] = origin;
    core_n_[a] = cells;
    outer_lo_[a] = f.front();
    outer_hi_[a] = f.back();
  }
  const std::size_t count = n[0] * n[1] * n[2];
  if (count >= (std::size_t{1} << 31)) throw std::invalid_argument("VapourGrid: too many cells");
  centre_.resize(count);
  width_.resize(count);
  const std::size_t stride[3] = {1, n[0], n[0] * n[1]};
  for (std::size_t k = 0; k < n[2]; ++k)
    for (std::size_t j = 0; j < n[1]; ++j)
      for (std::size_t i = 0; i < n[0]; ++i) {
        const std::size_t c = i + n[0] * (j + n[1] * k), idx[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          centre_[c][a] = 0.5 * (face[a][idx[a]] + face[a][idx[a] + 1]);
          width_[c][a] = face[a][idx[a] + 1] - face[a][idx[a]];
          const int b = (a + 1) % 3, e = (a + 2) % 3;
          if (idx[a] == 0)
            outer_.push_back({static_cast<std::uint32_t>(c), std::uint8_t(a), false});
          if (idx[a] + 1 == n[a]) {
            outer_.push_back({static_cast<std::uint32_t>(c), std::uint8_t(a), true});
            continue;
          }
          Link l;
          l.lower = static_cast<std::uint32_t>(c);
          l.upper = static_cast<std::uint32_t>(c + stride[a]);
          l.axis = static_cast<std::uint8_t>(a);
          l.area =
              (face[b][idx[b] + 1] - face[b][idx[b]]) * (face[e][idx[e] + 1] - face[e][idx[e]]);
          l.distance = 0.5 * (face[a][idx[a] + 2] - face[a][idx[a]]);
          links_.push_back(l);
        }
      }
  core_index_.resize(core_n_[0] * core_n_[1] * core_n_[2]);
  std::size_t box = 0;
  for (std::size_t k = 0; k < core_n_[2]; ++k)
    for (std::size_t j = 0; j < core_n_[1]; ++j)
      for (std::size_t i = 0; i < core_n_[0]; ++i, ++box) {
        core_index_[box] = static_cast<std::int32_t>(
            (first[0] + i) * stride[0] + (first[1] + j) * stride[1] + (first[2] + k) * stride[2]);
      }
}

// Level 0 is the core; level l + 1 has cells of twice the width of level l's, on the same
// lattice (a face of level l + 1 is a face of level l), and reaches `nested_margin` of its
// cells beyond level l's box on every side (level l's box rounded out to whole cells of level
// l + 1), until its faces are at the far distance from the core's centre. The cells of a level
// are those its box holds outside the next finer box. A fine cell at the edge of its level
// links to the coarse cell beyond through its own face, over the distance between the centres
// along the axis (1.5 fine widths): one conductance from both sides, so the operator stays
// symmetric and conserves the flux; where the field is smooth (away from the liquid) that
// first-order coupling costs what a stretched grid's cells of the same widths cost.
void VapourGrid::build_nested(const Vec3& core_lo, const Vec3& core_hi,
                              std::optional<GridPlane> plane, std::span<const Vec3> points,
                              double point_reach) {
  const double h = layout_.cell_size;
  const auto margin = static_cast<long>(layout_.nested_margin);
  const Vec3 centre = 0.5 * (core_lo + core_hi);
  // The lattice: level-l cell i spans [anchor + i h 2^l, anchor + (i + 1) h 2^l].
  Vec3 anchor;
  long lo[3], hi[3];  // level 0's box in its cells: [lo, hi)
  for (int a = 0; a < 3; ++a) {
    const auto [origin, cells] = core_cells(
        core_lo[a], core_hi[a], h,
        plane && plane->axis == a ? std::optional<double>(plane->coordinate) : std::nullopt);
    // On the plane's axis the lattice starts on the plane, so that every level has a face on it.
    const bool on_plane = plane && plane->axis == a;
    anchor[a] = on_plane ? plane->coordinate : origin;
    lo[a] = on_plane ? -static_cast<long>(std::lround((plane->coordinate - origin) / h)) : 0;
    hi[a] = lo[a] + static_cast<long>(cells);
    core_origin_[a] = origin;
    core_n_[a] = cells;
  }
  std::vector<NestedLevel> levels =
      nested_boxes(lo, hi, h, anchor, centre, layout_.far_distance, margin);
  // Level 0 may have grown to whole cells of level 1: the core is all of it.
  for (int a = 0; a < 3; ++a) {
    core_origin_[a] = anchor[a] + static_cast<double>(levels[0].lo[a]) * h;
    core_n_[a] = static_cast<std::size_t>(levels[0].hi[a] - levels[0].lo[a]);
  }
  // What each level holds. Level 0: with liquid points, only the cells within point_reach of
  // one (per axis), so that a film, or drops far apart, take fine cells only where the liquid
  // is; else its whole box. Level l + 1: the cells under level l, and `margin` of its cells
  // beyond them on every side; the outermost level all of its box. Each level's region is
  // rounded out to whole cells of the next coarser level.
  for (std::size_t level = 0; level < levels.size(); ++level) {
    NestedLevel& l = levels[level];
    if (level + 1 == levels.size() || (level == 0 && points.empty())) {
      l.in.assign(level_dims(l, 0) * level_dims(l, 1) * level_dims(l, 2), 1);
    } else if (level == 0) {
      hold_near_points(l, points, point_reach, anchor, h);
    } else {
      hold_around_finer(l, levels[level - 1], margin);
    }
    if (level + 1 < levels.size()) hold_whole_blocks(l);
  }
  // The cells, level by level, x fastest.
  for (std::size_t level = 0; level < levels.size(); ++level) {
    NestedLevel& l = levels[level];
    l.cell.assign(level_dims(l, 0) * level_dims(l, 1) * level_dims(l, 2), -1);
    std::size_t box = 0;
    for (long k = l.lo[2]; k < l.hi[2]; ++k)
      for (long j = l.lo[1]; j < l.hi[1]; ++j)
        for (long i = l.lo[0]; i < l.hi[0]; ++i, ++box) {
          const long idx[3] = {i, j, k};
          if (!l.in[box] || covered(levels, level, idx)) continue;
          if (centre_.size() >= (std::size_t{1} << 31) - 1) {
            throw std::invalid_argument("VapourGrid: too many cells");
          }
          l.cell[box] = static_cast<std::int32_t>(centre_.size());
          Vec3 x;
          for (int a = 0; a < 3; ++a)
            x[a] = anchor[a] + (static_cast<double>(idx[a]) + 0.5) * l.width;
          centre_.push_back(x);
          width_.push_back(Vec3::Constant(l.width));
        }
  }
  link_levels(levels, links_, outer_);
  outer_lo_ = outer_hi_ = anchor;
  for (int a = 0; a < 3; ++a) {
    outer_lo_[a] += static_cast<double>(levels.back().lo[a]) * levels.back().width;
    outer_hi_[a] += static_cast<double>(levels.back().hi[a]) * levels.back().width;
  }
  core_index_ = levels[0].cell;
  anchor_ = anchor;
  for (NestedLevel& l : levels) {
    LevelBox b;
    for (int a = 0; a < 3; ++a) b.lo[a] = l.lo[a], b.hi[a] = l.hi[a];
    b.width = l.width;
    b.cell = std::move(l.cell);
    levels_.push_back(std::move(b));
  }
}

std::int32_t VapourGrid::locate(const Vec3& x) const {
  for (const LevelBox& l : levels_) {
    long idx[3];
    bool inside = true;
    for (int a = 0; a < 3 && inside; ++a) {
      idx[a] = static_cast<long>(std::floor((x[a] - anchor_[a]) / l.width));
      inside = idx[a] >= l.lo[a] && idx[a] < l.hi[a];
    }
    if (!inside) continue;
    const auto n0 = static_cast<std::size_t>(l.hi[0] - l.lo[0]),
               n1 = static_cast<std::size_t>(l.hi[1] - l.lo[1]);
    const std::int32_t c = l.cell[static_cast<std::size_t>(idx[0] - l.lo[0]) +
                                  n0 * (static_cast<std::size_t>(idx[1] - l.lo[1]) +
                                        n1 * static_cast<std::size_t>(idx[2] - l.lo[2]))];
    if (c >= 0) return c;
  }
  return -1;
}

// Each cell's links, in the order of axis, below before above (and, with several finer cells
// on one side, in the order the links were made): the operator's rows sum in that order.
void VapourGrid::finish_links() {
  const std::size_t n = cell_count();
  first_.assign(n + 1, 0);
  for (const Link& l : links_) ++first_[l.lower + 1], ++first_[l.upper + 1];
  for (std::size_t c = 0; c < n; ++c) first_[c + 1] += first_[c];
  adjacent_.resize(first_[n]);
  std::vector<std::uint32_t> fill(first_.begin(), first_.end() - 1);
  for (std::size_t k = 0; k < links_.size(); ++k) {
    adjacent_[fill[links_[k].lower]++] = static_cast<std::uint32_t>(k);
    adjacent_[fill[links_[k].upper]++] = static_cast<std::uint32_t>(k);
  }
  for (std::size_t c = 0; c < n; ++c) {
    auto key = [&](std::uint32_t k) { return 2 * links_[k].axis + (links_[k].lower == c ? 1 : 0); };
    std::stable_sort(adjacent_.begin() + first_[c], adjacent_.begin() + first_[c + 1],
                     [&](std::uint32_t x, std::uint32_t y) { return key(x) < key(y); });
  }
}

bool VapourGrid::core_holds(const Vec3& lo, const Vec3& hi) const {
  for (int a = 0; a < 3; ++a) {
    const double end = core_origin_[a] + static_cast<double>(core_n_[a]) * layout_.cell_size;
    if (lo[a] < core_origin_[a] || hi[a] > end) return false;
  }
  return true;
}

bool VapourGrid::holds(std::span<const Vec3> points, double reach) const {
  const double h = layout_.cell_size;
  for (const Vec3& x : points) {
    long first[3], last[3];
    for (int a = 0; a < 3; ++a) {
      first[a] = static_cast<long>(std::floor((x[a] - reach - core_origin_[a]) / h));
      last[a] = static_cast<long>(std::floor((x[a] + reach - core_origin_[a]) / h));
      if (first[a] < 0 || last[a] >= static_cast<long>(core_n_[a])) return false;
    }
    for (long k = first[2]; k <= last[2]; ++k)
      for (long j = first[1]; j <= last[1]; ++j)
        for (long i = first[0]; i <= last[0]; ++i) {
          if (core_cell(static_cast<std::size_t>(i), static_cast<std::size_t>(j),
                        static_cast<std::size_t>(k)) < 0)
            return false;
        }
  }
  return true;
}

std::size_t VapourGrid::solid_cells() const {
  return static_cast<std::size_t>(std::count(solid_.begin(), solid_.end(), std::uint8_t{1}));
}

// Inside a closed surface: from the sign of the nearest surface point for the cells within
// reach of one, then carried into the cells beyond reach. A cell probed with a range at least
// as long as its links knows its side for certain; a cell beyond that range has no surface
// within a link of it, so the link to it from a probed cell crosses no surface and the side
// carries over. Links through open surfaces (no inside) are cut.
void VapourGrid::classify_solids(const collision::ContactBackend* solids) {
  const std::size_t n = cell_count();
  // 0 unknown, 1 outside (or near an open surface only), 2 inside a closed surface
  std::vector<std::uint8_t> side(n, 0);
  std::vector<std::uint8_t> near_open(n, 0);
  const auto count = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::int64_t cc = 0; cc < count; ++cc) {
    const auto c = static_cast<std::size_t>(cc);
    double longest = 0.0;
    for (std::uint32_t s = first_[c]; s < first_[c + 1]; ++s)
      longest = std::max(longest, links_[adjacent_[s]].distance);
    const double range = 1.01 * std::max(longest, width_[c].maxCoeff());
    const collision::SurfaceProbe probe = solids->probe(centre_[c], range);
    if (probe.surface < 0) continue;
    if (probe.open) {
      near_open[c] = 1;
      side[c] = 1;
    } else {
      side[c] = probe.signed_distance < 0.0 ? 2 : 1;
    }
  }
  // Cut links through open surfaces (both cells near one).
  if (solids->has_open_surfaces()) {
    const auto links = static_cast<std::int64_t>(links_.size());
#pragma omp parallel for schedule(dynamic, 256)
    for (std::int64_t kk = 0; kk < links; ++kk) {
      Link& l = links_[static_cast<std::size_t>(kk)];
      if (!near_open[l.lower] || !near_open[l.upper]) continue;
      if (solids->first_crossing(centre_[l.lower], centre_[l.upper]).surface >= 0) l.blocked = true;
    }
  }
  // Carry "inside" into the unknown cells it touches (breadth first, serial: a set, so the
  // order does not matter).
  std::vector<std::size_t> queue;
  for (std::size_t c = 0; c < n; ++c)
    if (side[c] == 2) queue.push_back(c);
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::size_t c = queue[q];
    for (std::uint32_t s = first_[c]; s < first_[c + 1]; ++s) {
      const Link& l = links_[adjacent_[s]];
      const std::size_t d = l.lower == c ? l.upper : l.lower;
      if (side[d] == 0) {
        side[d] = 2;
        queue.push_back(d);
      }
    }
  }
  for (std::size_t c = 0; c < n; ++c) solid_[c] = side[c] == 2;
}

void VapourGrid::sample_particles(const Particles& p, const CubicSplineKernel& kernel,
                                  double rest_density, const Vec3& far_centre) {
  const std::size_t n = cell_count();
  std::vector<double> colour(n, 0.0), weighted_t(n, 0.0);
  const double support = kernel.support();
  const double h = layout_.cell_size;
  const Vec3 origin = core_origin_;
  // Each particle (and its mirror image across a wall within reach) adds V W to the core
  // cells within the support on its side of that wall (the tangent plane at its nearest
  // point q, normal n): the liquid does not reach through a thin plate. Serial, in particle
  // order: the same sums whatever the threads.
  auto splat = [&](const Vec3& x, double volume, double t, bool walled, const Vec3& q,
                   const Vec3& normal) {
    std::size_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      const double first = std::ceil((x[a] - support - origin[a]) / h - 0.5);
      const double last = std::floor((x[a] + support - origin[a]) / h - 0.5);
      const double cells = static_cast<double>(core_n_[a]);
      if (last < 0.0 || first > cells - 1.0) return;
      lo[a] = static_cast<std::size_t>(std::max(first, 0.0));
      hi[a] = static_cast<std::size_t>(std::min(last, cells - 1.0));
    }
    for (std::size_t k = lo[2]; k <= hi[2]; ++k) {
      for (std::size_t j = lo[1]; j <= hi[1]; ++j) {
        for (std::size_t i = lo[0]; i <= hi[0]; ++i) {
          const std::int32_t cell = core_cell(i, j, k);
          if (cell < 0) continue;  // beyond the liquid's reach at the layout: no liquid here
          const auto c = static_cast<std::size_t>(cell);
          const Vec3 d = centre_[c] - x;
          const double r = d.norm();
          if (r >= support) continue;
          if (walled && (d + x - q).dot(normal) < 0.0) continue;
          const double w = volume * kernel.value(r);
          colour[c] += w;
          weighted_t[c] += w * t;
        }
      }
    }
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double volume = p.mass[i] / rest_density;
    const double d = p.wall_distance(i);
    const bool walled = p.wall_surface(i) >= 0 && d < support;
    const Vec3 q = walled ? Vec3(p.position[i] - d * p.wall_normal(i)) : Vec3::Zero();
    splat(p.position[i], volume, p.temperature[i], walled, q, p.wall_normal(i));
    if (walled) {
      splat(p.position[i] - 2.0 * d * p.wall_normal(i), volume, p.temperature[i], true, q,
            p.wall_normal(i));
    }
  }
  for (std::size_t c = 0; c < n; ++c) {
    if (colour[c] > 0.0) weighted_t[c] /= colour[c];
  }
  // The thin-patch limit: the colour spreads each particle's volume over the kernel's support
  // (2.6 dx), so over a patch one particle thick, or one whose particles have lost part of
  // their mass, no cell reaches 1/2 and the patch would never evaporate (a monolayer on a plate
  // peaks at 0.76 with its seeded mass, at 0.38 with half of it). Where no cell within one
  // cell of a particle's own is liquid, its own cell is: every particle lies next to liquid
  // cells, so it keeps exchanging vapour until it is gone. A particle of a drop a few particles
  // thick has liquid cells beside it anyway (its colour is about 0.77 at a full surface), so
  // this changes nothing there.
  const std::vector<std::uint8_t> patch = thin_patch_cells(p, colour);
  finish_sample(colour, weighted_t, &p, support, far_centre, patch);
}

std::vector<std::uint8_t> VapourGrid::thin_patch_cells(const Particles& p,
                                                       const std::vector<double>& colour) const {
  std::vector<std::uint8_t> patch(cell_count(), 0);
  const double h = layout_.cell_size;
  auto index = [&](double x, int a) {
    return static_cast<long>(std::floor((x - core_origin_[a]) / h));
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const long ci = index(p.position[i][0], 0), cj = index(p.position[i][1], 1),
               ck = index(p.position[i][2], 2);
    bool inside = true, near_liquid = false;
    for (long k = ck - 1; k <= ck + 1 && !near_liquid; ++k)
      for (long j = cj - 1; j <= cj + 1 && !near_liquid; ++j)
        for (long m = ci - 1; m <= ci + 1 && !near_liquid; ++m) {
          if (m < 0 || j < 0 || k < 0 || m >= static_cast<long>(core_n_[0]) ||
              j >= static_cast<long>(core_n_[1]) || k >= static_cast<long>(core_n_[2])) {
            if (m == ci && j == cj && k == ck) inside = false;
            continue;
          }
          const std::int32_t cell =
              core_cell(static_cast<std::size_t>(m), static_cast<std::size_t>(j),
                        static_cast<std::size_t>(k));
          if (cell < 0) {
            if (m == ci && j == cj && k == ck) inside = false;
            continue;
          }
          const auto c = static_cast<std::size_t>(cell);
          near_liquid = !solid_[c] && colour[c] >= 0.5;
        }
    if (near_liquid || !inside) continue;
    const std::int32_t own = core_cell(static_cast<std::size_t>(ci), static_cast<std::size_t>(cj),
                                       static_cast<std::size_t>(ck));
    // (With cells wider than the support the particle may not reach its own cell's centre:
    // no colour, no temperature there, so no patch either.)
    const auto c = static_cast<std::size_t>(own);
    if (!solid_[c] && colour[c] > 0.0) patch[c] = 1;
  }
  return patch;
}

void VapourGrid::sample_functions(const std::function<double(const Vec3&)>& colour_at,
                                  const std::function<double(const Vec3&)>& temperature_at,
                                  const Vec3& far_centre) {
  const std::size_t n = cell_count();
  std::vector<double> colour(n, 0.0), temperature(n, 0.0);
  for (std::size_t k = 0; k < core_n_[2]; ++k)
    for (std::size_t j = 0; j < core_n_[1]; ++j)
      for (std::size_t i = 0; i < core_n_[0]; ++i) {
        const std::int32_t cell = core_cell(i, j, k);
        if (cell < 0) continue;
        const auto c = static_cast<std::size_t>(cell);
        colour[c] = colour_at(centre_[c]);
        temperature[c] = temperature_at(centre_[c]);
      }
  finish_sample(colour, temperature, nullptr, 0.0, far_centre, {});
}

void VapourGrid::finish_sample(const std::vector<double>& colour,
                               const std::vector<double>& temperature, const Particles* p,
                               double nearest_radius, const Vec3& far_centre,
                               const std::vector<std::uint8_t>& patch) {
  const std::size_t n = cell_count();
  liquid_count_ = 0;
  for (std::size_t c = 0; c < n; ++c) {
    liquid_[c] = !solid_[c] && (colour[c] >= 0.5 || (!patch.empty() && patch[c] != 0));
    liquid_count_ += liquid_[c];
  }
  find_unknowns();
  build_operator(colour, temperature, far_centre);
  if (p == nullptr || p->size() == 0) return;
  find_nearest_particles(*p, nearest_radius);
}

void VapourGrid::find_unknowns() {
  const std::size_t n = cell_count();
  // Air cells connected through air to the outer faces or to the liquid; a pocket closed off by
  // solids alone has no value to take and is left out (its vapour does not move). An air cell
  // is so connected exactly when the part of the air and liquid it lies in (components_, fixed
  // by the layout) reaches an outer face or holds a liquid cell: a path to either, cut at its
  // first liquid cell, runs through air. So no search through the cells at every sample.
  std::vector<std::uint8_t> open = component_open_;  // reaches an outer face, or holds liquid
  for (std::size_t c = 0; c < n; ++c) {
    if (liquid_[c]) open[static_cast<std::size_t>(component_[c])] = 1;
  }
  unknown_count_ = 0;
  solver_->unknown_cell.clear();
  for (std::size_t c = 0; c < n; ++c) {
    const bool reached =
        !solid_[c] && !liquid_[c] && open[static_cast<std::size_t>(component_[c])] != 0;
    unknown_[c] = reached ? static_cast<std::int32_t>(unknown_count_++) : -1;
    if (reached) solver_->unknown_cell.push_back(static_cast<std::uint32_t>(c));
  }
}

void VapourGrid::build_operator(const std::vector<double>& colour,
                                const std::vector<double>& temperature, const Vec3& far_centre) {
  auto other = [&](const Link& l, std::size_t c) -> std::size_t {
    return l.lower == c ? l.upper : l.lower;
  };
  // The operator: per unknown row, its neighbours in the air, its links to the liquid
  // (interfaces) and its outer faces.
  interfaces_.clear();
  far_conductance_.assign(unknown_count_, 0.0);
  Solver& s = *solver_;
  s.start.assign(unknown_count_ + 1, 0);
  s.column.clear();
  s.value.clear();
  s.diagonal.assign(unknown_count_, 0.0);
  s.middle.assign(unknown_count_, 0);
  for (const OuterFace& f : outer_) {
    const std::int32_t row = unknown_[f.cell];
    if (row < 0) continue;
    // An outer face: Robin for the monopole about far_centre, or u = 0.
    const int a = f.axis, b = (a + 1) % 3, e = (a + 2) % 3;
    const Vec3& w = width_[f.cell];
    const double area = w[b] * w[e], half = 0.5 * w[a];
    Vec3 face_point = centre_[f.cell];
    face_point[a] += f.up ? half : -half;
    double g;
    if (layout_.far_field == FarField::fixed) {
      g = area / half;
    } else {
      const Vec3 r = face_point - far_centre;
      const double beta = std::max(0.0, (f.up ? r[a] : -r[a]) / r.squaredNorm());  // 1/m
      g = area * beta / (1.0 + beta * half);
    }
    far_conductance_[static_cast<std::size_t>(row)] += g;
  }
  for (std::size_t row = 0; row < unknown_count_; ++row) {
    const std::size_t c = solver_->unknown_cell[row];
    const Vec3& xc = centre_[c];
    double diagonal = far_conductance_[row];
    for (std::uint32_t slot = first_[c]; slot < first_[c + 1]; ++slot) {
      const Link& l = links_[adjacent_[slot]];
      if (l.blocked) continue;
      const std::size_t d = other(l, c);
      if (solid_[d]) continue;
      if (liquid_[d]) {
        const Vec3& xd = centre_[d];
        const double phi_air = 0.5 - colour[c], phi_liquid = 0.5 - colour[d];
        // A thin patch's cell (colour below 1/2, VapourGrid::thin_patch_cells): the surface on
        // the face between the cells, the cell standing for the particle's volume.
        const double theta =
            phi_liquid > 0.0 ? 0.5 : std::max(kThetaMin, phi_air / (phi_air - phi_liquid));
        GridInterface f;
        f.air_cell = static_cast<std::uint32_t>(c);
        f.liquid_cell = static_cast<std::uint32_t>(d);
        f.conductance = l.area / (theta * l.distance);
        f.point = xc + theta * (xd - xc);
        f.temperature = temperature[d];
        interfaces_.push_back(f);
        diagonal += f.conductance;
        continue;
      }
      if (unknown_[d] < 0) continue;
      const double g = l.area / l.distance;
      diagonal += g;
      s.column.push_back(static_cast<std::uint32_t>(unknown_[d]));
      s.value.push_back(-g);
    }
    s.diagonal[row] = diagonal;
    s.start[row + 1] = static_cast<std::uint32_t>(s.column.size());
    // Left of the diagonal first (the sweeps' halves), in the order of the links within each.
    std::uint32_t mid = s.start[row];
    for (std::uint32_t e = s.start[row]; e < s.start[row + 1]; ++e) {
      if (s.column[e] < row) {
        std::rotate(s.column.begin() + mid, s.column.begin() + e, s.column.begin() + e + 1);
        std::rotate(s.value.begin() + mid, s.value.begin() + e, s.value.begin() + e + 1);
        ++mid;
      }
    }
    s.middle[row] = mid;
  }
}

void VapourGrid::find_nearest_particles(const Particles& p, double nearest_radius) {
  // The particle nearest to each interface point: particles binned in cells of nearest_radius.
  const double bin = nearest_radius;
  Vec3 lo = p.position[0], hi = p.position[0];
  for (const Vec3& x : p.position) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  std::size_t nb[3];
  for (int a = 0; a < 3; ++a) nb[a] = static_cast<std::size_t>((hi[a] - lo[a]) / bin) + 1;
  auto bin_of = [&](const Vec3& x, int a) {
    const double f = std::floor((x[a] - lo[a]) / bin);
    return static_cast<long>(f);
  };
  std::vector<std::uint32_t> start(nb[0] * nb[1] * nb[2] + 1, 0), sorted(p.size());
  auto bin_index = [&](long i, long j, long k) {
    return static_cast<std::size_t>(i) +
           nb[0] * (static_cast<std::size_t>(j) + nb[1] * static_cast<std::size_t>(k));
  };
  for (const Vec3& x : p.position) ++start[bin_index(bin_of(x, 0), bin_of(x, 1), bin_of(x, 2)) + 1];
  for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3& x = p.position[i];
      sorted[fill[bin_index(bin_of(x, 0), bin_of(x, 1), bin_of(x, 2))]++] =
          static_cast<std::uint32_t>(i);
    }
  }
  const auto count = static_cast<std::int64_t>(interfaces_.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ff = 0; ff < count; ++ff) {
    GridInterface& f = interfaces_[static_cast<std::size_t>(ff)];
    const long bi = bin_of(f.point, 0), bj = bin_of(f.point, 1), bk = bin_of(f.point, 2);
    double best = std::numeric_limits<double>::infinity();
    std::int32_t best_index = -1;
    // The colour is 1/2 at the point, so some particle lies within the support, in the 27 bins
    // around it (a thin patch's point lies on its cell's face, its particle in the cell: within
    // the support too for cells up to twice dx); ties go to the lower index, whatever the order
    // the bins are visited in.
    for (long k = std::max(bk - 1, 0L); k <= std::min(bk + 1, static_cast<long>(nb[2]) - 1); ++k)
      for (long j = std::max(bj - 1, 0L); j <= std::min(bj + 1, static_cast<long>(nb[1]) - 1); ++j)
        for (long i = std::max(bi - 1, 0L); i <= std::min(bi + 1, static_cast<long>(nb[0]) - 1);
             ++i) {
          const std::size_t b = bin_index(i, j, k);
          for (std::uint32_t slot = start[b]; slot < start[b + 1]; ++slot) {
            const std::uint32_t q = sorted[slot];
            const double d2 = (p.position[q] - f.point).squaredNorm();
            if (d2 < best || (d2 == best && static_cast<std::int32_t>(q) < best_index)) {
              best = d2;
              best_index = static_cast<std::int32_t>(q);
            }
          }
        }
    if (best_index < 0) {  // cells wider than the support: any particle, the nearest
      for (std::size_t q = 0; q < p.size(); ++q) {
        const double d2 = (p.position[q] - f.point).squaredNorm();
        if (d2 < best) best = d2, best_index = static_cast<std::int32_t>(q);
      }
    }
    f.particle = best_index;
  }
}

GridSolve VapourGrid::solve(std::span<const double> surface_value, std::vector<double>& field,
                            double tolerance) const {
  if (surface_value.size() != interfaces_.size()) {
    throw std::invalid_argument("VapourGrid::solve: one surface value per interface expected");
  }
  const std::size_t n = cell_count();
  if (field.size() != n) field.assign(n, 0.0);
  GridSolve out;
  out.flux.assign(interfaces_.size(), 0.0);
  if (unknown_count_ == 0) return out;
  const Solver& s = *solver_;
  const std::size_t m = unknown_count_;
  std::vector<double> b(m, 0.0), u(m);
  for (std::size_t k = 0; k < interfaces_.size(); ++k) {
    const GridInterface& f = interfaces_[k];
    b[static_cast<std::size_t>(unknown_[f.air_cell])] += f.conductance * surface_value[k];
  }
  for (std::size_t row = 0; row < m; ++row) u[row] = field[s.unknown_cell[row]];
  double b2 = 0.0;
  for (std::size_t i = 0; i < m; ++i) b2 += b[i] * b[i];
  if (b2 == 0.0) {
    std::fill(u.begin(), u.end(), 0.0);
  } else {
    // Serial, so the same bits on any thread count.
    const int max_iterations = static_cast<int>(std::max<std::size_t>(1000, m / 10));
    out.iterations = s.eisenstat_cg(b, u, tolerance, max_iterations);
    std::vector<double> au(m);
    s.multiply(u, au);
    double r2 = 0.0;
    for (std::size_t i = 0; i < m; ++i) r2 += (b[i] - au[i]) * (b[i] - au[i]);
    out.error = std::sqrt(r2 / b2);
  }
  for (std::size_t row = 0; row < m; ++row) {
    field[s.unknown_cell[row]] = u[row];
    out.far_total += far_conductance_[row] * u[row];
  }
  for (std::size_t k = 0; k < interfaces_.size(); ++k) {
    const GridInterface& f = interfaces_[k];
    out.flux[k] =
        f.conductance * (surface_value[k] - u[static_cast<std::size_t>(unknown_[f.air_cell])]);
    out.total += out.flux[k];
  }
  return out;
}

}  // namespace droplet
