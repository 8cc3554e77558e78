# A symmetric 6-6 hexapod SIZED for Table 1 by dynsim: a design, not a built machine.
# Written by `dynsim platform design hexapod vibration_table1 --seed 0 --popsize 5
# --maxiter 8 --polish 120` (the result does not depend on --workers): the design of
# the hexapod family that meets every line of robots/requirements/vibration_table1.yaml with
# the smallest peak actuator force found (9.17 kN, against 15.3 kN for the vibration
# simulator), built with the simulator's plate and actuators (platform body, leg bodies,
# friction, stiffness) as the template. Regenerate it with that command after a change to
# the search or the models.
name: hexapod_for_vibration_table1
description: symmetric 6-6 hexapod (base_radius_m = 1.24631, platform_radius_m = 0.593197, base_half_angle_deg
  = 4.27134, platform_half_angle_deg = 15.7544, home_height_m = 0.832826, stroke_m = 0.123265, cone_deg
  = 18.9305)
sources:
- 'dynsim platform design hexapod vibration_table1 --seed 0 --popsize 5 --maxiter 8 --polish 120 (dynsim 0.1.0): the search of dynsim.platforms.design
  over the hexapod family of dynsim.stewart.families'
- 'dynsim design family ''hexapod'': base_radius_m = 1.24631, platform_radius_m = 0.593197, base_half_angle_deg
  = 4.27134, platform_half_angle_deg = 15.7544, home_height_m = 0.832826, stroke_m = 0.123265, cone_deg
  = 18.9305'
assumptions:
- platform body, leg bodies, friction and leg stiffness are those of the template platform 'vibration_simulator',
  with the assumptions its file states about them
home_height_m: 0.8328261413672395
base_anchors_m:
- [1.2428502285833676, -0.0928252439295404, 0.0]
- [1.2428502285833676, 0.0928252439295404, 0.0]
- [-0.5410360949362144, 1.122752493017263, 0.0]
- [-0.7018141336471527, 1.0299272490877227, 0.0]
- [-0.7018141336471538, -1.029927249087722, 0.0]
- [-0.5410360949362146, -1.1227524930172628, 0.0]
platform_anchors_m:
- [0.4249394313170395, -0.4138945114495775, 0.0]
- [0.42493943131703993, 0.41389451144957706, 0.0]
- [0.1459734457437631, 0.5749555983150577, 0.0]
- [-0.570912877060803, 0.1610610868654806, 0.0]
- [-0.570912877060803, -0.16106108686548049, 0.0]
- [0.14597344574376267, -0.5749555983150578, 0.0]
stroke:
  min_length_m: [1.0873811130578643, 1.087381113057864, 1.087381113057864, 1.0873811130578641, 1.0873811130578637,
    1.0873811130578637]
  max_length_m: [1.3339102189179795, 1.333910218917979, 1.333910218917979, 1.3339102189179792, 1.3339102189179788,
    1.3339102189179788]
joint_limits:
  base_max_rad: 0.3304000181080707
  platform_max_rad: 0.3304000181080707
platform_body:
  mass_kg: 250.0
  com_m: [0.0, 0.0, 0.075]
  inertia_kg_m2:
    ixx: 30.47
    ixy: 0.0
    ixz: 0.0
    iyy: 30.47
    iyz: 0.0
    izz: 60.0
lower_leg:
  mass_kg: 40.0
  com_from_joint_m: 0.4
  inertia_transverse_kg_m2: 2.7
  inertia_axial_kg_m2: 0.072
upper_leg:
  mass_kg: 15.0
  com_from_joint_m: 0.45
  inertia_transverse_kg_m2: 1.0
  inertia_axial_kg_m2: 0.007
friction:
  viscous_N_s_m: 2000.0
  joint_viscous_N_m_s_rad: 5.0
leg_stiffness_N_m: [20000000.0, 20000000.0, 20000000.0, 20000000.0, 20000000.0, 20000000.0]
