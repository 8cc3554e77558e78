# 6-DOF vibration simulator for human vibration experiments (seed paper 2).
#
# Reconstruction. The paper gives the dimensions a1..a9 (Table 2) but the figure that
# places them (Fig. 2) is lost in the scan, so the layout below is ASSUMED; every
# assumption is listed under `assumptions`. It reproduces Table 1's neutral actuator
# lengths exactly: 1663 - 210 = 1453 mm (vertical), 2193 - 720 = 1473 mm (longitudinal),
# 2123 - 670 = 1453 mm (lateral).
#
# Frames: base frame {A} on the floor, z up; platform frame {B} at the platform's joint
# plane, a8 = 1663 mm above {A} at home. Legs 0-2 vertical, 3-4 along x, 5 along y.
name: vibration_simulator
description: >-
  Orthogonal six-actuator vibration simulator (Woo, Kim, Kwak, Cheung): three vertical
  actuators from the floor, two longitudinal and one lateral actuator from side frames,
  universal joints at both actuator ends; layout reconstructed from Table 2.
sources:
  - "C.-K. Woo, S. H. Kim, Y. K. Kwak, W.-S. Cheung, A Study on the Development of 6DOF Vibration Simulator for Human Vibration Experiment (Korean), Table 1 (requirements) and Table 2 (dimensions)."
assumptions:
  - "The x-actuator platform joints (a5 = 720 mm from the centre) and the y-actuator joint (a6 = 670 mm) lie outside the 1200 x 1200 mm plate (half-width 600 mm): they are taken to sit on brackets; the brackets' mass is not modelled (the platform body is the plate alone)."
  - "Joint types: universal joints at the actuator bases and, at the platform, joints that let the rod turn about its axis (U-P-S kinematics); a U-P-U leg would need the rod free to spin or the mechanism is over-constrained. The seed's 'universal joints at both ends' is read this way."
  - "Orthogonal layout: legs 0-2 vertical (base joints on the floor), legs 3-4 horizontal along x from a side frame, leg 5 horizontal along y from a side frame; all legs are straight (vertical or horizontal) at home."
  - "a8 = 1663 mm is the height of {B} over {A} at home (stated in the paper: O_A O_B = [x, y, z + 1663]ᵀ)."
  - "All six platform joints lie in the plane z = 0 of {B}; a4 = 210 mm is the height of the vertical actuators' base joints (pedestals) above the floor, so the vertical neutral length is a8 - a4 = 1453 mm."
  - "a7 = 2193 mm and a9 = 2123 mm are the distances from the platform centre to the x and y side frames' joints; a5 = 720 mm and a6 = 670 mm the distances of the platform joints of the x and y actuators from the centre: neutral lengths a7 - a5 = 1473 mm and a9 - a6 = 1453 mm."
  - "a2 = 300 mm is the half spacing (in y) of the two x actuators, which gives the yaw authority; the y actuator acts through the centre (x = 0)."
  - "a3 = 500 mm is the radius of the circle of the vertical actuators' joints, placed as an equilateral triangle at 0, 120 and 240 deg around z, centred under the platform centre."
  - "a1 = 600 mm is read as the half width of the 1200 mm x 1200 mm platform (Table 1), not a joint position. The alternative reading that uses a1 for a vertical joint (triangle (600, 0), (-300, +-500) mm, centroid at the centre) needs 155 mm of stroke for +-15 deg pitch, beyond the +-135 mm stroke of Table 1, so it is rejected."
  - "Stroke: +-135 mm about the neutral (home) length for every actuator (Table 1)."
  - "Joint limits: +-30 deg cone at every universal joint (not given in the paper; a typical value for industrial universal joints)."
  - "Actuator ratings: Table 1 gives 'dynamic force 20/40 kN' without saying which actuator is which; dynsim reads it as one actuator type with a 20 kN dynamic (continuous sinusoidal) rating and a 40 kN peak/static rating. The envelope and the spec check use 20 kN (requirements.actuator_dynamic_force_N[0]); 40 kN is kept for reference only."
  - "Actuator velocity: Table 1's 1000 mm/s is an r.m.s. rating; for sinusoidal motion the peak leg speed allowed is sqrt(2) x 1000 = 1414 mm/s."
  - "Leg stiffness (not in the paper): 2.0e7 N/m per actuator, the oil column of a symmetric double-acting servo-hydraulic actuator at mid-stroke, k = 4 beta A / S: effective bulk modulus beta = 1.0 GPa (mineral oil 1.4-1.6 GPa, lowered for hoses and entrained air), piston area A = 1.43e-3 m^2 (the 20 kN dynamic rating at two thirds of a 21 MPa supply), total stroke S = 0.27 m (+-135 mm, Table 1): k = 2.1e7 N/m, rounded down for the valve manifold's dead volume. Rod, joints and frame are stiffer and taken as rigid."
  - "Mass properties and friction are NOT in the paper: platform 250 kg (a 1.2 x 1.2 x 0.15 m welded plate, uniform), lower leg body (hydraulic cylinder) 40 kg, upper leg body (piston and rod) 15 kg, friction values typical of servo-hydraulic actuators; all marked assumed."
dimensions_mm: {a1: 600, a2: 300, a3: 500, a4: 210, a5: 720, a6: 670, a7: 2193, a8: 1663, a9: 2123}
home_height_m: 1.663                      # a8
base_anchors_m:
  - [0.5, 0.0, 0.21]                      # leg 0, vertical: a3 at 0 deg, pedestal a4
  - [-0.25, 0.4330127018922193, 0.21]     # leg 1, vertical: a3 at 120 deg
  - [-0.25, -0.4330127018922193, 0.21]    # leg 2, vertical: a3 at 240 deg
  - [2.193, 0.3, 1.663]                   # leg 3, along x: a7, +a2
  - [2.193, -0.3, 1.663]                  # leg 4, along x: a7, -a2
  - [0.0, 2.123, 1.663]                   # leg 5, along y: a9
platform_anchors_m:                       # in {B}
  - [0.5, 0.0, 0.0]
  - [-0.25, 0.4330127018922193, 0.0]
  - [-0.25, -0.4330127018922193, 0.0]
  - [0.72, 0.3, 0.0]                      # a5, +a2
  - [0.72, -0.3, 0.0]                     # a5, -a2
  - [0.0, 0.67, 0.0]                      # a6
stroke:
  stroke_m: 0.135                         # Table 1: +-135 mm about the neutral length
joint_limits:
  base_max_deg: 30
  platform_max_deg: 30
  assumed: true
platform_body:
  assumed: true
  mass_kg: 250.0
  com_m: [0.0, 0.0, 0.075]
  inertia_kg_m2: {ixx: 30.47, ixy: 0.0, ixz: 0.0, iyy: 30.47, iyz: 0.0, izz: 60.0}
lower_leg:
  assumed: true
  mass_kg: 40.0
  com_from_joint_m: 0.40
  inertia_transverse_kg_m2: 2.7
  inertia_axial_kg_m2: 0.072
upper_leg:
  assumed: true
  mass_kg: 15.0
  com_from_joint_m: 0.45
  inertia_transverse_kg_m2: 1.0
  inertia_axial_kg_m2: 0.007
friction:
  assumed: true
  viscous_N_s_m: 2000.0
  joint_viscous_N_m_s_rad: 5.0
leg_stiffness_N_m: 2.0e+7                 # ASSUMED, see assumptions (oil column)
requirements:                             # Table 1 (also robots/requirements/vibration_table1.yaml)
  platform_size_m: [1.2, 1.2]
  frequency_range_Hz: [0.1, 60.0]
  actuator_stroke_m: 0.135
  actuator_neutral_length_m: [1.453, 1.473]
  actuator_velocity_rms_m_s: 1.0
  actuator_dynamic_force_N: [20000.0, 40000.0]  # ASSUMED: [dynamic rating, peak rating]
  motion_range: {x_m: 0.1, y_m: 0.1, z_m: 0.1, roll_deg: 15, pitch_deg: 15, yaw_deg: 15}
  g_m_s2: 9.8
  acceleration_g: {x: 5.0, y: 3.5, z: 8.0}
  angular_acceleration_rad_s2: {roll: 131.0, pitch: 125.0, yaw: 73.0}
