# A drop sliding down a 30 degree plate with a dynamic contact angle: Sato's drag in its
# contact-line form (model.drag_contact_line_kr, N per metre of contact line, docs/model.md
# section 4) holds the rim of the drop back, so the front (advancing) angle opens above the rear
# (receding) one. A 1 mm drop at dx = 0.2 mm (R/5, 515 particles) starts at rest as a sphere
# touching the plate, 4 cm up-slope from its centre. Nothing heats or evaporates. The run prints
# the final advancing and receding angles; series.csv has them at every frame (advancing_deg,
# receding_deg) with the centroid velocity. docs/validation.md ("Dynamic contact angle (Sato
# drag)") has the measured behaviour against the drag and the slope.
#
# Change the slope angle with   --set surfaces.0.slope_deg=45   (and move the drop with it:
# its centre must sit radius + dx/2 above the plate along the normal (sin a, 0, cos a), 4 cm
# up-slope along (-cos a, 0, sin a); at 45 degrees that is --set drops.0.position=[-0.027506,0,0.029062]).
# Change the drag with --set model.drag_contact_line_kr=1 (0 = slides freely off the plate).
# All keys: docs/scene-format.md.
name: slope-dynamic              # name of the run (default output folder droplet-out/slope-dynamic)
threads: 0                       # worker threads; 0 = all hardware threads

time:
  end: 0.5                       # s, simulated time to stop at
  output_interval: 0.005         # s, simulated time between output frames (the angles
                                 # scatter 10-20 degrees frame to frame: average them)

# Particles leaving this box are removed. It holds the plate at any slope up to 60 degrees
# (x and z within +-0.05 m) plus a margin.
domain:
  min: [-0.06, -0.02, -0.06]     # m, lower corner
  max: [0.06, 0.02, 0.06]        # m, upper corner

fluid:                           # water, weakly compressible SPH (Monaghan 1992)
  rest_density: 1000.0           # kg/m^3, rho_0
  particle_spacing: 2.0e-4       # m, dx: R/5
  smoothing_ratio: 1.3           # h / dx
  sound_speed: 0.0               # m/s, c_0 of the Tait equation; 0 = automatic
  tait_gamma: 7.0                # exponent of the Tait equation
  viscosity_alpha: 0.2           # artificial viscosity alpha
  kinematic_viscosity: 1.0e-6    # m^2/s, laminar viscosity (water)
  cfl: 0.25                      # Courant number of the adaptive time step
  max_time_step: 1.0e-3          # s, upper bound of the time step
  gravity: [0.0, 0.0, -9.81]     # m/s^2

air:
  temperature: 20.0              # degC, t_a: the drop's temperature, no heat flows

model:
  tension_c: 3.0e-5              # N, c of Abe et al. eq. (1): with the ramp below a static
                                 # cap of about 93 degrees on a level plate at this spacing
  neighbour_threshold: 0         # N of Abe et al.; 0 = 0.75 * full lattice neighbour count (60)
  remove_net_tension: true       # subtract each drop's mean tension force (no self-propulsion)
  tension_threshold_ramp: 15.0   # neighbours; Abe's force fades to 0 over the last 15 below N
  drag_kr: 0.0                   # N, the paper's k_r on every particle that feels tension; off
  drag_contact_line_kr: 0.3      # N/m, Sato's drag on the contact-line particles only (each
                                 # gets this x dx); at 0.3 the drop slides in stick-slip at a
                                 # few cm/s with about 20 degrees of hysteresis, at 1 it pins
  drag_velocity_epsilon: 1.0e-3  # m/s, regularises the velocity direction near v = 0
  conductivity_k: 0.601          # 1/s, k of Hirayama et al. (particle to particle)
  evaporation_temperature: 100.0 # degC, far above anything here: nothing evaporates
  heat_time_scale: 1.0           # multiplies dt in the heat equations (1 = the paper)
  neighbour_heat_rule: paper     # paper (one-sided, as published) | symmetric

collision:
  backend: bullet                # fcl | bullet: same contacts; bullet is faster at this size

# The drop's centre sits radius + dx/2 = 1.1 mm above the plate along its normal
# (sin 30, 0, cos 30), 4 cm up-slope from the plate centre along (-cos 30, 0, sin 30).
drops:
  - shape: sphere
    position: [-0.03409102, 0.0, 0.02095263]  # m, centre
    radius: 1.0e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, at rest
    temperature: 20.0            # degC, initial

# A generated plate, centred at position, descending towards +x.
surfaces:
  - slope_deg: 30.0              # deg; change with --set surfaces.0.slope_deg=45 (see above)
    length: 0.10                 # m, down the slope
    width: 0.03                  # m, across the slope
    position: [0.0, 0.0, 0.0]    # m, plate centre
    rotation_deg: [0.0, 0.0, 0.0]  # deg, extra rotation about x, y, z
    temperature: 20.0            # degC, t_s
    conductivity_l: 0.1          # 1/s, l of Hirayama et al.; no effect, all at 20 degC
    friction: 0.0                # 1/s, rate at which touching particles lose tangential speed
    restitution: 0.0             # fraction of normal velocity kept on impact

stop_when_evaporated: true       # end early once no particle is left (here: all slid off)
