# A drop in warm air over a neutral plate: evaporation from the surface. A 1 mm drop at 20 degC
# rests on a level plate at 20 degC (its own temperature, so the plate brings no heat) in air
# at 45 degC. Heat enters only through the particles exposed to the air (N_i + wall share < N,
# Hirayama's k / N_a), so the drop evaporates from its free surface inwards.
# heat_time_scale speeds the heat transfer up so that this happens in a fraction of a second of
# simulated time instead of minutes (about 11 s wall on one core). All keys: docs/scene-format.md.
name: warm-air                   # name of the run (default output folder droplet-out/warm-air)
threads: 0                       # worker threads; 0 = all hardware threads

time:
  end: 0.5                       # s, simulated time to stop at (the drop is gone by 0.24 s)
  output_interval: 0.005         # s, simulated time between output frames

# Particles leaving this box are removed. It holds the 1 cm plate plus a 5 mm margin.
domain:
  min: [-0.01, -0.01, -0.005]    # m, lower corner
  max: [0.01, 0.01, 0.01]        # m, upper corner

fluid:                           # water, weakly compressible SPH (Monaghan 1992)
  rest_density: 1000.0           # kg/m^3, rho_0
  particle_spacing: 2.0e-4       # m, dx: R/5, 515 particles in the drop
  smoothing_ratio: 1.3           # h / dx
  sound_speed: 0.0               # m/s, c_0 of the Tait equation; 0 = automatic
  tait_gamma: 7.0                # exponent of the Tait equation
  viscosity_alpha: 0.2           # artificial viscosity alpha
  kinematic_viscosity: 1.0e-6    # m^2/s, laminar viscosity (water)
  cfl: 0.25                      # Courant number of the adaptive time step
  max_time_step: 1.0e-3          # s, upper bound of the time step
  gravity: [0.0, 0.0, -9.81]     # m/s^2

air:
  temperature: 45.0              # degC, t_a: warm air, the only heat source

model:
  tension_c: 2.0e-5              # N, c of Abe et al. eq. (1); with the ramp below a cap of
                                 # about 75-80 degrees at this resolution (docs/validation.md)
  neighbour_threshold: 0         # N of Abe et al.; 0 = 0.75 * full lattice neighbour count (60)
  remove_net_tension: true       # subtract each drop's mean tension force (no self-propulsion)
  tension_threshold_ramp: 15.0   # neighbours; Abe's force fades to 0 over the last 15 below N
  drag_kr: 0.0                   # N, k_r of Sato et al. eq. (2); a level plate needs none
  drag_contact_line_kr: 0.0      # N/m, contact-line form of Sato's drag; off
  drag_velocity_epsilon: 1.0e-3  # m/s, regularises the velocity direction near v = 0
  conductivity_k: 0.601          # 1/s, k of Hirayama et al. (particle to particle)
  evaporation_temperature: 30.0  # degC, a particle reaching it is erased
  heat_time_scale: 200.0         # multiplies dt in the heat equations (1 = the paper);
                                 # 200: the drop settles into its cap (about 0.05 s), warms,
                                 # and is gone by about 0.24 s instead of minutes
  neighbour_heat_rule: paper     # paper (one-sided, as published) | symmetric (conserves heat)

collision:
  backend: bullet                # fcl | bullet: same contacts; bullet is faster at this size

# The drop's centre sits radius + dx/2 above the plate: it starts as a sphere touching it and
# settles into a cap within about 15 ms while it heats.
drops:
  - shape: sphere
    position: [0.0, 0.0, 1.1e-3] # m, centre
    radius: 1.0e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, at rest
    temperature: 20.0            # degC, initial

surfaces:
  - slope_deg: 0.0               # deg, level
    length: 0.01                 # m
    width: 0.01                  # m
    position: [0.0, 0.0, 0.0]    # m, plate centre
    rotation_deg: [0.0, 0.0, 0.0]  # deg, extra rotation about x, y, z
    temperature: 20.0            # degC, t_s: the drop's temperature, a neutral plate
    conductivity_l: 0.05         # 1/s, l of Hirayama et al.; no effect while t_s = t_i
    friction: 0.0                # 1/s, rate at which touching particles lose tangential speed
    restitution: 0.0             # fraction of normal velocity kept on impact

stop_when_evaporated: true       # end early once every particle has evaporated
