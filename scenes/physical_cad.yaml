# A 1 mm water drop on the CAD part, tilted by -30 deg about y so that its 30 deg ramp lies
# level, with physical inputs: surface tension in N/m and Young's contact angle, nothing
# calibrated (model.tension_form: physical, docs/model.md section 3b). The drop is seeded as a
# sphere dx/2 above the ramp and settles there within about 0.05 s. (On the ramp as it stands,
# 30 deg to gravity, the drop slides off: nothing holds a contact line on a slope before issue
# 15's hysteresis.) Measured: docs/validation.md, "Sessile drops against Young-Laplace".
# All keys are documented in docs/scene-format.md.
name: physical-cad
threads: 0                       # 0 = all hardware threads

time:
  end: 0.1                       # s
  output_interval: 0.005         # s

domain:
  min: [-0.025, -0.005, 0.0]     # m, around the ramp; a particle that leaves it is counted
  max: [-0.002, 0.015, 0.015]    # m

fluid:
  particle_spacing: 1.6666666666666666e-4  # m, R0 / 6
  gravity: [0.0, 0.0, -9.81]     # m/s^2
  wall_pressure: consistent      # the pairs need the energy-consistent wall push (section 2)

air:
  temperature: 20.0              # degC, the drop's: no heat flows

model:
  tension_form: physical         # gamma and Young's angle, nothing calibrated
  physical_force: pairwise       # balanced pair cohesion, Young-Dupre adhesion (the default)
  surface_tension: 0.072         # N/m, water at 20 degC
  evaporation_temperature: 100.0 # degC, far above anything here: nothing evaporates

drops:
  - radius: 1.00001e-3           # m
    # the ramp's point (-8.3893, 6, 12.534) mm of the file lies at (-13.532, 6, 6.660) mm once
    # tilted; the centre sits R0 + dx/2 above it
    position: [-13.532e-3, 6.0e-3, 7.7433e-3]  # m
    temperature: 20.0            # degC

surfaces:
  - mesh: ../meshes/cad_part.stl # relative to this file's folder (scenes/)
    units: mm
    up_axis: z
    rotation_deg: [0.0, -30.0, 0.0]  # deg: the ramp (normal (0.5, 0, 0.866) in the file) level
    temperature: 20.0            # degC
    contact_angle_deg: 90.0      # Young's angle theta_e of the part
