// Parameters of a simulation: everything that does not change while it runs.
// Each field carries its unit and its default; docs/scene-format.md maps them to scene keys.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

namespace droplet {

using Vec3 = Eigen::Vector3d;

// x, y, z of every vector in turn (a Vec3 is three packed doubles), null when there are none:
// not v.data()->data(), which asks an empty array for a first vector it has not (UBSan).
inline const double* packed_xyz(const std::vector<Vec3>& v) {
  return v.empty() ? nullptr : v.front().data();
}

// How hard the solid's continuum pushes a particle away (docs/model.md, section 2).
enum class WallPressure {
  mirror,      // 2 (p_i / rho_i^2) rho0 G(d) n: the pair term with mirror particles (default)
  consistent,  // (p_i / rho_i^2) rho0 G(d) n: the gradient of the wall's share in the density
};

// What the solid's continuum adds to a particle's density (docs/model.md, section 2).
enum class WallDensity {
  continuum,  // rho0 Phi(d), the kernel integrated over the half-space behind the wall (default)
  layered,    // the same continuum taken as lattice layers at depths dx/2, 3dx/2, ...: a layer
              // at dx/2 under a lattice reads the bulk's density (the continuum over-fills it)
};

// How the solid's continuum holds the liquid along the wall (docs/model.md, section 2).
enum class WallSlip {
  free,     // no tangential stress: the wall acts along its normal only (default, the paper's)
  no_slip,  // Morris's laminar viscosity with the continuum behind the wall, its velocity
            // extrapolated so that the liquid's is zero at the wall
  navier,   // the same with the liquid's velocity at the wall b times its normal gradient
};

// How each particle's density is found (docs/model.md, section 1).
enum class DensityForm {
  summation,   // the kernel sum over the neighbours, the pressure clamped at 0 (default)
  continuity,  // carried by the continuity equation, the pressure free to go negative
};

// How the pressure is found (docs/model.md, section 1).
// How the Verlet lists store a neighbour (numerics, not physics: the same lists either way).
enum class NeighbourListForm {
  indices,  // j - i in 2 bytes (j in 4 when far apart): fastest to read (default)
  compact,  // its slot in the grid, 1 byte: about 70 bytes a particle less, a step ~25 % slower
};

enum class PressureSolver {
  wcsph,  // weakly compressible: the Tait equation of state, a step set by the sound (default)
  dfsph,  // divergence-free SPH (Bender & Koschier 2015, 2017): solved for, a step set by the flow
};

// Smoothed-particle hydrodynamics after Monaghan (1992), weakly compressible.
struct FluidParams {
  double rest_density = 1000.0;      // kg/m^3, rho_0
  double particle_spacing = 3.3e-4;  // m, dx: lattice spacing the drops are seeded with
  double smoothing_ratio = 1.3;      // h / dx; the cubic-spline kernel reaches 2h
  double sound_speed = 0.0;          // m/s, c_0 of the Tait equation; 0 = automatic (docs/model.md)
  double tait_gamma = 7.0;           // exponent of the Tait equation of state
  double viscosity_alpha = 0.2;      // Monaghan artificial viscosity alpha (dimensionless)
  double kinematic_viscosity = 1.0e-6;  // m^2/s, laminar viscosity (Morris 1997); water 1e-6
  double cfl = 0.25;                    // Courant number of the adaptive time step
  double max_time_step = 1.0e-3;        // s, upper bound of the adaptive time step
  Vec3 gravity{0.0, 0.0, -9.81};        // m/s^2
  // s, beyond the paper: gravity grows linearly from 0 to full over this time, so a drop seeded
  // as a sphere sinks into its shape instead of slumping and splashing (docs/model.md, 1);
  // 0 = full gravity from the start.
  double gravity_ramp_time = 0.0;
  // Beyond the paper (which has no wall term): `consistent` does no net work on a particle
  // over a closed path, so the wall feeds no jitter into the layer on it (docs/model.md, 2).
  WallPressure wall_pressure = WallPressure::mirror;
  // Beyond the paper: the wall's share in the density, the continuum (default) or its lattice
  // layers, which keep the layer on the wall at dx/2 (docs/model.md, 2).
  WallDensity wall_density = WallDensity::continuum;
  // Beyond the paper (its wall has no viscosity): the viscous stress of the liquid on the
  // solid, none (free), no-slip or Navier slip of length wall_slip_length (docs/model.md, 2).
  WallSlip wall_slip = WallSlip::free;
  double wall_slip_length = 0.0;  // m, b of wall_slip: navier; 0 = no slip
  // Beyond the paper: the density by the kernel sum (which reads low at a free surface, so the
  // pressure is clamped at 0 there and the liquid has no cohesion of its own), or carried by
  // the continuity equation from rho0 (a free surface keeps rho0, and the pressure may go
  // negative: the liquid holds together under tension). WCSPH only (docs/model.md, 1).
  DensityForm density_form = DensityForm::summation;
  // density_form continuity only: delta of Molteni & Colagrossi's density diffusion, which
  // keeps the carried density smooth (0.1 is their value; 0 = none).
  double density_diffusion = 0.1;
  // Numerics, not physics: the neighbour lists reach this fraction of the kernel support
  // farther, and are rebuilt only once some particle has moved half of that since the last
  // build (Verlet lists). Every pass still counts only the neighbours within the support, so
  // the physics is the same; only the order of the sums, and so their last bits, differs.
  // 0 = lists of the support itself, rebuilt every step (docs/performance.md).
  double neighbour_skin = 0.1;
  // Numerics, not physics: how the lists store each neighbour (NeighbourListForm); the same
  // lists in the same order, so the same bits (docs/performance.md).
  NeighbourListForm neighbour_lists = NeighbourListForm::indices;
  // Beyond the paper (which says only "SPH"): the pressure from the Tait equation (wcsph) or
  // solved for each step so that the fluid stays at rest density (dfsph, engine/dfsph.h).
  PressureSolver solver = PressureSolver::wcsph;
  // DFSPH only: the mean density excess left after a step, as a fraction of rho0, and the
  // same for the divergence (per step); each solve stops once below it.
  double density_tolerance = 1.0e-3;
  int max_solver_iterations = 100;  // DFSPH only: iterations per solve at most
  bool operator==(const FluidParams&) const = default;
};

// How the tension is formed (docs/model.md, section 3).
enum class TensionForm {
  paper,         // eq. (1) as written: (c / N_i) into the drop, no reaction partner (default)
  conservative,  // beyond the paper: pairwise cohesion, equal and opposite (engine/cohesion.h)
  physical,      // beyond the paper: surface tension gamma in N/m and Young's angle per surface
                 // (engine/physical_tension.h)
};

// How the physical form turns gamma and theta_e into forces (docs/model.md, section 3b).
enum class PhysicalForce {
  pairwise,  // balanced pair cohesion with Young-Dupre adhesion (engine/cohesion.h)
  csf,       // continuum surface force and a contact-line force (engine/physical_tension.h)
};

// Abe et al. interfacial tension, eq. (1): F_i = (c / N_i) * unit direction into the drop.
struct TensionParams {
  TensionForm form = TensionForm::paper;
  double c = 8.0e-5;            // N, the paper's c
  int neighbour_threshold = 0;  // the paper's N; 0 = 0.75 * full lattice neighbour count
  // false = the paper's force as written; true subtracts each drop's mean tension, without
  // which a drop propels itself (docs/model.md, section 3).
  bool remove_net_force = false;
  // 0 = the paper's hard switch at N. > 0: the force fades linearly to zero over this many
  // neighbours below N, so a particle crossing the threshold is not kicked (docs/model.md, 3).
  double threshold_ramp = 0.0;
  // 0 = the paper: c is a force in newtons, whatever the spacing. > 0 (N/m, beyond the paper):
  // c = c_per_length * dx, so the drop's shape does not change with the spacing
  // (docs/model.md, section 3); tension_c is then ignored.
  double c_per_length = 0.0;
  // Conservative form only, dimensionless, beyond the paper: how strongly the solid pulls the
  // liquid, against the liquid's pull on itself, so a small drop meets it at Young's angle
  // acos(2 wall_adhesion - 1): 0 (the default; the solid is not counted, as in the paper's
  // N_i) does not wet, 0.5 gives 90 deg, 1 spreads (docs/model.md, section 3).
  double wall_adhesion = 0.0;
  // Physical form only: the liquid's surface tension gamma, N/m (water at 20 degC: 0.072).
  double surface_tension = 0.072;
  // Physical form only: the force that carries gamma and theta_e.
  PhysicalForce physical_force = PhysicalForce::pairwise;
  // Physical form only: contact-line friction zeta, Pa s, the linearised molecular-kinetic line
  // friction (Blake & Haynes 1969): the line moves at U = gamma (cos theta_e - cos theta) / zeta.
  // 0 = none (the line moves as the liquid next to it does).
  double line_friction = 0.0;
  double c_at(double particle_spacing) const {
    return c_per_length > 0.0 ? c_per_length * particle_spacing : c;
  }
  // c of a particle whose nearest surface within reach is `surface` (-1: none): that surface's
  // own c when `surface_c` (one per surface, SurfaceMaterial::tension_c) has it, else c.
  double c_near(int surface, std::span<const double> surface_c) const {
    return surface >= 0 && static_cast<std::size_t>(surface) < surface_c.size()
               ? surface_c[static_cast<std::size_t>(surface)]
               : c;
  }
  bool operator==(const TensionParams&) const = default;
};

// Sato et al. dynamic contact angle drag, eq. (2): R_i = k_r |v_i . f_i| (-v_i).
struct DragParams {
  double k_r = 0.0;  // N, per particle that feels tension (the paper)
  // Beyond the paper: drag per unit length of contact line, N/m, on the particles of the
  // contact line only (touching the solid and exposed); each gets contact_line_k * dx, so the
  // total does not change with the particle spacing (docs/model.md, section 4).
  double contact_line_k = 0.0;
  // Beyond the paper: contact-line friction, Pa s (force per unit length of line per unit
  // speed): a contact-line particle gets -contact_line_friction * dx * |v_i . f_i| * v, linear
  // in its speed, so a drop slides at a speed that falls as 1/friction instead of being held
  // by a Coulomb-like threshold (docs/model.md, section 4).
  double contact_line_friction = 0.0;
  // Beyond the paper: contact-line pinning, N/m, a static (Coulomb-like) threshold force per
  // unit length of contact line. It acts on the contact-line band: particles within 2 dx of a
  // solid that feel tension and are exposed (N_i + wall share < N). Each stands for dx^2 / (2 dx)
  // of line and resists the motion of the line across the solid, normal to itself (along the
  // in-plane part of its tension), with at most pinning * dx / 2: the speed across loses at most
  // pinning * dx dt / (2 m) per update and stops there, never reverses. So a line does not move
  // until the liquid pulls it harder than that, advancing or receding (docs/model.md, section 4).
  double pinning = 0.0;
  double velocity_epsilon = 1.0e-3;  // m/s, regularises the unit velocity near v = 0
  bool operator==(const DragParams&) const = default;
};

// Which rule moves heat between neighbouring particles (the paper's Step 4).
enum class NeighbourHeatRule {
  paper_one_sided,  // i gains from warmer j only; j does not lose it (the paper; default)
  symmetric,        // pairwise-symmetric, conserves heat between particles
};

// Hirayama et al. heat transfer and evaporation, eqs. (4)-(7).
struct HeatParams {
  double conductivity_k = 0.601;          // 1/s, the paper's k (thermal conductivity of water)
  double air_temperature = 30.0;          // degC, t_a
  double evaporation_temperature = 29.0;  // degC, a particle reaching it is erased
  double heat_time_scale = 1.0;           // multiplies dt in eqs. (4)-(6); 1 = the paper
  NeighbourHeatRule neighbour_rule = NeighbourHeatRule::paper_one_sided;
  // Beyond the paper (EvaporationParams): the air's humidity H, 0-1, so that the far air holds
  // H c_sat(t_a) of vapour; and, with HeatForm::physical, the air-to-surface heat-transfer
  // coefficient, W/(m^2 K), on the colour-gradient area (0 = conduction through the still air
  // around the drop, in the vapour grid's geometry).
  double relative_humidity = 0.5;
  double air_heat_transfer = 0.0;
  bool operator==(const HeatParams&) const = default;
};

// How particles evaporate (docs/model.md, section 5).
enum class EvaporationForm {
  threshold,  // the paper's Step 6: a particle is erased at the evaporation temperature (default)
  diffusion,  // beyond the paper: mass leaves as vapour diffusing into the air (section 5b)
};

// How heat is counted (docs/model.md, section 5).
enum class HeatForm {
  paper,     // eqs. (4)-(7): temperature increments, k and l in 1/s (default)
  physical,  // beyond the paper: joules, water's heat capacity, latent heat (section 5c)
};

// Beyond the paper: evaporation by vapour diffusion in physical time, and heat in joules.
struct EvaporationParams {
  EvaporationForm form = EvaporationForm::threshold;
  HeatForm heat_form = HeatForm::paper;
  // S: mass and heat exchange run S times faster than the flow; the state stands for the
  // physical time S t (docs/model.md, section 5b says when S is small enough).
  double time_scale = 1.0;
  // A particle whose mass falls below this fraction of its seeded mass is removed, and what it
  // holds passes to its neighbours.
  double removal_fraction = 0.5;
  double vapour_cell_size = 0.0;  // m, the vapour grid's core cells; 0 = the particle spacing
  // The vapour field is solved again once the liquid's mass or its surface concentration
  // c_sat(T) - c_inf has changed by this fraction since the last solve (or its extent moved by
  // half a cell, or by this fraction of itself where that is more), and at the latest after
  // vapour_refresh_steps flow steps. 2 %: the rate lags the shape by at most about half of it
  // (docs/model.md 5b).
  double vapour_refresh_change = 0.02;
  int vapour_refresh_steps = 2000;
  bool operator==(const EvaporationParams&) const = default;
};

// What a solid surface is made of.
struct SurfaceMaterial {
  double temperature = 20.0;    // degC, t_s
  double conductivity_l = 0.1;  // 1/s, the paper's l (0 < l < 1)
  double friction = 0.0;        // 1/s, rate at which touching particles lose tangential speed
  double restitution = 0.0;     // fraction of the normal velocity kept on impact
  // N, beyond the paper: Abe's c for the particles within reach of this surface (wall_surface),
  // so each surface has a wettability of its own; < 0 = the model's c (docs/model.md, 3).
  double tension_c = -1.0;
  // deg, physical tension form only: Young's equilibrium contact angle theta_e of the liquid on
  // this surface, used as it is by the contact-line force (docs/model.md, 3).
  double contact_angle_deg = 90.0;
  // W/(m^2 K), heat_form physical: heat through the solid into the liquid on it, per area of
  // footprint and kelvin between the surface's temperature and the particle's; 0 = insulating.
  double conductance = 0.0;
  bool operator==(const SurfaceMaterial&) const = default;
};

struct Model {
  FluidParams fluid;
  TensionParams tension;
  DragParams drag;
  HeatParams heat;
  EvaporationParams evaporation;
  std::vector<SurfaceMaterial> surfaces;          // one per collision surface, same order
  Vec3 domain_min{-0.05, -0.05, -0.05};           // m; particles leaving the box are removed
  Vec3 domain_max{0.05, 0.05, 0.05};              // m
  bool operator==(const Model&) const = default;  // every field, bit for bit
};

// The physical form with its pair cohesion (the default force of that form).
inline bool density_by_continuity(const Model& m) {
  return m.fluid.density_form == DensityForm::continuity;
}

inline bool uses_pairwise_physical(const Model& m) {
  return m.tension.form == TensionForm::physical &&
         m.tension.physical_force == PhysicalForce::pairwise;
}

}  // namespace droplet
