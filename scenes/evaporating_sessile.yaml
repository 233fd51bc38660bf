# A 1 uL drop of water evaporating on a level plate in still air at 25 degC and 50 % relative
# humidity, by vapour diffusion (docs/model.md 5b): Hu & Larson (2002) give it about 13-17 min.
# evaporation_time_scale 1000 runs the mass exchange 1000 times faster than the flow, so 1 s of
# flow stands for 1000 s (series.csv physical_time); the shape stays quasi-static (5b).
# All keys: docs/scene-format.md.
name: evaporating-sessile
threads: 0                       # 0 = all hardware threads

time:
  end: 1.2                       # s of flow: 1200 s of physical time, past the drop's life
  output_interval: 0.02          # s

domain:                          # the plate (1 cm square) plus margins
  min: [-0.01, -0.01, -0.005]    # m
  max: [0.01, 0.01, 0.01]        # m

fluid:
  particle_spacing: 1.0e-4       # m: R/6 for the 0.62 mm drop, about 1000 particles

air:
  temperature: 25.0              # degC
  relative_humidity: 0.5         # the far air holds half the saturated vapour

model:
  tension_c_per_length: 0.05     # N/m: c = 0.05 dx, the same shape at any spacing
  tension_threshold_ramp: 15     # neighbours
  remove_net_tension: true
  evaporation_temperature: 100.0 # degC: the paper's threshold is not used here
  evaporation_form: diffusion    # vapour diffusing into the air (docs/model.md 5b)
  heat_form: paper               # the paper's heat: everything is at 25 degC, no heat flows
  evaporation_time_scale: 1000   # S

drops:
  - shape: sphere
    position: [0.0, 0.0, 0.67e-3]  # m, radius + dx/2 above the plate
    radius: 0.62e-3              # m: 1.0 uL
    temperature: 25.0            # degC

surfaces:
  - slope_deg: 0.0               # level
    length: 0.01                 # m
    width: 0.01                  # m
    temperature: 25.0            # degC
stop_when_evaporated: true
