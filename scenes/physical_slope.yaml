# A 1 mm water drop on a 30 degree slope with physical inputs: surface tension in N/m, Young's
# contact angle, and the liquid's viscous stress on the solid (model.tension_form: physical,
# docs/model.md section 3b; fluid.wall_slip, section 2). Nothing is calibrated.
# What to expect (docs/validation.md, "Sessile drops against Young-Laplace"): the drop slides,
# and keeps accelerating over this run. This form has no contact-angle hysteresis yet (issue 15),
# so nothing holds the drop, and a real drop without hysteresis slides too. The wall's no-slip
# stress is what slows it: measured at R0/dx = 6 (one run, one thread, 28 s), its centroid
# accelerates at about 2.6 m/s^2 from 0.04 to 0.08 s and 2 m/s^2 after, against 5 m/s^2 =
# g sin 30 deg with `wall_slip: free` (the frictionless wall, where it slides as a block). At
# 0.1 s it has run 18 mm down the plate and moves at 0.3 m/s, its line angle 84-96 deg.
# All keys are documented in docs/scene-format.md.
name: physical-slope
threads: 0                       # 0 = all hardware threads

time:
  end: 0.1                       # s
  output_interval: 0.005         # s

# The plate (0.04 m long at 30 deg) spans +-0.0173 m in x and +-0.01 m in z.
domain:
  min: [-0.025, -0.015, -0.015]  # m
  max: [0.025, 0.015, 0.015]     # m

fluid:
  particle_spacing: 1.6666666666666666e-4  # m, R0 / 6
  gravity: [0.0, 0.0, -9.81]     # m/s^2; Bond number rho g R0^2 / gamma = 0.136
  wall_pressure: consistent      # the pairs need the energy-consistent wall push (section 2)
  wall_slip: no_slip             # the liquid's viscous stress on the plate (section 2)

air:
  temperature: 20.0              # degC, the drop's: no heat flows

model:
  tension_form: physical         # gamma and Young's angle, nothing calibrated
  physical_force: pairwise       # balanced pair cohesion, Young-Dupre adhesion (the default)
  surface_tension: 0.072         # N/m, water at 20 degC
  evaporation_temperature: 100.0 # degC, far above anything here: nothing evaporates

# The drop's centre sits radius + dx/2 above the plate along its normal (sin 30, 0, cos 30),
# 12 mm up-slope from the plate's centre along (-cos 30, 0, sin 30).
drops:
  - radius: 1.00001e-3           # m (a hair over 1 mm: the lattice sites at 1 mm are in)
    position: [-9.8506e-3, 0.0, 6.9382e-3]  # m
    temperature: 20.0            # degC

surfaces:
  - slope_deg: 30.0
    length: 0.04                 # m, along the slope
    width: 0.02                  # m
    temperature: 20.0            # degC
    contact_angle_deg: 90.0      # Young's angle theta_e of this plate
