# Two 1.2 mm drops running off a CAD part: meshes/cad_part.stl, a binary STL in millimetres
# with z up, as CAD programs export it: a 30 mm wide, 2 mm thick panel whose top is a 10 mm
# flat at z = 18 mm, a fillet of radius 8 mm into a 30 degree slope 28 mm long, a fillet back
# to level and a 6 mm lip ending at x = 18.2 mm, z = 1.9 mm (scripts/make-meshes.py).
# Drop 0 starts on the flat moving at 0.15 m/s towards the rounded edge; drop 1 sits on the
# slope. Frictionless, no contact-angle drag: both slide down at about g sin 30 = 4.9 m/s^2,
# towards the lower fillet and the lip. Warm air (40 degC) and a warm part (45 degC), with heat
# running 200 times faster than in the paper, heat the 20 degC drops while they slide: the
# first particle evaporates (30 degC) at about 0.06 s and the last at 0.134 s (measured), on the
# part, before either drop reaches the lip (without heat they fall off its end at about 0.13 s
# and 0.17 s). The run ends when no particle is left. All keys: docs/scene-format.md.
name: cad-part
threads: 0                       # worker threads; 0 = all hardware threads

time:
  end: 0.25                      # s, simulated time to stop at
  output_interval: 0.01          # s, simulated time between output frames

# The part spans x -30 .. 18.2 mm, y -15 .. 15 mm, z -0.14 .. 18 mm; the box adds room for the
# drops to leave the lip and fall 10 mm before they are removed.
domain:
  min: [-0.04, -0.025, -0.01]    # m, lower corner
  max: [0.04, 0.025, 0.03]       # m, upper corner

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
  temperature: 40.0              # degC, t_a: warmer than the drops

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

# Drop 0: on the flat (z = 18 mm), radius + dx/2 = 1.365 mm above it, 3 mm before the edge
# where the fillet starts (x = -20 mm). Drop 1: 8 mm down the slope from the end of the upper
# fillet, (-16, 16.928) mm, along (cos 30, -sin 30), then 1.365 mm along the normal
# (sin 30, cos 30).
drops:
  - shape: sphere
    position: [-0.023, -0.006, 0.019365]  # m, centre
    radius: 1.2e-3               # m
    velocity: [0.15, 0.0, 0.0]   # m/s, towards the edge
    temperature: 20.0            # degC
  - shape: sphere
    position: [-0.0083893, 0.006, 0.0141101]  # m, centre
    radius: 1.2e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, at rest
    temperature: 20.0            # degC

surfaces:
  - mesh: ../meshes/cad_part.stl # relative to this file's folder (scenes/)
    units: mm                    # the file is in millimetres (same as scale: 0.001)
    up_axis: z                   # and z up, as exported
    position: [0.0, 0.0, 0.0]    # m
    rotation_deg: [0.0, 0.0, 0.0]  # deg
    temperature: 45.0            # degC, t_s: a warm part
    conductivity_l: 0.05         # 1/s, l of Hirayama et al. (surface to particle)
    friction: 0.0                # 1/s, frictionless: the drops slide freely
    restitution: 0.0             # fraction of normal velocity kept on impact

stop_when_evaporated: true       # end early once no particle is left (here: once both fell off)
