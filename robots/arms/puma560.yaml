# Unimation PUMA 560, standard Denavit–Hartenberg (Paul's frames, as in the seed paper).
name: puma560
description: >
  Unimation PUMA 560, six revolute joints with a spherical wrist, standard DH with the
  pedestal (mounting surface to shoulder axis d1 = 0.6718 m). Rigid-body and motor
  parameters are the consensus set used by Corke's Robotics Toolbox.
sources:
  - "DH, masses, centres of mass, inertias, motor data: P. Corke and B. Armstrong-Hélouvry, 'A search for consensus among model parameters reported for the PUMA 560 robot', Proc. IEEE ICRA 1994, pp. 1608-1613 (after B. Armstrong, O. Khatib, J. Burdick, 'The explicit dynamic model and inertial parameters of the PUMA 560 arm', IEEE ICRA 1986), as tabulated in P. Corke, Robotics Toolbox, model Puma560."
  - "Joint angle limits: L.-C. T. Wang and C. C. Chen, 'A combined optimization method for solving the inverse kinematics problem of mechanical manipulators', IEEE Trans. Robotics and Automation 7(4), 1991, pp. 489-499."
  - "Joint torque limits [56, 97, 52, 10, 10, 10] N·m: P. I. Corke, 'Visual Control of Robot Manipulators', PhD thesis / book 1996, Table 2.17."
assumptions:
  - "velocity limits: ASSUMED. No primary source at hand; the figures [82, 74, 122, 228, 241, 228] deg/s are the maximum joint speeds commonly quoted for the PUMA 560 (Unimation data as reproduced in the literature), not verified against the manufacturer's manual."
  - "link 1 Ixx and Izz: ASSUMED 0.175 kg·m² each. The published set gives only Iyy = 0.35 kg·m² (the inertia about the waist axis, with m1 = 0); Ixx = Izz = 0 violates the triangle inequality. Link 1 only ever rotates about its y axis, so Ixx and Izz do not enter any joint torque; 0.175 is the smallest value that makes the tensor physical."
  - "collision_radius_m: ASSUMED (no dimensioned drawing at hand): capsule radii 0.10 (pedestal and shoulder housing), 0.08 (upper arm), 0.06 (elbow offset), 0.05 (forearm), 0.045 and 0.03 m (wrist), rough estimates of the arm's size, not measured; they only set the collision geometry drawn by dh_arm.urdf.xacro, no kinematic or dynamic number."
  - "link 3 Izz: ASSUMED 0.0200 kg·m² instead of the published 0.0125 kg·m², the smallest value for which the published Ixx = 0.066 and Iyy = 0.086 satisfy the triangle inequality (Iyy <= Ixx + Izz). This changes joint torques slightly against Corke's model."
rated_payload_kg: 2.5   # Unimation PUMA 560 rated payload 2.5 kg (commonly quoted; see Corke 1996)
convention: standard
joints:
  - name: waist
    type: revolute
    a_m: 0.0
    alpha_deg: 90
    d_m: 0.6718
    limits: {lower_deg: -160, upper_deg: 160, velocity_deg_s: 82, effort_N_m: 56}
    link:
      collision_radius_m: 0.1
      mass_kg: 0.0
      com_m: [0.0, 0.0, 0.0]
      inertia_kg_m2: {ixx: 0.175, ixy: 0.0, ixz: 0.0, iyy: 0.35, iyz: 0.0, izz: 0.175}
    motor: {gear_ratio: -62.6111, rotor_inertia_kg_m2: 200.0e-6, viscous_N_m_s_rad: 1.48e-3, coulomb_N_m: [0.395, -0.435]}
  - name: shoulder
    type: revolute
    a_m: 0.4318
    alpha_deg: 0
    d_m: 0.0
    limits: {lower_deg: -45, upper_deg: 225, velocity_deg_s: 74, effort_N_m: 97}
    link:
      collision_radius_m: 0.08
      mass_kg: 17.4
      com_m: [-0.3638, 0.006, 0.2275]
      inertia_kg_m2: {ixx: 0.13, ixy: 0.0, ixz: 0.0, iyy: 0.524, iyz: 0.0, izz: 0.539}
    motor: {gear_ratio: 107.815, rotor_inertia_kg_m2: 200.0e-6, viscous_N_m_s_rad: 0.817e-3, coulomb_N_m: [0.126, -0.071]}
  - name: elbow
    type: revolute
    a_m: 0.0203
    alpha_deg: -90
    d_m: 0.15005
    limits: {lower_deg: -225, upper_deg: 45, velocity_deg_s: 122, effort_N_m: 52}
    link:
      collision_radius_m: 0.06
      mass_kg: 4.8
      com_m: [-0.0203, -0.0141, 0.070]
      inertia_kg_m2: {ixx: 0.066, ixy: 0.0, ixz: 0.0, iyy: 0.086, iyz: 0.0, izz: 0.0200}
    motor: {gear_ratio: -53.7063, rotor_inertia_kg_m2: 200.0e-6, viscous_N_m_s_rad: 1.38e-3, coulomb_N_m: [0.132, -0.105]}
  - name: wrist_roll
    type: revolute
    a_m: 0.0
    alpha_deg: 90
    d_m: 0.4318
    limits: {lower_deg: -110, upper_deg: 170, velocity_deg_s: 228, effort_N_m: 10}
    link:
      collision_radius_m: 0.05
      mass_kg: 0.82
      com_m: [0.0, 0.019, 0.0]
      inertia_kg_m2: {ixx: 1.8e-3, ixy: 0.0, ixz: 0.0, iyy: 1.3e-3, iyz: 0.0, izz: 1.8e-3}
    motor: {gear_ratio: 76.0364, rotor_inertia_kg_m2: 33.0e-6, viscous_N_m_s_rad: 71.2e-6, coulomb_N_m: [11.2e-3, -16.9e-3]}
  - name: wrist_bend
    type: revolute
    a_m: 0.0
    alpha_deg: -90
    d_m: 0.0
    limits: {lower_deg: -100, upper_deg: 100, velocity_deg_s: 241, effort_N_m: 10}
    link:
      collision_radius_m: 0.045
      mass_kg: 0.34
      com_m: [0.0, 0.0, 0.0]
      inertia_kg_m2: {ixx: 0.3e-3, ixy: 0.0, ixz: 0.0, iyy: 0.4e-3, iyz: 0.0, izz: 0.3e-3}
    motor: {gear_ratio: 71.923, rotor_inertia_kg_m2: 33.0e-6, viscous_N_m_s_rad: 82.6e-6, coulomb_N_m: [9.26e-3, -14.5e-3]}
  - name: flange_roll
    type: revolute
    a_m: 0.0
    alpha_deg: 0
    d_m: 0.0
    limits: {lower_deg: -266, upper_deg: 266, velocity_deg_s: 228, effort_N_m: 10}
    link:
      collision_radius_m: 0.03
      mass_kg: 0.09
      com_m: [0.0, 0.0, 0.032]
      inertia_kg_m2: {ixx: 0.15e-3, ixy: 0.0, ixz: 0.0, iyy: 0.15e-3, iyz: 0.0, izz: 0.04e-3}
    motor: {gear_ratio: 76.686, rotor_inertia_kg_m2: 33.0e-6, viscous_N_m_s_rad: 36.7e-6, coulomb_N_m: [3.96e-3, -10.5e-3]}
