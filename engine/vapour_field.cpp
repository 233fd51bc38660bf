// Eigen's own OpenMP (its sparse products) stays off: the solve runs on one thread, whatever
// the thread count, so its sums are always the same bits; at 75k unknowns its two threads
// spun for nine times the CPU time of one on a busy machine.
#define EIGEN_DONT_PARALLELIZE
#include "engine/vapour_field.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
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

constexpr std::uint8_t kBlockedBit[3] = {1, 2, 4};

}  // namespace

// Jacobi preconditioning: incomplete
// Cholesky took a third of the iterations but three times the CPU time, its factorisation
// included (a sphere at R/10, 75k unknowns, one thread).
struct VapourGrid::Solver {
  using Matrix = Eigen::SparseMatrix<double>;
  Matrix matrix;
  Eigen::ConjugateGradient<Matrix, Eigen::Lower | Eigen::Upper,
                           Eigen::DiagonalPreconditioner<double>>
      cg;
  // Per unknown: what one unit of every interface value adds to its row (filled per solve).
  std::vector<std::uint32_t> unknown_cell;  // the cell of each unknown
};

VapourGrid::~VapourGrid() = default;
VapourGrid::VapourGrid(VapourGrid&&) noexcept = default;
VapourGrid& VapourGrid::operator=(VapourGrid&&) noexcept = default;

VapourGrid::VapourGrid(const Vec3& core_lo, const Vec3& core_hi, const VapourGridLayout& layout,
                       const collision::ContactBackend* solids, std::optional<GridPlane> plane)
    : layout_(layout), solver_(std::make_unique<Solver>()) {
  const double h = layout.cell_size;
  if (!(h > 0.0) || !(layout.stretch >= 1.0)) {
    throw std::invalid_argument("VapourGrid: cell size must be > 0 and stretch >= 1");
  }
  const Vec3 centre = 0.5 * (core_lo + core_hi);
  for (int a = 0; a < 3; ++a) {
    // The core: whole cells from below core_lo to above core_hi, a face on the plane if given.
    double origin = core_lo[a];
    if (plane && plane->axis == a) {
      origin = plane->coordinate - std::ceil((plane->coordinate - core_lo[a]) / h) * h;
    }
    const auto cells =
        static_cast<std::size_t>(std::max(1.0, std::ceil((core_hi[a] - origin) / h)));
    std::vector<double> below, core, above;
    for (std::size_t i = 0; i <= cells; ++i) core.push_back(origin + static_cast<double>(i) * h);
    // Beyond it, cells growing by `stretch` until the far distance is reached.
    const double reach = std::max(layout.far_distance, 0.0);
    double width = h, x = core.front();
    while (centre[a] - x < reach) {
      width *= layout.stretch;
      x -= width;
      below.push_back(x);
    }
    width = h, x = core.back();
    while (x - centre[a] < reach) {
      width *= layout.stretch;
      x += width;
      above.push_back(x);
    }
    std::vector<double>& f = face_[a];
    f.assign(below.rbegin(), below.rend());
    core_first_[a] = f.size();
    f.insert(f.end(), core.begin(), core.end());
    core_last_[a] = f.size() - 1;
    f.insert(f.end(), above.begin(), above.end());
    n_[a] = f.size() - 1;
  }
  if (cell_count() >= (std::size_t{1} << 31))
    throw std::invalid_argument("VapourGrid: too many cells");
  solid_.assign(cell_count(), 0);
  blocked_.assign(cell_count(), 0);
  liquid_.assign(cell_count(), 0);
  unknown_.assign(cell_count(), -1);
  if (solids) classify_solids(solids);
}

bool VapourGrid::core_holds(const Vec3& lo, const Vec3& hi) const {
  for (int a = 0; a < 3; ++a) {
    if (lo[a] < face_[a][core_first_[a]] || hi[a] > face_[a][core_last_[a]]) return false;
  }
  return true;
}

Vec3 VapourGrid::cell_centre(std::size_t cell) const {
  const std::size_t i = cell % n_[0], j = (cell / n_[0]) % n_[1], k = cell / (n_[0] * n_[1]);
  return {0.5 * (face_[0][i] + face_[0][i + 1]), 0.5 * (face_[1][j] + face_[1][j + 1]),
          0.5 * (face_[2][k] + face_[2][k + 1])};
}

Vec3 VapourGrid::lower_corner() const {
  return {face_[0].front(), face_[1].front(), face_[2].front()};
}
Vec3 VapourGrid::upper_corner() const {
  return {face_[0].back(), face_[1].back(), face_[2].back()};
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
    const std::size_t i = c % n_[0], j = (c / n_[0]) % n_[1], k = c / (n_[0] * n_[1]);
    const double widest = std::max({face_[0][i + 1] - face_[0][i], face_[1][j + 1] - face_[1][j],
                                    face_[2][k + 1] - face_[2][k]});
    const double range = 1.01 * layout_.stretch * widest;
    const collision::SurfaceProbe probe = solids->probe(cell_centre(c), range);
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
#pragma omp parallel for schedule(dynamic, 256)
    for (std::int64_t cc = 0; cc < count; ++cc) {
      const auto c = static_cast<std::size_t>(cc);
      if (!near_open[c]) continue;
      const std::size_t idx[3] = {c % n_[0], (c / n_[0]) % n_[1], c / (n_[0] * n_[1])};
      const std::size_t stride[3] = {1, n_[0], n_[0] * n_[1]};
      for (int a = 0; a < 3; ++a) {
        if (idx[a] + 1 >= n_[a]) continue;
        const std::size_t d = c + stride[a];
        if (!near_open[d]) continue;
        if (solids->first_crossing(cell_centre(c), cell_centre(d)).surface >= 0) {
          blocked_[c] |= kBlockedBit[a];
        }
      }
    }
  }
  // Carry "inside" into the unknown cells it touches (breadth first, serial: a set, so the
  // order does not matter).
  std::vector<std::size_t> queue;
  for (std::size_t c = 0; c < n; ++c)
    if (side[c] == 2) queue.push_back(c);
  const std::size_t stride[3] = {1, n_[0], n_[0] * n_[1]};
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::size_t c = queue[q];
    const std::size_t idx[3] = {c % n_[0], (c / n_[0]) % n_[1], c / (n_[0] * n_[1])};
    for (int a = 0; a < 3; ++a) {
      if (idx[a] > 0 && side[c - stride[a]] == 0) {
        side[c - stride[a]] = 2;
        queue.push_back(c - stride[a]);
      }
      if (idx[a] + 1 < n_[a] && side[c + stride[a]] == 0) {
        side[c + stride[a]] = 2;
        queue.push_back(c + stride[a]);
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
  const Vec3 origin(face_[0][core_first_[0]], face_[1][core_first_[1]], face_[2][core_first_[2]]);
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
      const double cells = static_cast<double>(core_last_[a] - core_first_[a]);
      if (last < 0.0 || first > cells - 1.0) return;
      lo[a] = core_first_[a] + static_cast<std::size_t>(std::max(first, 0.0));
      hi[a] = core_first_[a] + static_cast<std::size_t>(std::min(last, cells - 1.0));
    }
    for (std::size_t k = lo[2]; k <= hi[2]; ++k) {
      const double z = 0.5 * (face_[2][k] + face_[2][k + 1]) - x[2];
      for (std::size_t j = lo[1]; j <= hi[1]; ++j) {
        const double y = 0.5 * (face_[1][j] + face_[1][j + 1]) - x[1];
        for (std::size_t i = lo[0]; i <= hi[0]; ++i) {
          const double xx = 0.5 * (face_[0][i] + face_[0][i + 1]) - x[0];
          const double r = std::sqrt(xx * xx + y * y + z * z);
          if (r >= support) continue;
          if (walled && (Vec3(xx, y, z) + x - q).dot(normal) < 0.0) continue;
          const double w = volume * kernel.value(r);
          const std::size_t c = cell_index(i, j, k);
          colour[c] += w;
          weighted_t[c] += w * t;
        }
      }
    }
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double volume = p.mass[i] / rest_density;
    const double d = p.wall_distance[i];
    const bool walled = p.wall_surface[i] >= 0 && d < support;
    const Vec3 q = walled ? Vec3(p.position[i] - d * p.wall_normal[i]) : Vec3::Zero();
    splat(p.position[i], volume, p.temperature[i], walled, q, p.wall_normal[i]);
    if (walled) {
      splat(p.position[i] - 2.0 * d * p.wall_normal[i], volume, p.temperature[i], true, q,
            p.wall_normal[i]);
    }
  }
  for (std::size_t c = 0; c < n; ++c) {
    if (colour[c] > 0.0) weighted_t[c] /= colour[c];
  }
  finish_sample(colour, weighted_t, &p, support, far_centre);
}

void VapourGrid::sample_functions(const std::function<double(const Vec3&)>& colour_at,
                                  const std::function<double(const Vec3&)>& temperature_at,
                                  const Vec3& far_centre) {
  const std::size_t n = cell_count();
  std::vector<double> colour(n, 0.0), temperature(n, 0.0);
  for (std::size_t k = core_first_[2]; k < core_last_[2]; ++k)
    for (std::size_t j = core_first_[1]; j < core_last_[1]; ++j)
      for (std::size_t i = core_first_[0]; i < core_last_[0]; ++i) {
        const std::size_t c = cell_index(i, j, k);
        const Vec3 x = cell_centre(c);
        colour[c] = colour_at(x);
        temperature[c] = temperature_at(x);
      }
  finish_sample(colour, temperature, nullptr, 0.0, far_centre);
}

void VapourGrid::finish_sample(const std::vector<double>& colour,
                               const std::vector<double>& temperature, const Particles* p,
                               double nearest_radius, const Vec3& far_centre) {
  const std::size_t n = cell_count();
  const std::size_t stride[3] = {1, n_[0], n_[0] * n_[1]};
  liquid_count_ = 0;
  for (std::size_t c = 0; c < n; ++c) {
    liquid_[c] = !solid_[c] && colour[c] >= 0.5;
    liquid_count_ += liquid_[c];
  }
  // Air cells connected to the outer faces or to the liquid; a pocket closed off by solids
  // alone has no value to take and is left out (its vapour does not move).
  std::vector<std::uint8_t> reached(n, 0);
  std::vector<std::size_t> queue;
  auto is_air = [&](std::size_t c) { return !solid_[c] && !liquid_[c]; };
  auto linked = [&](std::size_t c, int a, bool up) {
    // c and its neighbour along a, up or down, joined by a link through no open surface
    return up ? !(blocked_[c] & kBlockedBit[a]) : !(blocked_[c - stride[a]] & kBlockedBit[a]);
  };
  for (std::size_t c = 0; c < n; ++c) {
    if (!is_air(c)) continue;
    const std::size_t idx[3] = {c % n_[0], (c / n_[0]) % n_[1], c / (n_[0] * n_[1])};
    bool seed = false;
    for (int a = 0; a < 3; ++a) {
      if (idx[a] == 0 || idx[a] + 1 == n_[a]) seed = true;
      if (idx[a] > 0 && liquid_[c - stride[a]] && linked(c, a, false)) seed = true;
      if (idx[a] + 1 < n_[a] && liquid_[c + stride[a]] && linked(c, a, true)) seed = true;
    }
    if (seed) {
      reached[c] = 1;
      queue.push_back(c);
    }
  }
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const std::size_t c = queue[q];
    const std::size_t idx[3] = {c % n_[0], (c / n_[0]) % n_[1], c / (n_[0] * n_[1])};
    for (int a = 0; a < 3; ++a) {
      if (idx[a] > 0 && linked(c, a, false)) {
        const std::size_t d = c - stride[a];
        if (is_air(d) && !reached[d]) reached[d] = 1, queue.push_back(d);
      }
      if (idx[a] + 1 < n_[a] && linked(c, a, true)) {
        const std::size_t d = c + stride[a];
        if (is_air(d) && !reached[d]) reached[d] = 1, queue.push_back(d);
      }
    }
  }
  unknown_count_ = 0;
  solver_->unknown_cell.clear();
  for (std::size_t c = 0; c < n; ++c) {
    unknown_[c] = reached[c] ? static_cast<std::int32_t>(unknown_count_++) : -1;
    if (reached[c]) solver_->unknown_cell.push_back(static_cast<std::uint32_t>(c));
  }

  // The operator: per unknown row, its neighbours in the air, its links to the liquid
  // (interfaces) and its outer faces.
  interfaces_.clear();
  far_conductance_.assign(unknown_count_, 0.0);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(7 * unknown_count_);
  for (std::size_t row = 0; row < unknown_count_; ++row) {
    const std::size_t c = solver_->unknown_cell[row];
    const std::size_t idx[3] = {c % n_[0], (c / n_[0]) % n_[1], c / (n_[0] * n_[1])};
    const Vec3 xc = cell_centre(c);
    double width[3];
    for (int a = 0; a < 3; ++a) width[a] = face_[a][idx[a] + 1] - face_[a][idx[a]];
    double diagonal = 0.0;
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, e = (a + 2) % 3;
      const double area = width[b] * width[e];
      for (int up = 0; up < 2; ++up) {
        const bool at_edge = up ? idx[a] + 1 == n_[a] : idx[a] == 0;
        if (at_edge) {
          // An outer face: Robin for the monopole about far_centre, or u = 0.
          Vec3 face_point = xc;
          face_point[a] = up ? face_[a][idx[a] + 1] : face_[a][idx[a]];
          const double half = 0.5 * width[a];
          double g;
          if (layout_.far_field == FarField::fixed) {
            g = area / half;
          } else {
            const Vec3 r = face_point - far_centre;
            const double beta = std::max(0.0, (up ? r[a] : -r[a]) / r.squaredNorm());  // 1/m
            g = area * beta / (1.0 + beta * half);
          }
          far_conductance_[row] += g;
          diagonal += g;
          continue;
        }
        if (!linked(c, a, up != 0)) continue;
        const std::size_t d = up ? c + stride[a] : c - stride[a];
        if (solid_[d]) continue;
        const Vec3 xd = cell_centre(d);
        const double distance = std::abs(xd[a] - xc[a]);
        if (liquid_[d]) {
          const double phi_air = 0.5 - colour[c], phi_liquid = 0.5 - colour[d];
          const double theta = std::max(kThetaMin, phi_air / (phi_air - phi_liquid));
          GridInterface f;
          f.air_cell = static_cast<std::uint32_t>(c);
          f.liquid_cell = static_cast<std::uint32_t>(d);
          f.conductance = area / (theta * distance);
          f.point = xc + theta * (xd - xc);
          f.temperature = temperature[d];
          interfaces_.push_back(f);
          diagonal += f.conductance;
          continue;
        }
        if (unknown_[d] < 0) continue;
        const double g = area / distance;
        diagonal += g;
        entries.emplace_back(static_cast<int>(row), unknown_[d], -g);
      }
    }
    entries.emplace_back(static_cast<int>(row), static_cast<int>(row), diagonal);
  }
  Solver& s = *solver_;
  s.matrix.resize(static_cast<Eigen::Index>(unknown_count_),
                  static_cast<Eigen::Index>(unknown_count_));
  s.matrix.setFromTriplets(entries.begin(), entries.end());
  s.cg.compute(s.matrix);

  // The particle nearest to each interface point: particles binned in cells of nearest_radius.
  if (p == nullptr || p->size() == 0) return;
  const double bin = nearest_radius;
  Vec3 lo = p->position[0], hi = p->position[0];
  for (const Vec3& x : p->position) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  std::size_t nb[3];
  for (int a = 0; a < 3; ++a) nb[a] = static_cast<std::size_t>((hi[a] - lo[a]) / bin) + 1;
  auto bin_of = [&](const Vec3& x, int a) {
    const double f = std::floor((x[a] - lo[a]) / bin);
    return static_cast<long>(f);
  };
  std::vector<std::uint32_t> start(nb[0] * nb[1] * nb[2] + 1, 0), sorted(p->size());
  auto bin_index = [&](long i, long j, long k) {
    return static_cast<std::size_t>(i) +
           nb[0] * (static_cast<std::size_t>(j) + nb[1] * static_cast<std::size_t>(k));
  };
  for (const Vec3& x : p->position)
    ++start[bin_index(bin_of(x, 0), bin_of(x, 1), bin_of(x, 2)) + 1];
  for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < p->size(); ++i) {
      const Vec3& x = p->position[i];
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
    // around it; ties go to the lower index, whatever the order the bins are visited in.
    for (long k = std::max(bk - 1, 0L); k <= std::min(bk + 1, static_cast<long>(nb[2]) - 1); ++k)
      for (long j = std::max(bj - 1, 0L); j <= std::min(bj + 1, static_cast<long>(nb[1]) - 1); ++j)
        for (long i = std::max(bi - 1, 0L); i <= std::min(bi + 1, static_cast<long>(nb[0]) - 1);
             ++i) {
          const std::size_t b = bin_index(i, j, k);
          for (std::uint32_t slot = start[b]; slot < start[b + 1]; ++slot) {
            const std::uint32_t q = sorted[slot];
            const double d2 = (p->position[q] - f.point).squaredNorm();
            if (d2 < best || (d2 == best && static_cast<std::int32_t>(q) < best_index)) {
              best = d2;
              best_index = static_cast<std::int32_t>(q);
            }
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
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(unknown_count_));
  for (std::size_t k = 0; k < interfaces_.size(); ++k) {
    const GridInterface& f = interfaces_[k];
    rhs[unknown_[f.air_cell]] += f.conductance * surface_value[k];
  }
  Eigen::VectorXd guess(static_cast<Eigen::Index>(unknown_count_));
  for (std::size_t row = 0; row < unknown_count_; ++row)
    guess[static_cast<Eigen::Index>(row)] = field[s.unknown_cell[row]];
  // The CG object is logically const: tolerance and the solution do not change the operator.
  auto& cg = const_cast<Solver&>(s).cg;
  cg.setTolerance(tolerance);
  cg.setMaxIterations(std::max<Eigen::Index>(1000, static_cast<Eigen::Index>(unknown_count_ / 10)));
  const Eigen::VectorXd u = cg.solveWithGuess(rhs, guess);
  out.iterations = static_cast<int>(cg.iterations());
  out.error = cg.error();
  for (std::size_t row = 0; row < unknown_count_; ++row) {
    field[s.unknown_cell[row]] = u[static_cast<Eigen::Index>(row)];
    out.far_total += far_conductance_[row] * u[static_cast<Eigen::Index>(row)];
  }
  for (std::size_t k = 0; k < interfaces_.size(); ++k) {
    const GridInterface& f = interfaces_[k];
    out.flux[k] = f.conductance * (surface_value[k] - u[unknown_[f.air_cell]]);
    out.total += out.flux[k];
  }
  return out;
}

}  // namespace droplet
