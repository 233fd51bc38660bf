# A sessile drop: a 2 mm drop at rest on a level plate, everything at 20 degC, no evaporation.
# It settles into a cap under gravity and interfacial tension; use it to check the contact
# shape and that the drop stays put. All keys are documented in docs/scene-format.md.
name: sessile
threads: 0                       # 0 = all hardware threads

time:
  end: 1.0                       # s
  output_interval: 0.05          # s

domain:                          # the plate (3 cm square) plus 1 cm margin
  min: [-0.025, -0.025, -0.01]   # m
  max: [0.025, 0.025, 0.02]      # m

fluid:
  rest_density: 1000.0           # kg/m^3
  particle_spacing: 3.3e-4       # m
  smoothing_ratio: 1.3
  sound_speed: 0.0               # m/s; 0 = automatic
  tait_gamma: 7.0
  viscosity_alpha: 0.2
  kinematic_viscosity: 1.0e-6    # m^2/s
  cfl: 0.25
  max_time_step: 1.0e-3          # s
  gravity: [0.0, 0.0, -9.81]     # m/s^2

air:
  temperature: 20.0              # degC, t_a = drop temperature: no heat flows

model:
  tension_c: 1.79e-4             # N, c: about 90 degrees for this drop at this spacing, from
                                 # droplet calibrate --contact-angle 90 scenes/sessile.yaml
  neighbour_threshold: 0         # N; 0 = automatic
  remove_net_tension: true
  tension_threshold_ramp: 15     # neighbours; fade the force out below N (0 = the paper's switch)
  drag_kr: 0.0                   # N, k_r
  drag_velocity_epsilon: 1.0e-3  # m/s
  conductivity_k: 0.601          # 1/s, k
  evaporation_temperature: 100.0 # degC, far above anything here: nothing evaporates
  heat_time_scale: 1.0
  neighbour_heat_rule: paper

drops:
  - shape: sphere
    position: [0.0, 0.0, 2.165e-3]  # m, radius + dx/2 above the plate
    radius: 2.0e-3               # m
    velocity: [0.0, 0.0, 0.0]    # m/s, at rest
    temperature: 20.0            # degC

surfaces:
  - slope_deg: 0.0               # level
    length: 0.03                 # m
    width: 0.03                  # m
    position: [0.0, 0.0, 0.0]    # m
    rotation_deg: [0.0, 0.0, 0.0]
    temperature: 20.0            # degC, t_s
    conductivity_l: 0.05         # 1/s, l
    friction: 0.0
    restitution: 0.0

stop_when_evaporated: true
