name: calibrate-level
threads: 1
time: { end: 1.2, output_interval: 0.04 }
domain: { min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.02] }
fluid: { particle_spacing: 2.5e-4 }
model: { remove_net_tension: true, tension_threshold_ramp: 15, evaporation_temperature: 100 }
air: { temperature: 20 }
drops: [ { radius: 1.0e-3, position: [0, 0, 1.125e-3], temperature: 20 } ]
surfaces: [ { slope_deg: 0, length: 0.03, width: 0.03, temperature: 20 } ]
