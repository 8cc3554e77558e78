# Requirement sheet of the 6-DOF vibration simulator for human vibration experiments:
# Table 1 of seed paper 2, in the units of the key names (schema: docs/platform_spec.md).
# The same numbers are the `requirements:` block of robots/platforms/vibration_simulator.yaml.
name: vibration_table1
description: >-
  Table 1 of Woo, Kim, Kwak and Cheung: a six-axis vibration simulator that shakes a seated
  subject, 0.1-60 Hz, +-100 mm and +-15 deg per axis, 5 / 3.5 / 8 g and 131 / 125 / 73 rad/s^2.
sources:
  - "C.-K. Woo, S. H. Kim, Y. K. Kwak, W.-S. Cheung, A Study on the Development of 6DOF Vibration Simulator for Human Vibration Experiment (Korean), Table 1 (requirements and specifications)."
assumptions:
  - "Payload: a seated adult of 75 kg (dynsim.stewart.payload.seated_human, sources in that module); the paper's subject is not specified beyond 'human'."
  - "Motion range: each axis alone, the others at home (a vibration table's per-axis rating); Table 1 gives no simultaneous (combined) motion, so the sheet has no motion_box."
  - "Actuator dynamic force '20 / 40 kN' read as one actuator type with a 20 kN dynamic rating and a 40 kN peak rating; the checks use 20 kN."
  - "Actuator velocity 1000 mm/s r.m.s. (sqrt(2) x 1000 mm/s peak for a sinusoid) is also read as each translation axis's r.m.s. velocity requirement, as dynsim platform spec reads it; Table 1 gives no angular velocity."
  - "No first natural frequency is required by Table 1 (first_mode_min_Hz absent): the first mode is reported, not checked."
payload: human
platform_size_m: [1.2, 1.2]
frequency_range_Hz: [0.1, 60.0]
actuator_stroke_m: 0.135
actuator_neutral_length_m: [1.453, 1.473]
actuator_velocity_rms_m_s: 1.0
actuator_dynamic_force_N: [20000.0, 40000.0]
motion_range: {x_m: 0.1, y_m: 0.1, z_m: 0.1, roll_deg: 15, pitch_deg: 15, yaw_deg: 15}
g_m_s2: 9.8
acceleration_g: {x: 5.0, y: 3.5, z: 8.0}
angular_acceleration_rad_s2: {roll: 131.0, pitch: 125.0, yaw: 73.0}
