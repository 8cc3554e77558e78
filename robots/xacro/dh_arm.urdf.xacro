<?xml version="1.0"?>
<!--
  The one macro that turns any dynsim arm spec (robots/arms/*.yaml) into URDF.
  Usage: xacro dh_arm.urdf.xacro spec:=path/to/arm.yaml name:=NAME  (or: dynsim compile arm.yaml -o arm.urdf)

  Frames: base_link is the mounting frame; link0 is DH frame 0 (base_link * base); link<i> is
  DH frame i, carrying the inertial of link i; flange is link<n> * tool.
  Standard DH, A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha): the joint moves about/along z of
  link<i-1> (child link<i>_motion, massless), then a fixed joint places link<i>.
  Modified DH, A_i = Rx(alpha) Tx(a) Rz(theta) Tz(d): a fixed joint places link<i>_pre, then
  the joint, with origin Tz(d) Rz(theta), moves link<i>.
  The spec is validated by dynsim before this runs; this file only converts units.

  Collision geometry (and the same shapes as visuals): a capsule along every non-zero DH
  segment, of the radius `link.collision_radius_m` of the row the segment comes from
  (default 0.05 m, the property default_radius; 0 draws nothing for that row). URDF 1.0 has no capsule, so a
  capsule is written as a cylinder with a sphere of its radius at each end; dynsim's
  collision model fuses the three back into one capsule.
    standard DH, row i:  a_i along x_i on link<i> (a sphere at its origin if a_i = 0);
                         d_i along z_(i-1) on link<i-1> (on the joint axis, so it turns with
                         neither joint; row 1's d is the pedestal, fixed to the base).
    modified DH, row i:  a_(i-1) along x_(i-1) on link<i-1>; d_i along z_i on link<i> (a
                         sphere at its origin if d_i = 0).
    a prismatic row:     a boom of length (upper - lower) along the joint axis, ending at
                         link<i>'s origin, on link<i> (it slides with the joint).
    the tool:            flange offset drawn on link<n> with the last row's radius.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="$(arg name)">
  <xacro:arg name="spec" default=""/>
  <xacro:arg name="name" default="dh_arm"/>  <!-- the robot name: pass name:=<spec name> -->
  <xacro:property name="arm" lazy_eval="false" value="${xacro.load_yaml('$(arg spec)')}"/>
  <xacro:property name="joints" lazy_eval="false" value="${arm['joints']}"/>
  <xacro:property name="deg" lazy_eval="false" value="${pi / 180.0}"/>
  <!-- capsule radius of a row without link.collision_radius_m [m] -->
  <xacro:property name="default_radius" lazy_eval="false" value="0.05"/>
  <xacro:property name="standard" lazy_eval="false" value="${arm['convention'] == 'standard'}"/>

  <!-- an angle given as <stem>_deg or <stem>_rad (default 0) -->
  <xacro:macro name="angle_of" params="data stem">
    <xacro:property name="value" lazy_eval="false" scope="parent"
      value="${data[stem + '_deg'] * deg if (stem + '_deg') in data else data.get(stem + '_rad', 0.0)}"/>
  </xacro:macro>

  <!-- origin element of a {position_m, rpy_deg|rpy_rad} placement (identity if absent) -->
  <xacro:macro name="placement_origin" params="place">
    <xacro:property name="xyz" lazy_eval="false" value="${place.get('position_m', [0.0, 0.0, 0.0]) if place else [0.0, 0.0, 0.0]}"/>
    <xacro:property name="rpy" lazy_eval="false" value="${[v * deg for v in place['rpy_deg']] if place and 'rpy_deg' in place else (place.get('rpy_rad', [0.0, 0.0, 0.0]) if place else [0.0, 0.0, 0.0])}"/>
    <origin xyz="${xyz[0]} ${xyz[1]} ${xyz[2]}" rpy="${rpy[0]} ${rpy[1]} ${rpy[2]}"/>
  </xacro:macro>

  <!-- the capsule radius of row k (0-based) -->
  <xacro:macro name="radius_of" params="k">
    <xacro:property name="r" lazy_eval="false" scope="parent"
      value="${joints[k]['link'].get('collision_radius_m', default_radius)}"/>
  </xacro:macro>

  <xacro:macro name="shape_pair" params="xyz rpy *shape">
    <collision>
      <origin xyz="${xyz[0]} ${xyz[1]} ${xyz[2]}" rpy="${rpy[0]} ${rpy[1]} ${rpy[2]}"/>
      <geometry><xacro:insert_block name="shape"/></geometry>
    </collision>
    <visual>
      <origin xyz="${xyz[0]} ${xyz[1]} ${xyz[2]}" rpy="${rpy[0]} ${rpy[1]} ${rpy[2]}"/>
      <geometry><xacro:insert_block name="shape"/></geometry>
      <material name="dynsim_capsule"><color rgba="0.95 0.55 0.1 1"/></material>
    </visual>
  </xacro:macro>

  <!-- a capsule of radius r from point p to point q of the enclosing link (a sphere if p = q) -->
  <xacro:macro name="capsule" params="p q r">
    <xacro:if value="${r > 0}">
      <xacro:property name="u" lazy_eval="false" value="${[q[0] - p[0], q[1] - p[1], q[2] - p[2]]}"/>
      <xacro:property name="length" lazy_eval="false" value="${sqrt(u[0]**2 + u[1]**2 + u[2]**2)}"/>
      <xacro:shape_pair xyz="${p}" rpy="${[0, 0, 0]}"><sphere radius="${r}"/></xacro:shape_pair>
      <xacro:if value="${length > 1e-9}">
        <xacro:property name="uz" lazy_eval="false" value="${u[2] / length}"/>
        <xacro:property name="pitch" lazy_eval="false" value="${acos(1.0 if uz > 1 else (-1.0 if uz &lt; -1 else uz))}"/>
        <xacro:shape_pair xyz="${[(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2]}"
                          rpy="${[0, pitch, atan2(u[1], u[0])]}">
          <cylinder radius="${r}" length="${length}"/>
        </xacro:shape_pair>
        <xacro:shape_pair xyz="${q}" rpy="${[0, 0, 0]}"><sphere radius="${r}"/></xacro:shape_pair>
      </xacro:if>
    </xacro:if>
  </xacro:macro>

  <!-- the capsules of link<i> (0 = link0), by the rules in the header -->
  <xacro:macro name="link_capsules" params="i">
    <xacro:if value="${i > 0}">
      <xacro:property name="row" lazy_eval="false" value="${joints[i - 1]}"/>
      <xacro:radius_of k="${i - 1}"/>
      <xacro:property name="r_own" lazy_eval="false" value="${r}"/>
      <xacro:if value="${row['type'] == 'prismatic'}">
        <xacro:angle_of data="${row}" stem="alpha"/>
        <xacro:property name="stroke" lazy_eval="false" value="${row['limits']['upper_m'] - row['limits']['lower_m']}"/>
        <xacro:property name="x0" lazy_eval="false" value="${-row['a_m'] if standard else 0.0}"/>
        <xacro:property name="s" lazy_eval="false" value="${sin(value) if standard else 0.0}"/>
        <xacro:property name="c" lazy_eval="false" value="${cos(value) if standard else 1.0}"/>
        <xacro:capsule p="${[x0, 0.0, 0.0]}" q="${[x0, -stroke * s, -stroke * c]}" r="${r_own}"/>
      </xacro:if>
      <xacro:if value="${standard}">
        <xacro:capsule p="${[-row['a_m'], 0.0, 0.0]}" q="${[0.0, 0.0, 0.0]}" r="${r_own}"/>
      </xacro:if>
      <xacro:if value="${not standard and row['type'] == 'revolute'}">
        <xacro:capsule p="${[0.0, 0.0, -row['d_m']]}" q="${[0.0, 0.0, 0.0]}" r="${r_own}"/>
      </xacro:if>
      <xacro:if value="${i == len(joints)}">
        <xacro:property name="tool_xyz" lazy_eval="false" value="${arm['tool'].get('position_m', [0.0, 0.0, 0.0]) if arm.get('tool') else [0.0, 0.0, 0.0]}"/>
        <xacro:if value="${sqrt(tool_xyz[0]**2 + tool_xyz[1]**2 + tool_xyz[2]**2) > 1e-9}">
          <xacro:capsule p="${[0.0, 0.0, 0.0]}" q="${tool_xyz}" r="${r_own}"/>
        </xacro:if>
      </xacro:if>
    </xacro:if>
    <xacro:if value="${i &lt; len(joints)}">
      <xacro:property name="next" lazy_eval="false" value="${joints[i]}"/>
      <xacro:radius_of k="${i}"/>
      <xacro:if value="${standard and next['type'] == 'revolute' and next['d_m'] != 0}">
        <xacro:capsule p="${[0.0, 0.0, 0.0]}" q="${[0.0, 0.0, next['d_m']]}" r="${r}"/>
      </xacro:if>
      <xacro:if value="${not standard and next['a_m'] != 0}">
        <xacro:capsule p="${[0.0, 0.0, 0.0]}" q="${[next['a_m'], 0.0, 0.0]}" r="${r}"/>
      </xacro:if>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="inertial_of" params="link">
    <xacro:property name="c" lazy_eval="false" value="${link['com_m']}"/>
    <xacro:property name="I" lazy_eval="false" value="${link['inertia_kg_m2']}"/>
    <inertial>
      <origin xyz="${c[0]} ${c[1]} ${c[2]}" rpy="0 0 0"/>
      <mass value="${link['mass_kg']}"/>
      <inertia ixx="${I['ixx']}" ixy="${I['ixy']}" ixz="${I['ixz']}"
               iyy="${I['iyy']}" iyz="${I['iyz']}" izz="${I['izz']}"/>
    </inertial>
  </xacro:macro>

  <xacro:macro name="limit_of" params="joint">
    <xacro:property name="lim" lazy_eval="false" value="${joint['limits']}"/>
    <xacro:if value="${joint['type'] == 'revolute'}">
      <xacro:angle_of data="${lim}" stem="lower"/>
      <xacro:property name="lower" lazy_eval="false" value="${value}"/>
      <xacro:angle_of data="${lim}" stem="upper"/>
      <xacro:property name="upper" lazy_eval="false" value="${value}"/>
      <xacro:property name="speed" lazy_eval="false" value="${lim['velocity_deg_s'] * deg if 'velocity_deg_s' in lim else lim['velocity_rad_s']}"/>
      <limit lower="${lower}" upper="${upper}" velocity="${speed}" effort="${lim['effort_N_m']}"/>
    </xacro:if>
    <xacro:if value="${joint['type'] == 'prismatic'}">
      <limit lower="${lim['lower_m']}" upper="${lim['upper_m']}" velocity="${lim['velocity_m_s']}" effort="${lim['effort_N']}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="dh_joint" params="i">
    <xacro:if value="${i &lt; len(joints)}">
      <xacro:property name="j" lazy_eval="false" value="${joints[i]}"/>
      <xacro:property name="jname" lazy_eval="false" value="${j.get('name', 'joint' + str(i + 1))}"/>
      <xacro:angle_of data="${j}" stem="alpha"/>
      <xacro:property name="alpha" lazy_eval="false" value="${value}"/>
      <xacro:angle_of data="${j}" stem="theta"/>
      <xacro:property name="theta" lazy_eval="false" value="${value}"/>
      <xacro:property name="a" lazy_eval="false" value="${j['a_m']}"/>
      <xacro:property name="d" lazy_eval="false" value="${j['d_m']}"/>
      <xacro:if value="${arm['convention'] == 'standard'}">
        <link name="link${i + 1}_motion"/>
        <joint name="${jname}" type="${j['type']}">
          <parent link="link${i}"/>
          <child link="link${i + 1}_motion"/>
          <origin xyz="0 0 0" rpy="0 0 0"/>
          <axis xyz="0 0 1"/>
          <xacro:limit_of joint="${j}"/>
        </joint>
        <joint name="${jname}_dh" type="fixed">
          <parent link="link${i + 1}_motion"/>
          <child link="link${i + 1}"/>
          <origin xyz="${a * cos(theta)} ${a * sin(theta)} ${d}" rpy="${alpha} 0 ${theta}"/>
        </joint>
      </xacro:if>
      <xacro:if value="${arm['convention'] == 'modified'}">
        <link name="link${i + 1}_pre"/>
        <joint name="${jname}_dh" type="fixed">
          <parent link="link${i}"/>
          <child link="link${i + 1}_pre"/>
          <origin xyz="${a} 0 0" rpy="${alpha} 0 0"/>
        </joint>
        <joint name="${jname}" type="${j['type']}">
          <parent link="link${i + 1}_pre"/>
          <child link="link${i + 1}"/>
          <origin xyz="0 0 ${d}" rpy="0 0 ${theta}"/>
          <axis xyz="0 0 1"/>
          <xacro:limit_of joint="${j}"/>
        </joint>
      </xacro:if>
      <link name="link${i + 1}">
        <xacro:inertial_of link="${j['link']}"/>
        <xacro:link_capsules i="${i + 1}"/>
      </link>
      <xacro:dh_joint i="${i + 1}"/>
    </xacro:if>
  </xacro:macro>

  <link name="base_link"/>
  <link name="link0">
    <xacro:link_capsules i="0"/>
  </link>
  <joint name="base_joint" type="fixed">
    <parent link="base_link"/>
    <child link="link0"/>
    <xacro:placement_origin place="${arm.get('base', None)}"/>
  </joint>
  <xacro:dh_joint i="0"/>
  <link name="flange"/>
  <joint name="tool_joint" type="fixed">
    <parent link="link${len(joints)}"/>
    <child link="flange"/>
    <xacro:placement_origin place="${arm.get('tool', None)}"/>
  </joint>
</robot>
