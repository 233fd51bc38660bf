# A 1 mm water drop on a level plate with physical inputs: surface tension in N/m and Young's
# contact angle, nothing calibrated (model.tension_form: physical, docs/model.md section 3b).
# The drop is seeded as a sphere just above the plate; it wets the plate and settles into a
# cap at rest within about 0.05 s. Measured against the Young-Laplace equation for this volume
# (docs/validation.md, "Sessile drops against Young-Laplace"): at 90 deg and R0/dx = 9 the angle
# at the line reads 92-94 deg, the cap as a whole is taller (height +16 %, footprint -11 %). Change
# contact_angle_deg below for another surface (45 and 135 deg measured too).
# All keys are documented in docs/scene-format.md.
name: physical-sessile
threads: 0                       # 0 = all hardware threads

time:
  end: 0.1                       # s
  output_interval: 0.005         # s

domain:
  min: [-0.012, -0.012, -0.004]  # m
  max: [0.012, 0.012, 0.012]     # m

fluid:
  particle_spacing: 1.1111111111111112e-4  # m, R0 / 9
  gravity: [0.0, 0.0, -9.81]     # m/s^2; Bond number rho g R0^2 / gamma = 0.136
  wall_pressure: consistent      # the pairs need the energy-consistent wall push (section 2)

air:
  temperature: 20.0              # degC, the drop's: no heat flows

model:
  tension_form: physical         # gamma and Young's angle, nothing calibrated
  physical_force: pairwise       # balanced pair cohesion, Young-Dupre adhesion (the default)
  surface_tension: 0.072         # N/m, water at 20 degC
  evaporation_temperature: 100.0 # degC, far above anything here: nothing evaporates

drops:
  - radius: 1.00001e-3           # m (a hair over 1 mm: the lattice sites at 1 mm are in)
    position: [0.0, 0.0, 1.0556e-3]  # m, the sphere's bottom dx/2 above the plate
    temperature: 20.0            # degC

surfaces:
  - slope_deg: 0.0
    length: 0.02                 # m
    width: 0.02                  # m
    temperature: 20.0            # degC
    contact_angle_deg: 90.0      # Young's angle theta_e of this plate
