# A 1.5 mm drop sliding across scratches and grooves: meshes/grooved_plate.obj, a level
# 30 mm x 20 mm sheet in millimetres with straight grooves along y, at x = -9, -6, -3, 0, 3,
# 6, 9 mm, of widths 0.1, 0.2, 0.25, 0.6, 1.0, 0.15, 0.6 mm and depths 0.05 to 0.3 mm
# (scripts/make-meshes.py): the four narrower than a particle spacing (0.33 mm) are scratches
# the fluid cannot enter, the three wider ones are grooves a particle fits in. The plate is
# tilted 15 degrees about y here (rotation_deg), so it descends towards +x and the drop,
# starting 12 mm up-slope from the centre, slides across the grooves at up to g sin 15 =
# 2.5 m/s^2 (about 22 mm in 0.14 s without heat, measured). Frictionless, no drag. Warm air
# (40 degC) and plate (45 degC), heat 200 times faster than in the paper: the drop evaporates
# (30 degC) while it crosses the grooves, from about 0.06 s to 0.131 s (measured), with no
# particle left behind in a groove. All keys: docs/scene-format.md.
name: grooved
threads: 0                       # worker threads; 0 = all hardware threads

time:
  end: 0.14                      # s, simulated time to stop at (the drop is 3 mm from the
                                 # lower edge then, having crossed every groove)
  output_interval: 0.01          # s, simulated time between output frames

# The tilted plate spans x +-14.5 mm, y +-10 mm, z -3.9 .. 3.9 mm; 1 cm around it.
domain:
  min: [-0.025, -0.02, -0.015]   # m, lower corner
  max: [0.025, 0.02, 0.015]      # m, upper corner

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
  temperature: 40.0              # degC, t_a: warmer than the drop

model:
  tension_c: 8.0e-5              # N, c of Abe et al. eq. (1)
  neighbour_threshold: 0         # N of Abe et al.; 0 = 0.75 * full lattice neighbour count
  remove_net_tension: true       # subtract each drop's mean tension force (no self-propulsion)
  drag_kr: 0.0                   # N, k_r of Sato et al. eq. (2); 0 = no contact-angle drag
  drag_velocity_epsilon: 1.0e-3  # m/s, regularises the velocity direction near v = 0
  conductivity_k: 0.601          # 1/s, k of Hirayama et al. (particle to particle)
  evaporation_temperature: 30.0    # degC
  heat_time_scale: 200.0          # multiplies dt in the heat equations (1 = the paper): fast, to evaporate within the slide
  neighbour_heat_rule: paper     # paper (one-sided, as published) | symmetric

# The centre sits radius + dx/2 = 1.665 mm above the plate along its normal (sin 15, 0, cos 15),
# over the plate point x = -12 mm, which the tilt moves to (-12 cos 15, 0, 12 sin 15) mm.
drops:
  - shape: sphere
    position: [-0.0111602, 0.0, 0.0047141]  # m, centre
    radius: 1.5e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, at rest
    temperature: 20.0            # degC

surfaces:
  - mesh: ../meshes/grooved_plate.obj  # relative to this file's folder (scenes/)
    units: mm                    # the file is in millimetres
    position: [0.0, 0.0, 0.0]    # m
    rotation_deg: [0.0, 15.0, 0.0]  # deg: tilted 15 degrees, descending towards +x
    temperature: 45.0            # degC, t_s: a warm plate
    conductivity_l: 0.05         # 1/s
    friction: 0.0                # 1/s
    restitution: 0.0             # fraction of normal velocity kept on impact

stop_when_evaporated: true       # end early once every particle has evaporated (never here)
