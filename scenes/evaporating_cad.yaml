# A 1 uL drop of water evaporating by vapour diffusion (model.evaporation_form: diffusion,
# docs/model.md 5b) on the CAD part, meshes/cad_part.stl (a binary STL in mm with z up, as
# exported: a 2 mm thick panel whose top is a 10 mm flat at z = 18 mm, then a fillet into a
# 30 degree slope; scripts/make-meshes.py). The drop sits on the level top flat, 5 mm from the
# edge of the fillet, held by the physical tension (gamma = 0.072 N/m, Young's angle 90 deg on
# the part, nothing calibrated; docs/model.md 3b), in still air at 25 degC and 50 % relative
# humidity. The vapour field is solved around the part as the mesh has it (the part is a
# closed solid: no vapour enters it). evaporation_time_scale 2e4 runs the mass exchange 2e4
# times faster than the flow, so that the drop's life, some 14 minutes of physical time (Hu &
# Larson 2002 for a cap of this volume and angle), takes about 0.05 s of flow. The drop settles
# into a cap within about 5 ms of flow (100 s of physical time, while it already evaporates).
# Measured (one run, --set threads=1, 2026-12-21 12:45 UTC, load about 9; 31689 steps, 76 s
# wall on the shared 2-core machine): cap fit angle 106 deg at 200 s, 92 deg at 600 s, 70 deg at
# 800 s; 25 of the 1021 particles are left at 1000 s and none at 1066 s (flow t = 0.0533 s), where
# stop_when_evaporated ends the run. Until the vapour grid made a thin patch's own cells liquid
# (docs/model.md 5b) the last 33 particles, a patch one or two thick, stopped evaporating and the
# run went on to time.end. All keys: docs/scene-format.md.
name: evaporating-cad
threads: 0                       # 0 = all hardware threads

time:
  end: 0.06                      # s of flow: 1200 s of physical time, past the drop's life
  output_interval: 0.005         # s

# The part spans x -30 .. 18.2 mm, y -15 .. 15 mm, z -0.14 .. 18 mm; the box holds its top
# flat and the upper fillet with the drop, a particle leaving it is removed.
domain:
  min: [-0.032, -0.01, 0.012]    # m
  max: [-0.01, 0.01, 0.024]      # m

fluid:
  particle_spacing: 1.0e-4       # m: R0/6.2 for the 0.62 mm sphere, about 1000 particles
  gravity: [0.0, 0.0, -9.81]     # m/s^2; Bond number rho g R0^2 / gamma = 0.05
  wall_pressure: consistent      # the pairs need the energy-consistent wall push (3b)

air:
  temperature: 25.0              # degC
  relative_humidity: 0.5         # the far air holds half the saturated vapour

model:
  tension_form: physical         # gamma and Young's angle, nothing calibrated
  physical_force: pairwise       # balanced pair cohesion, Young-Dupre adhesion (the default)
  surface_tension: 0.072         # N/m, water
  evaporation_temperature: 100.0 # degC: the paper's threshold is not used here
  evaporation_form: diffusion    # vapour diffusing into the air (docs/model.md 5b)
  heat_form: paper               # the paper's heat: part, air and drop at 25 degC, no heat flows
  evaporation_time_scale: 2.0e4  # S: 1 s of flow stands for 2e4 s (quasi-static: docs/model.md 5b)

drops:
  - shape: sphere
    position: [-0.025, 0.0, 0.01867]  # m: on the top flat (z = 18 mm), R0 + dx/2 above it
    radius: 0.62036e-3           # m: 1.0 uL
    temperature: 25.0            # degC

surfaces:
  - mesh: ../meshes/cad_part.stl # relative to this file's folder (scenes/)
    units: mm                    # the file is in millimetres
    up_axis: z                   # and z up, as exported
    temperature: 25.0            # degC
    contact_angle_deg: 90.0      # Young's angle theta_e of the part

stop_when_evaporated: true       # end once no particle is left (at 1066 s of physical time)
