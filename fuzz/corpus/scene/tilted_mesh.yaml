# A 1.5 mm drop sliding down a plate loaded from a mesh file: meshes/tilted_plate.obj, a
# 60 mm x 30 mm plate tilted 20 degrees, descending towards +x, normal (sin 20, 0, cos 20).
# The same set-up as a generated slope plate, but through the mesh importer (assimp) and the
# mesh path resolution. The walls are frictionless and there is no contact-angle drag, so the
# drop slides freely downhill at about g sin 20 = 3.4 m/s^2; time.end is short enough that it
# is still on the plate at the end (about 37 mm travelled of the 50 mm in front of it) and the
# run takes seconds.
# Nothing heats or evaporates. All keys: docs/scene-format.md.
name: tilted-mesh                # name of the run (default output folder droplet-out/tilted-mesh)
threads: 0                       # worker threads; 0 = all hardware threads

time:
  end: 0.15                      # s, simulated time to stop at
  output_interval: 0.025         # s, simulated time between output frames (7 frames)

# Particles leaving this box are removed. The plate spans +-0.0282 m in x, +-0.015 m in y and
# +-0.0103 m in z; the box adds at least 1 cm on every side.
domain:
  min: [-0.04, -0.025, -0.025]   # m, lower corner
  max: [0.04, 0.025, 0.025]      # m, upper corner

fluid:                           # water, weakly compressible SPH (Monaghan 1992)
  rest_density: 1000.0           # kg/m^3, rho_0
  particle_spacing: 3.3e-4       # m, dx: about 390 particles in the 1.5 mm drop
  smoothing_ratio: 1.3           # h / dx
  sound_speed: 0.0               # m/s, c_0 of the Tait equation; 0 = automatic
  tait_gamma: 7.0                # exponent of the Tait equation
  viscosity_alpha: 0.2           # artificial viscosity alpha
  kinematic_viscosity: 1.0e-6    # m^2/s, laminar viscosity (water)
  cfl: 0.25                      # Courant number of the adaptive time step
  max_time_step: 1.0e-3          # s, upper bound of the time step
  gravity: [0.0, 0.0, -9.81]     # m/s^2

air:
  temperature: 20.0              # degC, t_a: the same as the drop and the plate, no heat flows

model:
  tension_c: 8.0e-5              # N, c of Abe et al. eq. (1)
  neighbour_threshold: 0         # N of Abe et al.; 0 = 0.75 * full lattice neighbour count
  remove_net_tension: true       # subtract the drop's mean tension force (no self-propulsion)
  drag_kr: 0.0                   # N, k_r of Sato et al. eq. (2); 0 = no contact-angle drag
  drag_velocity_epsilon: 1.0e-3  # m/s, regularises the velocity direction near v = 0
  conductivity_k: 0.601          # 1/s, k of Hirayama et al. (particle to particle)
  evaporation_temperature: 100.0 # degC, far above anything here: nothing evaporates
  heat_time_scale: 1.0           # multiplies dt in the heat equations (1 = the paper)
  neighbour_heat_rule: paper     # paper (one-sided, as published) | symmetric

# The drop's centre sits radius + dx/2 = 1.665 mm above the plate along its normal
# (sin 20, 0, cos 20), 20 mm up-slope from the plate centre along (-cos 20, 0, sin 20):
# 10 mm below the upper edge, 50 mm above the lower one.
drops:
  - shape: sphere                # sphere | box
    position: [-0.018224389, 0.0, 0.008404991]  # m, centre
    radius: 1.5e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, starts at rest
    temperature: 20.0            # degC, initial

surfaces:
  - mesh: ../meshes/tilted_plate.obj  # relative to this file's folder (scenes/)
    scale: 1.0                   # the file is in metres already
    position: [0.0, 0.0, 0.0]    # m, the mesh is centred at the origin as it is
    rotation_deg: [0.0, 0.0, 0.0]  # deg, the tilt is in the file itself
    temperature: 20.0            # degC, t_s
    conductivity_l: 0.05         # 1/s, l of Hirayama et al. (surface to particle)
    friction: 0.0                # 1/s, no tangential slow-down: the drop slides freely
    restitution: 0.0             # fraction of normal velocity kept on impact

stop_when_evaporated: true       # end early once every particle has evaporated (never here)
