// The quasi-steady vapour field around the liquid (docs/model.md, section 5b): Laplace's
// equation for u = c - c_inf in the air,
//
//     div grad u = 0     in the air
//     u = u_s            on the liquid's surface (c_sat of the surface temperature - c_inf)
//     du/dn = 0          on solids (no vapour goes into them)
//     du/dn = -(r.n / r^2) u   on the grid's outer faces (Robin: exact for the monopole
//                              u = A / r about the liquid, so the finite grid does not cut
//                              the far field short; FarField::fixed sets u = 0 there instead)
//
// on a Cartesian grid that works for any surface shape: cells of one size around the liquid
// (the core), and beyond it either nested levels of cells twice as wide each (what a run lays
// out; the core's cells then only within a reach of the particles) or one tensor-product grid
// whose cells grow by a fixed ratio out to the far faces. Solid cells come from the
// collision backend (inside a closed mesh; links through an open one are cut); liquid cells from
// the particles, where their colour C(x) = sum_j (m_j / rho0) W(x - x_j) reaches 1/2 (with the
// particles' mirror images across the wall, so the colour meets a plate at the liquid's own
// footprint). The same operator with the temperature in place of u gives conduction through
// the same still air (PhysicalHeat). Finite volumes, 7-point: the flux through a face between
// air cells a, b is A (u_a - u_b) / d_ab; through a link from air cell a to liquid cell l it is
// A (u_s - u_a) / (theta d_al), theta the fraction of the link on a's side of C = 1/2 (the
// ghost-fluid Dirichlet condition of Gibou et al. 2002, J. Comput. Phys. 176:205; second
// order); between a level's cell and the coarser cell beyond the level, A (u_a - u_b) / d_ab
// over the fine face and the distance of the centres along the axis. The matrix is symmetric
// positive definite: conjugate gradients preconditioned by a symmetric Gauss-Seidel sweep (in
// Eisenstat's form: two sweeps an iteration, no product with the matrix), serial, warm-started
// from the last solution.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "collision/contact.h"
#include "engine/kernel.h"
#include "engine/model.h"
#include "engine/particles.h"

namespace droplet {

// What the grid's outer faces hold.
enum class FarField {
  robin,  // du/dn = -(r.n / r^2) u: exact for u ~ 1/r about `far_centre` (default)
  fixed,  // u = 0 (c = c_inf) on the faces: a sphere of radius L about a drop of radius R
          // takes R / (L - R) more flux than the free drop
};

struct VapourGridLayout {
  double cell_size = 1e-4;    // m, the cells of the core
  double stretch = 1.2;       // width ratio of neighbouring cells beyond the core (stretched)
  double far_distance = 0.0;  // m, the outer faces are at least this far from the core's centre
  FarField far_field = FarField::robin;
  // 0: one tensor-product grid, the core's cells growing by `stretch` out to the far faces.
  // > 0 (even): nested levels, each of cells twice as wide as the one inside it, reaching this
  // many of its own cells beyond that level on every side, out to the far faces: fine cells
  // only around the core (the core is level 0), so a flat film does not drag fine rows of
  // cells to the far faces.
  int nested_margin = 0;
};

// A plane the grid's faces are to lie on: a level plate, so that no cell straddles it.
struct GridPlane {
  int axis = 2;             // 0, 1, 2: x, y, z
  double coordinate = 0.0;  // m
};

// One link from an air cell to a liquid cell: where vapour (or heat) crosses the surface.
struct GridInterface {
  std::uint32_t air_cell = 0;  // cell indices (VapourGrid::cell_index)
  std::uint32_t liquid_cell = 0;
  double conductance = 0.0;    // m, A / (theta d): flux = D conductance (u_s - u_air)
  Vec3 point = Vec3::Zero();   // m, where the link meets C = 1/2
  double temperature = 0.0;    // degC, of the liquid there (colour-weighted, liquid cell)
  std::int32_t particle = -1;  // the particle nearest to `point` (-1: sampled from functions)
};

// One solve: fluxes in units of u times metres (multiply by D for kg/s).
struct GridSolve {
  std::vector<double> flux;  // per interface, out of the liquid: conductance (u_s - u_air)
  double total = 0.0;        // sum of flux, in interface order
  double far_total = 0.0;    // out through the outer faces (equals total once converged)
  int iterations = 0;        // of conjugate gradients
  double error = 0.0;        // relative residual reached, |b - A u| / |b|
};

class VapourGrid {
 public:
  // A grid whose core holds [core_lo, core_hi] and whose far faces follow `layout`; solids
  // (may be null) are classified once here. `plane`: faces on that plane (level plates).
  // Nested layouts only: with `liquid_points`, the core's fine cells are only those within
  // `point_reach` (m, along each axis) of one of them; the levels beyond follow.
  VapourGrid(const Vec3& core_lo, const Vec3& core_hi, const VapourGridLayout& layout,
             const collision::ContactBackend* solids, std::optional<GridPlane> plane,
             std::span<const Vec3> liquid_points = {}, double point_reach = 0.0);
  ~VapourGrid();
  VapourGrid(VapourGrid&&) noexcept;
  VapourGrid& operator=(VapourGrid&&) noexcept;

  // Whether [lo, hi] lies within the core.
  bool core_holds(const Vec3& lo, const Vec3& hi) const;
  // Whether the core has every cell within `reach` (m, along each axis) of each point.
  bool holds(std::span<const Vec3> points, double reach) const;
  // The cell holding x (nested layouts; -1 outside the grid, or on a stretched grid).
  std::int32_t locate(const Vec3& x) const;

  // The liquid from the particles (colour >= 1/2 at a cell centre), the interfaces, and the
  // operator over the air cells. Reads position, mass, temperature, wall_*; `far_centre` is
  // where the Robin condition's 1/r is centred (the liquid's centre, on the plate for a drop).
  void sample_particles(const Particles& p, const CubicSplineKernel& kernel, double rest_density,
                        const Vec3& far_centre);
  // As sample_particles, from a colour and a temperature given at each core cell centre (the
  // frozen shapes of tests/test_vapour_field.cpp).
  void sample_functions(const std::function<double(const Vec3&)>& colour,
                        const std::function<double(const Vec3&)>& temperature,
                        const Vec3& far_centre);

  const std::vector<GridInterface>& interfaces() const { return interfaces_; }

  // Solves with u = surface_value[k] at interface k and the far field of the layout. `field`
  // (one value per cell, resized and zeroed when it does not fit) is the starting guess and
  // gets the solution; CG stops when the residual in the norm of the preconditioner's inverse,
  // (r' M^-1 r)^1/2, is `tolerance` times that of the right-hand side.
  GridSolve solve(std::span<const double> surface_value, std::vector<double>& field,
                  double tolerance = 1e-9) const;

  std::size_t cell_count() const { return centre_.size(); }
  std::size_t air_cells() const { return unknown_count_; }
  std::size_t liquid_cells() const { return liquid_count_; }
  std::size_t solid_cells() const;
  double cell_size() const { return layout_.cell_size; }
  Vec3 cell_centre(std::size_t cell) const { return centre_[cell]; }
  // The outer faces (m): the box the grid covers.
  Vec3 lower_corner() const { return outer_lo_; }
  Vec3 upper_corner() const { return outer_hi_; }

 private:
  struct Solver;  // the operator's rows and the preconditioner

  // Two cells sharing a face (or, nested, a fine cell and the coarser cell beyond its level's
  // box): `upper` lies on the +axis side of `lower`.
  struct Link {
    std::uint32_t lower = 0, upper = 0;
    double area = 0.0;      // m^2, of the face (the finer cell's)
    double distance = 0.0;  // m, between the centres along the axis
    std::uint8_t axis = 0;
    bool blocked = false;  // through an open surface
  };
  // A face of the outermost cells: where the far field holds.
  struct OuterFace {
    std::uint32_t cell = 0;
    std::uint8_t axis = 0;
    bool up = false;
  };

  void build_stretched(const Vec3& core_lo, const Vec3& core_hi, std::optional<GridPlane> plane);
  void build_nested(const Vec3& core_lo, const Vec3& core_hi, std::optional<GridPlane> plane,
                    std::span<const Vec3> points, double point_reach);
  void finish_links();
  void classify_solids(const collision::ContactBackend* solids);
  void find_components();
  // The core's cell (i, j, k), -1 where the core has none (beyond the liquid's reach).
  std::int32_t core_cell(std::size_t i, std::size_t j, std::size_t k) const {
    return core_index_[i + core_n_[0] * (j + core_n_[1] * k)];
  }
  // `patch` (empty, or per cell): cells liquid whatever their colour (thin_patch_cells).
  void finish_sample(const std::vector<double>& colour, const std::vector<double>& temperature,
                     const Particles* p, double nearest_radius, const Vec3& far_centre,
                     const std::vector<std::uint8_t>& patch);
  // Per cell, 1 where a particle's own cell is to be liquid because no cell within one of it
  // reaches colour 1/2 (a patch too thin for the colour; docs/model.md 5b).
  std::vector<std::uint8_t> thin_patch_cells(const Particles& p,
                                             const std::vector<double>& colour) const;
  // The parts of finish_sample, in order: the air cells reached from the outer faces or the
  // liquid (the unknowns); the operator's rows, the interfaces and the far field's
  // conductances; the particle nearest to each interface point.
  void find_unknowns();
  void build_operator(const std::vector<double>& colour, const std::vector<double>& temperature,
                      const Vec3& far_centre);
  void find_nearest_particles(const Particles& p, double nearest_radius);

  VapourGridLayout layout_;
  std::vector<Vec3> centre_;  // m, per cell
  std::vector<Vec3> width_;   // m, per cell
  std::vector<Link> links_;
  // Per cell, its links in the order of axis, then below before above: [first_[c], first_[c+1]).
  std::vector<std::uint32_t> first_, adjacent_;
  std::vector<OuterFace> outer_;
  Vec3 outer_lo_ = Vec3::Zero(), outer_hi_ = Vec3::Zero();
  // The core: uniform cells of cell_size from core_origin_, core_n_ per axis.
  Vec3 core_origin_ = Vec3::Zero();
  std::size_t core_n_[3] = {0, 0, 0};
  std::vector<std::int32_t> core_index_;
  // Nested: each level's box on the lattice from anchor_ and its cells (-1 none of this level).
  struct LevelBox {
    long lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    double width = 0.0;
    std::vector<std::int32_t> cell;
  };
  std::vector<LevelBox> levels_;
  Vec3 anchor_ = Vec3::Zero();
  std::vector<std::uint8_t> solid_;  // 1: inside a solid (or cut off from the air)
  // Per cell outside the solids: the part of them it is linked to (find_components), -1 solid;
  // per part, whether it has an outer face.
  std::vector<std::int32_t> component_;
  std::vector<std::uint8_t> component_open_;
  std::vector<std::uint8_t> liquid_;
  std::vector<std::int32_t> unknown_;  // the air cell's row in the matrix, -1 otherwise
  std::size_t unknown_count_ = 0;
  std::size_t liquid_count_ = 0;
  std::vector<GridInterface> interfaces_;
  std::vector<double>
      far_conductance_;  // per unknown: A (r.n / r^2) / (1 + delta r.n / r^2) summed
  std::unique_ptr<Solver> solver_;
};

}  // namespace droplet
