# A 1.5 mm drop crossing from one material to another on one imported plate:
# meshes/two_materials.obj, a level 40 mm x 20 mm plate in metres whose half x < 0 is
# material "steel" and half x > 0 material "ptfe" (two_materials.mtl). `material_overrides`
# gives the PTFE surface parameters of its own, so the file is split into two collision
# surfaces at load: the steel half is warm (45 degC) and slows touching particles (friction
# 30 1/s), the PTFE half is cool (20 degC) and frictionless. (Two surfaces loading the
# file with `materials: [steel]` and `materials: [ptfe]` would do the same.) The PTFE is also
# less wettable: its tension_c (Abe's c for the particles within reach of it) is 3x the
# model's. Tilted 15 degrees about y, the drop starts on the steel 8 mm before the border,
# creeps down warming up at a cap angle of 31-64 deg (0.04-0.08 s), reaches the border at about
# 0.08 s, beads up on the PTFE (58-150 deg, 10-45 contact particles instead of 55-90; with the
# model's c there it stays at 31-38 deg) while it speeds up. In 40 degC air with heat 200
# times faster than in the paper it evaporates (30 degC) from about 0.06 s, faster on the warm
# steel (70 particles gone by 0.08 s) than on the cool PTFE (31 more by 0.12 s), and is gone at
# 0.154 s (measured), before it reaches the lower edge (without heat it runs off at about
# 0.17 s). The run ends when no particle is left. All keys: docs/scene-format.md.
name: two-materials
threads: 0                       # worker threads; 0 = all hardware threads

time:
  end: 0.3                       # s, simulated time to stop at
  output_interval: 0.01          # s, simulated time between output frames

# The tilted plate spans x +-19.3 mm, y +-10 mm, z -5.2 .. 5.2 mm; 1 cm around it.
domain:
  min: [-0.03, -0.02, -0.016]    # m, lower corner
  max: [0.03, 0.02, 0.016]       # m, upper corner

fluid:                           # water, weakly compressible SPH (Monaghan 1992)
  rest_density: 1000.0           # kg/m^3, rho_0
  particle_spacing: 3.3e-4       # m, dx
  smoothing_ratio: 1.3           # h / dx
  sound_speed: 0.0               # m/s, c_0 of the Tait equation; 0 = automatic
  tait_gamma: 7.0                # exponent of the Tait equation
  viscosity_alpha: 0.2           # artificial viscosity alpha
  kinematic_viscosity: 1.0e-6    # m^2/s, laminar viscosity (water)
  cfl: 0.25                      # Courant number of the adaptive time step
  max_time_step: 1.0e-3          # s, upper bound of the time step
  gravity: [0.0, 0.0, -9.81]     # m/s^2

air:
  temperature: 40.0              # degC, t_a: warm air

model:
  tension_c: 8.0e-5              # N, c of Abe et al. eq. (1)
  neighbour_threshold: 0         # N of Abe et al.; 0 = 0.75 * full lattice neighbour count
  remove_net_tension: true       # subtract each drop's mean tension force (no self-propulsion)
  drag_kr: 0.0                   # N, k_r of Sato et al. eq. (2); 0 = no contact-angle drag
  drag_velocity_epsilon: 1.0e-3  # m/s, regularises the velocity direction near v = 0
  conductivity_k: 0.601          # 1/s, k of Hirayama et al. (particle to particle)
  evaporation_temperature: 30.0    # degC
  heat_time_scale: 200.0          # multiplies dt in the heat equations (1 = the paper)
  neighbour_heat_rule: paper     # paper (one-sided, as published) | symmetric

# The centre sits radius + dx/2 = 1.665 mm above the plate along its normal (sin 15, 0, cos 15),
# over the plate point x = -8 mm (on the steel), which the tilt moves to
# (-8 cos 15, 0, 8 sin 15) mm.
drops:
  - shape: sphere
    position: [-0.0072965, 0.0, 0.0036789]  # m, centre
    radius: 1.5e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, at rest
    temperature: 20.0            # degC

surfaces:
  - mesh: ../meshes/two_materials.obj  # relative to this file's folder (scenes/)
    units: m                     # the file is in metres
    rotation_deg: [0.0, 15.0, 0.0]  # deg: tilted 15 degrees, descending towards +x
    temperature: 45.0            # degC, t_s: warm steel (every material without an override)
    conductivity_l: 0.05         # 1/s, l of Hirayama et al.
    friction: 30.0               # 1/s: touching particles lose tangential speed
    restitution: 0.0
    material_overrides:          # materials of the file with parameters of their own; each
      ptfe:                      # starts from the surface's values above
        temperature: 20.0        # degC: at air temperature
        friction: 0.0            # 1/s: slippery
        tension_c: 2.4e-4        # N: Abe's c near the PTFE, 3x model.tension_c (beads up)

stop_when_evaporated: true       # end early once every particle has evaporated
