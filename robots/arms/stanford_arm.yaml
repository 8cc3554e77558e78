# Stanford arm (Scheinman), standard DH, joint 3 prismatic (sliding).
name: stanford_arm
description: >
  The Stanford arm: two revolute shoulder joints, a sliding (prismatic) boom and a
  spherical wrist. Here to exercise a prismatic joint in both dynamics paths.
  WARNING: its inertial data is of doubtful realism — several centres of mass lie metres
  from the link (e.g. link 3 at z = -6.447 m), as tabulated; do not use it to size drives.
warnings:
  - "inertial data of doubtful realism (several centres of mass lie metres from their link, e.g. link 3 at z = -6.447 m, as tabulated by Paul 1981): torques and cycle times are not fit for sizing drives"
sources:
  - "Kinematics: Stanford AIM-177 (R. P. Paul, 'Modelling, trajectory calculation and servoing of a computer controlled arm', 1972), Fig. 2.3, as in Corke's Robotics Toolbox model Stanford."
  - "Dynamics (masses, centres of mass, inertias, reflected armature inertia with gear ratio 1): R. P. Paul, 'Robot Manipulators: Mathematics, Programming and Control', MIT Press 1981, Tables 6.5-6.6, as in Corke's Robotics Toolbox model Stanford."
  - "Joint range: Corke's Robotics Toolbox model Stanford (after Dobrotin & Scheinman, IJCAI 1973): revolute ±170°, wrist bend ±90°, boom 12 to 50 inches."
  - "Joint speeds [3, 1.5 rad/s; 1.0 m/s; 6, 6, 6 rad/s] (unloaded) and rated payload 2.2 kg (the load the loaded speeds are quoted for): V. D. Scheinman, 'Specifications for the Stanford Arm', Stanford AI Lab file SPECS.S[1,VDS], 1974-05-14 (saildart.org), max speed each joint; the same sheet gives a maximum lift of 4.5 kg within a 50 cm hemisphere near the base."
assumptions:
  - "effort limits: ASSUMED (no source at hand; the spec sheet's torque table was not available): 50 N·m on the shoulder, 300 N on the boom, 10 N·m on the wrist."
  - "joint range: the 1974 spec sheet gives total travels of 300°, 200°, 75 cm, 330°, 220° and 330°, without their zero; the ranges above (same model and era as the DH and inertial data) are kept, and differ from it."
  - "collision_radius_m: ASSUMED (rough estimates of the arm's size, not measured): 0.08 m column, 0.04 m boom, 0.04/0.035/0.03 m wrist; 0 on j2, whose shoulder offset d2 runs along the joint-2 axis right up to the boom's axis, where a capsule would cut through the boom that slides past it (the real bracket ends at the boom's sleeve)."
  - "link 5 Izz: ASSUMED 0.0026 kg·m² instead of the tabulated 0, the smallest value for which Ixx = 0.003 and Iyy = 0.0004 satisfy the triangle inequality."
rated_payload_kg: 2.2   # Scheinman 1974: speeds quoted 'loaded with 2.2 kg against gravity'
convention: standard
joints:
  - name: j1
    type: revolute
    a_m: 0.0
    alpha_deg: -90
    d_m: 0.412
    limits: {lower_deg: -170, upper_deg: 170, velocity_rad_s: 3.0, effort_N_m: 50}
    link:
      collision_radius_m: 0.08
      mass_kg: 9.29
      com_m: [0.0, 0.0175, -0.1105]
      inertia_kg_m2: {ixx: 0.276, ixy: 0.0, ixz: 0.0, iyy: 0.255, iyz: 0.0, izz: 0.071}
    motor: {gear_ratio: 1.0, rotor_inertia_kg_m2: 0.953}
  - name: j2
    type: revolute
    a_m: 0.0
    alpha_deg: 90
    d_m: 0.154
    limits: {lower_deg: -170, upper_deg: 170, velocity_rad_s: 1.5, effort_N_m: 50}
    link:
      collision_radius_m: 0.0
      mass_kg: 5.01
      com_m: [0.0, -1.054, 0.0]
      inertia_kg_m2: {ixx: 0.108, ixy: 0.0, ixz: 0.0, iyy: 0.018, iyz: 0.0, izz: 0.100}
    motor: {gear_ratio: 1.0, rotor_inertia_kg_m2: 2.193}
  - name: boom
    type: prismatic
    a_m: 0.0203
    alpha_deg: 0
    theta_deg: -90
    d_m: 0.0
    limits: {lower_m: 0.3048, upper_m: 1.27, velocity_m_s: 1.0, effort_N: 300}
    link:
      collision_radius_m: 0.04
      mass_kg: 4.25
      com_m: [0.0, 0.0, -6.447]
      inertia_kg_m2: {ixx: 2.51, ixy: 0.0, ixz: 0.0, iyy: 2.51, iyz: 0.0, izz: 0.006}
    motor: {gear_ratio: 1.0, rotor_inertia_kg_m2: 0.782, note: "reflected armature mass [kg] at gear ratio 1"}
  - name: j4
    type: revolute
    a_m: 0.0
    alpha_deg: -90
    d_m: 0.0
    limits: {lower_deg: -170, upper_deg: 170, velocity_rad_s: 6.0, effort_N_m: 10}
    link:
      collision_radius_m: 0.04
      mass_kg: 1.08
      com_m: [0.0, 0.092, -0.054]
      inertia_kg_m2: {ixx: 0.002, ixy: 0.0, ixz: 0.0, iyy: 0.001, iyz: 0.0, izz: 0.001}
    motor: {gear_ratio: 1.0, rotor_inertia_kg_m2: 0.106}
  - name: j5
    type: revolute
    a_m: 0.0
    alpha_deg: 90
    d_m: 0.0
    limits: {lower_deg: -90, upper_deg: 90, velocity_rad_s: 6.0, effort_N_m: 10}
    link:
      collision_radius_m: 0.035
      mass_kg: 0.63
      com_m: [0.0, 0.566, 0.003]
      inertia_kg_m2: {ixx: 0.003, ixy: 0.0, ixz: 0.0, iyy: 0.0004, iyz: 0.0, izz: 0.0026}
    motor: {gear_ratio: 1.0, rotor_inertia_kg_m2: 0.097}
  - name: j6
    type: revolute
    a_m: 0.0
    alpha_deg: 0
    d_m: 0.0
    limits: {lower_deg: -170, upper_deg: 170, velocity_rad_s: 6.0, effort_N_m: 10}
    link:
      collision_radius_m: 0.03
      mass_kg: 0.51
      com_m: [0.0, 0.0, 1.554]
      inertia_kg_m2: {ixx: 0.013, ixy: 0.0, ixz: 0.0, iyy: 0.013, iyz: 0.0, izz: 0.0003}
    motor: {gear_ratio: 1.0, rotor_inertia_kg_m2: 0.020}
