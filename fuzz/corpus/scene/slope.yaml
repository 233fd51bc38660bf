# The built-in default scene: a 2 mm drop on a 30 degree slope in air warmer than the drop.
# It slides down the plate while it warms up and evaporates; heat_time_scale speeds the heat
# transfer up so that this happens within time.end. All keys: docs/scene-format.md.
name: default-slope
threads: 0                       # worker threads; 0 = all hardware threads

time:
  end: 4.0                       # s, simulated time to stop at (it is gone by about 2 s)
  output_interval: 0.05          # s, simulated time between output frames

# Particles leaving this box are removed. It holds the whole plate (length 0.08 at 30 deg
# spans +-0.0346 m in x and +-0.02 m in z) plus a 1 cm margin.
domain:
  min: [-0.045, -0.025, -0.03]   # m
  max: [0.045, 0.025, 0.03]      # m

fluid:                           # water, weakly compressible SPH (Monaghan 1992)
  rest_density: 1000.0           # kg/m^3, rho_0
  particle_spacing: 3.3e-4       # m, dx: the lattice the drop is seeded on
  smoothing_ratio: 1.3           # h / dx
  sound_speed: 0.0               # m/s, c_0 of the Tait equation; 0 = automatic
  tait_gamma: 7.0                # exponent of the Tait equation
  viscosity_alpha: 0.2           # artificial viscosity alpha
  kinematic_viscosity: 1.0e-6    # m^2/s, laminar viscosity
  cfl: 0.25                      # Courant number of the adaptive time step
  max_time_step: 1.0e-3          # s, upper bound of the time step
  gravity: [0.0, 0.0, -9.81]     # m/s^2

air:
  temperature: 35.0              # degC, t_a: warmer than the drop, so the drop heats up

model:
  tension_c: 8.0e-5              # N, c of Abe et al. eq. (1)
  tension_form: paper            # paper (eq. 1 as written) | conservative (pairwise cohesion:
                                 # a drop at rest stays at rest, docs/model.md 3)
  neighbour_threshold: 0         # N of Abe et al.; 0 = 0.75 * full lattice neighbour count
  remove_net_tension: true       # subtract each drop's mean tension force
  tension_threshold_ramp: 15     # neighbours; fade Abe's force out below N instead of a hard
                                 # switch (0 = the paper): a calmer drop, see docs/validation.md
  drag_kr: 7.0e-7                # N, k_r of Sato et al. eq. (2); 0 = no contact-angle drag
                                 # (without it the drop accelerates off the plate in 0.2 s)
  drag_velocity_epsilon: 1.0e-3  # m/s, regularises the velocity direction near v = 0
  conductivity_k: 0.601          # 1/s, k of Hirayama et al. (particle to particle)
  evaporation_temperature: 30.0  # degC, a particle reaching it is erased
  heat_time_scale: 30.0          # multiplies dt in the heat equations (1 = the paper);
                                 # 30 makes the drop evaporate in seconds, not minutes
  neighbour_heat_rule: paper     # paper (one-sided, as published) | symmetric

collision:
  backend: bullet                # bullet | fcl: the library that finds the triangles near a
                                 # particle; both give the same contacts, bullet is 10-20x faster

# The drop's centre sits radius + dx/2 above the plate along its normal (sin 30, 0, cos 30),
# 15 mm up-slope from the plate centre along (-cos 30, 0, sin 30).
drops:
  - shape: sphere
    position: [-0.011908, 0.0, 0.009375]  # m, centre
    radius: 2.0e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, at rest
    temperature: 20.0            # degC, initial

# A generated plate, centred at position, descending towards +x.
surfaces:
  - slope_deg: 30.0              # deg
    length: 0.08                 # m, down the slope
    width: 0.03                  # m, across the slope
    position: [0.0, 0.0, 0.0]    # m, plate centre
    rotation_deg: [0.0, 0.0, 0.0]  # deg, extra rotation about x, y, z
    temperature: 35.0            # degC, t_s: at air temperature, as in a warm room
    conductivity_l: 0.05         # 1/s, l of Hirayama et al. (surface to particle)
    friction: 0.0                # 1/s, rate at which touching particles lose tangential speed
    restitution: 0.0             # fraction of normal velocity kept on impact

stop_when_evaporated: true       # end early once every particle has evaporated
