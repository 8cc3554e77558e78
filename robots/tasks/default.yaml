name: palletising
description: >-
  Palletising cycle for a mid-size six-axis arm (UR5 / UR10 / PUMA 560 class).
  The arm takes a 2 kg carton (200 x 150 x 100 mm) from the end stop of a gravity-feed
  tray, whose surface is inclined 15 deg so that parts slide towards the robot, and sets
  it down on a pallet at the level of the robot base, turned 90 deg. The tool approaches
  the tray along its normal (15 deg off vertical) and the pallet vertically; the place
  point lies 0.74 m from the base axis, beyond the reach of small arms (SO-100, Unitree
  Z1, UR3). Straight lines throughout (Paul's drive transform); the transfer segment
  combines a 1 m move with the tilt-and-turn of the tool. The payload is applied for the
  whole cycle (conservative). Waypoints are flange poses in the cell frame, whose origin
  is on the work-table top; table-top arms are mounted at the origin. The PUMA 560 stands
  on its own pedestal on the floor (its DH base frame is the floor plate), placed 0.40 m
  below the table top. Cell layout (ASSUMED, no drawing of a real cell): the floor 0.40 m
  below the table top; a 0.80 x 0.70 m table under the table-top arms; the tray a 0.60 m long
  chute whose surface lies 5 mm under the carton at the pick (its end stop, which the carton
  leaves along the tray normal, not modelled); the pallet load, 0.80 x 0.60 m, standing on
  the floor with its top 5 mm under the carton at the place point (the carton, 200 x 150 x
  100 mm, hangs 10 to 110 mm below the flange).
waypoints:
  - {position_m: [0.561, -0.300, 0.245], rpy_deg: [180, -15, 0]}              # above the tray stop
  - {position_m: [0.600, -0.300, 0.100], rpy_deg: [180, -15, 0], dwell_s: 0.3}  # pick: close gripper
  - {position_m: [0.561, -0.300, 0.245], rpy_deg: [180, -15, 0]}              # lift along the normal
  - {position_m: [0.300, 0.680, 0.150], rpy_deg: [180, 0, 90]}                # above the pallet
  - {position_m: [0.300, 0.680, 0.000], rpy_deg: [180, 0, 90], dwell_s: 0.3}    # place: open gripper
  - {position_m: [0.300, 0.680, 0.150], rpy_deg: [180, 0, 90]}                # retreat
  - {position_m: [0.561, -0.300, 0.245], rpy_deg: [180, -15, 0]}              # back above the tray
speed_m_s: 0.8
accel_m_s2: 3.0
angular_speed_deg_s: 120
angular_accel_deg_s2: 480
profile: trapezoidal
dwell_s: 0.0
payload_kg: 2.0
payload_com_m: [0.0, 0.0, 0.06]      # carton centre 60 mm out along the tool's approach axis
payload_inertia_kg_m2: {ixx: 0.0054167, ixy: 0.0, ixz: 0.0, iyy: 0.0083333, iyz: 0.0, izz: 0.0104167}
sample_period_s: 0.005
base: {position_m: [0, 0, 0], rpy_deg: [0, 0, 0]}
bases:
  puma560: {position_m: [0, 0, -0.40], rpy_deg: [0, 0, 0]}   # floor-mounted pedestal
# Where a base may go (offsets from each robot's base above; the PUMA's pedestal moves on
# the floor as the table-top arms move on the table). Assumed, not from a drawing: the
# description gives no table size; a 0.30 m x 0.30 m mounting area around the nominal
# base keeps every arm on the table top and clear of the tray (x >= 0.56 m) and the
# pallet (y >= 0.60 m). The base is not turned (no yaw_deg): that keeps `dynsim compare`
# quick; a task may add yaw_deg: [low, high].
placement:
  x_m: [-0.15, 0.15]
  y_m: [-0.15, 0.15]
cycles: 1
obstacles:
  - {name: floor, plane_z_m: -0.40}
  - {name: table, box_m: [0.80, 0.70, 0.40], position_m: [0.0, -0.05, -0.20]}
  # tray: x along its slope (15 deg up, away from the robot), top face 5 mm under the carton
  - {name: tray, box_m: [0.60, 0.30, 0.03], position_m: [0.8268, -0.300, 0.0262], rpy_deg: [0, -15, 0]}
  - {name: pallet, box_m: [0.80, 0.60, 0.285], position_m: [0.300, 0.680, -0.2575]}
