# A classic symmetric 6-6 Gough-Stewart platform (semi-regular hexagons, crossed legs).
#
# Geometry of the MathWorks SimMechanics "Stewart platform" control case study,
# mech_stewart_control_setup.m (Copyright 2002-2003 The MathWorks, Inc.): base joints on
# a 3.0 m radius at 120 k -+ 2.5 deg, platform joints on a 1.0 m radius at
# 120 k + 60 -+ 10 deg, platform 2.0 m above the base at home; platform joint 6 (of the
# 60 deg-offset set) connects to base joint 1, so each base pair spreads to two
# neighbouring platform pairs. The coordinates below are computed from those numbers.
name: symmetric_hexapod
description: >-
  Symmetric 6-6 Gough-Stewart platform: base radius 3.0 m, platform radius 1.0 m, joint
  pairs 5 deg apart on the base and 20 deg apart on the platform, home height 2.0 m.
sources:
  - "The MathWorks, SimMechanics demo 'Stewart platform controls case study', file toolbox/physmod/mech/mechdemos/mech_stewart_control_setup.m (2002-2003): radius_b = 3.0 m, radius_t = 1.0 m, alpha_b = 2.5 deg, alpha_t = 10 deg, height = 2.0 m."
  - "Same file, 'Inertias and masses': steel, density = 76e3/9.81 kg/m^3; top plate a solid cylinder 0.05 m thick of radius radius_t; lower leg a tube of length 0.75 L, outer radius 0.05 m, inner 0.03 m, centred 3/8 L from the base joint; upper leg a rod of length 0.75 L, radius 0.03 m, centred 3/8 L from the top joint (L = 3.1538 m, the home leg length); masses and inertias by the demo's inertiaCylinder.m (m = pi (ro^2 - ri^2) l rho, I_transverse = m (3 (ro^2 + ri^2) + l^2) / 12, I_axial = m (ro^2 + ri^2) / 2). Leg controller gains Kp = 4e6, Ki = 1e6, Kd = 1e4."
assumptions:
  - "No stroke or joint limits are published with this geometry: none are checked by the platform itself (dynsim platform compare holds it with the sheet's actuators, see docs/platform_spec.md)."
  - "Top plate centre of mass at the platform frame origin (the centre of the joint circle); the demo does not say where the plate's body frame sits relative to the joints."
  - "Leg stiffness: the demo's legs are rigid bodies driven by a PID force law; its proportional gain Kp = 4e6 N/m is taken as each leg's axial stiffness (the servo stiffness above the integral corner Ki/Kp = 0.25 rad/s). No friction is modelled in the demo."
home_height_m: 2.0
base_anchors_m:
  - [2.997144664745574, -0.130858162096008, 0.0]
  - [2.997144664745574, 0.130858162096008, 0.0]
  - [-1.385245839705101, 2.661032499534666, 0.0]
  - [-1.611898825040471, 2.530174337438658, 0.0]
  - [-1.611898825040473, -2.530174337438656, 0.0]
  - [-1.385245839705103, -2.661032499534664, 0.0]
platform_anchors_m:                      # in the platform frame
  - [0.642787609686539, -0.766044443118979, 0.0]
  - [0.64278760968654, 0.766044443118978, 0.0]
  - [0.342020143325669, 0.939692620785908, 0.0]
  - [-0.984807753012208, 0.173648177666931, 0.0]
  - [-0.984807753012208, -0.17364817766693, 0.0]
  - [0.342020143325668, -0.939692620785908, 0.0]
platform_body:                            # demo: solid steel disc, r = 1.0 m, t = 0.05 m
  mass_kg: 1216.926817904303
  com_m: [0.0, 0.0, 0.0]                  # ASSUMED: at the joint circle's centre
  inertia_kg_m2: {ixx: 304.4852308964725, ixy: 0.0, ixz: 0.0, iyy: 304.4852308964725, iyz: 0.0, izz: 608.4634089521516}
lower_leg:                                # demo: steel tube 0.75 L, r 0.05 / 0.03 m
  mass_kg: 92.11067113599906
  com_from_joint_m: 1.1826752564944814    # 3/8 L from the base joint
  inertia_transverse_kg_m2: 43.02399678698104
  inertia_axial_kg_m2: 0.1565881409311984
upper_leg:                                # demo: steel rod 0.75 L, r 0.03 m
  mass_kg: 51.81225251399945
  com_from_joint_m: 1.1826752564944814    # 3/8 L from the platform joint
  inertia_transverse_kg_m2: 24.168615534855576
  inertia_axial_kg_m2: 0.02331551363129975
leg_stiffness_N_m: 4.0e+6                 # ASSUMED: the demo's leg controller gain Kp
