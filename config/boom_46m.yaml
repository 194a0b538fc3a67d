# The 46 m five-arm boom of Jin & Wu (2013), Section 6 (arms 9, 9, 8, 10, 10 m).
# A ROS 2 parameter file: `ros2 run boom_planner planner_node --ros-args --params-file` reads it,
# and so does `boom-plan --config`. ROS parameters cannot nest lists: arrays are parallel,
# one entry per joint [slew, arm_1 .. arm_5] or per arm [arm_1 .. arm_5].
/**:
  ros__parameters:
    boom:
      joint_names: [slew_joint, arm_1_joint, arm_2_joint, arm_3_joint, arm_4_joint, arm_5_joint]
      arm_lengths: [9.0, 9.0, 8.0, 10.0, 10.0]          # m, Section 6
      # Arm masses incl. delivery pipe and the concrete in it; a 46 m boom weighs ~14 t in all.
      arm_masses: [4200.0, 3300.0, 2500.0, 1900.0, 1300.0]  # kg
      # Table 1 intervals; slew +-270 deg as on most 5-arm trucks.
      joint_min_deg: [-270.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      joint_max_deg: [270.0, 90.0, 180.0, 180.0, 200.0, 240.0]
      base_height: 0.0      # m: boom_base is the arm-1 pivot on the slewing axis (paper frame)
      ground_depth: 3.8     # m: the pivot stands 3.8 m above the ground (36-46 m trucks); the nodes keep the boom above it
      link_radius: 0.35     # m: collision capsule radius of an arm (box section + pipe)
      # Transport pose: every arm folded back onto the previous one.
      transport_pose_deg: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    pso:
      algorithm: improved   # improved (Eq. 5-7) | standard (Eq. 4)
      particles: 40         # N, Section 5
      iterations: 150       # Tmax, Section 5
      w0: 0.729
      c1: 1.49
      c2: 1.49
      # The improved PSO's readings of Eq. 5 and 7 (boom_planner/pso.py; compared in bench/fig8.md).
      inertia_schedule: paper         # paper: w0 (1 + cos(t/Tmax))/2 as printed | half_cosine: w0 (1 + cos(pi t/Tmax))/2
      eq7_reading: times_c            # times_c: c (1 - |p - x|/span)^2 | instead_of_c: no c1, c2 | literal: as printed, degrees
      warm_start_fraction: 0.5        # share of the swarm seeded around the current configuration
      warm_start_spread_deg: 10.0
      # Stop early after stall_iterations without a relative gain of stall_tolerance: the DLS
      # refinement brings the position to 1 mm, so the swarm only has to find the basin. Measured
      # on 60 random 46 m goals: 1e-9/40 -> 1e-4/20 cut the median plan 35 -> 25 ms, same success
      # and median f1; 1e-3/15 (23 ms) lost the improved PSO's lead among Fig. 7's obstacles.
      # Since the warm start is taken onto the goal the swarm rarely improves on it: 20 -> 10
      # (with 3 refined candidates) cut 400 random goals 25.5 -> 19 ms, same success and f1;
      # 10 -> 3 (bench/TUNING.md): the 550 hard and shipped plans interleaved 0.84x (median
      # ratio), p95 -24 %, motion +1.0 %; random seed 11 0.82x, motion -1.0 %; the 440
      # free-space goals' Eq. 8 energy summed -0.05 %, the same plans solved everywhere.
      stall_iterations: 3
      stall_tolerance: 1.0e-4
    weights:
      profile: balanced               # energy | tilt | balanced (Figs. 4-6)
      # alpha for [f1 energy, f2 flexibility, f3 tilt, f4 obstacle] (Eq. 14)
      energy: [0.5, 0.02, 0.002, 0.5]
      tilt: [0.05, 0.02, 0.05, 0.5]
      balanced: [0.2, 0.05, 0.01, 0.5]
      flexibility_discord_factor: 4.0  # lambda of Eq. 10 when adjacent joints move against each other
    collision:
      default_clearance: 0.5          # m, surface to surface, for obstacles that set none
      influence_distance: 3.0         # m beyond the clearance at which f4 starts to count
      self_clearance: 0.3             # m a goal pose keeps non-adjacent arms from crossing
      stack_angle_deg: 10.0           # arms closer than this to parallel lie stacked (pin offsets)
      power_line_rule: industry       # industry (20 ft / 50 ft) | osha (1926.1408 Table A)
    trajectory:
      sample_period: 0.1              # s between published trajectory points
      # ... at most this many of them (every via-point among them): a 122 s unfolding from
      # transport had 1221 points, ~200 KB per message, which Fast DDS sends in fragments; a lost
      # one is repaired at the next heartbeat (3 s) and the sim refused the trajectory as stale.
      # 300 points keep a trajectory message near 50 KB, one datagram.
      max_points: 300
      check_step: 0.05                # m: the most any arm point moves between two checked samples
      path_search_extensions: 300     # RRT-Connect budget when direct, staged, hub and lift legs collide (bench/TUNING.md)
      max_velocity_deg: [6.0, 4.0, 5.0, 6.0, 8.0, 10.0]        # deg/s
      max_acceleration_deg: [3.0, 2.0, 3.0, 4.0, 5.0, 6.0]     # deg/s^2
    hydraulics:
      # Cylinder i drives arm joint i (q[i]); arrays are [cylinder_1 .. cylinder_5].
      # Pins are polar (radius m, angle deg) about the joint, from the proximal reference
      # (horizontal for arm 1, back along the previous arm otherwise); arm pins from the arm's axis.
      # A triangle mount cannot drive 180 deg or more with a lever arm (L(theta) turns at
      # theta + beta - alpha = 0 / 180 deg), so only arm 1 (0-90 deg) has one; arms 2-5
      # (0-180, 0-180, 0-200, 0-240 deg) use the rocker + link deflection linkage of real booms.
      # Geometry: sized for this boom by a search maximising the smallest lever arm over the
      # Table 1 range, with linkage pins within ~1 m of the joint and stroke <= 1.85 x
      # retracted length. Unfolding arms 2, 3 and 5 retracts their cylinders (dL/dtheta < 0).
      four_bar_joints: [arm_2_joint, arm_3_joint, arm_4_joint, arm_5_joint]
      # Bores/rods: 46 m-class booms use ~250/140 mm on arm 1 down to ~125/80 mm on arm 5
      # (ISO 3320 series sizes); arm 1 must hold ~2.3 MN m with the boom stretched out.
      bore_m: [0.25, 0.2, 0.18, 0.14, 0.125]
      rod_m: [0.14, 0.125, 0.11, 0.09, 0.08]
      # Pin-to-pin lengths: the joint's end stops lie 15-25 mm inside the cylinder's, so the
      # cylinder never bottoms out on its cushions; dead length = piston + gland + eyes.
      min_length_m: [2.78, 2.59, 2.58, 2.52, 2.27]
      max_length_m: [5.08, 4.82, 4.70, 4.63, 3.99]
      dead_length_m: [0.38, 0.33, 0.3, 0.28, 0.25]
      base_pin_radius_m: [1.65, 3.79, 3.77, 3.77, 3.64]
      base_pin_angle_deg: [-48.0, -9.9, -6.4, -4.6, -6.1]     # arm 1: turret pin below and ahead
      arm_pin_radius_m: [3.8, 1.0, 0.54, 0.42, 0.52]
      arm_pin_angle_deg: [-6.0, 78.0, 76.0, 81.3, 83.6]
      rocker_pivot_radius_m: [0.0, 0.5, 0.44, 0.29, 0.75]      # 0.0: unused (triangle mount)
      rocker_pivot_angle_deg: [0.0, 60.0, 49.4, -50.7, 54.2]
      rocker_length_m: [0.0, 1.26, 1.34, 1.18, 1.21]
      link_length_m: [0.0, 1.43, 1.3, 1.22, 0.92]
      linkage_branch: [0.0, 1.0, 1.0, -1.0, 1.0]
      # Rod speed: seals and end cushions of boom cylinders are rated ~0.2-0.3 m/s; 0.2 m/s keeps
      # the arm tips (up to 40 m out) at walking pace.
      max_rod_speed_m_s: [0.2, 0.2, 0.2, 0.2, 0.2]
      # Proportional sectional valve (load-sensing, pressure-compensated, e.g. HAWE PSL/PSV size 3:
      # up to ~120 L/min per section), 0-800 mA coils with ~10 % deadband.
      valve_max_flow_l_min: [120.0, 100.0, 80.0, 60.0, 60.0]
      pump_flow_l_min: 120.0          # boom circuit pump of a 42-47 m truck: order 100-200 L/min
      valve_deadband_mA: 80.0
      valve_max_current_mA: 800.0
      valve_ramp_time_s: 1.0          # amplifier ramp, smooths starting/stopping of the boom
      slew_max_rate_deg_s: 6.0        # slewing gear; matches trajectory.max_velocity_deg[0]
      nominal_pressure_bar: 250.0     # nominal working pressure (relief ~350 bar), for work = p V
      min_lever_arm_m: 0.1            # m/rad: a cylinder must keep at least this lever arm
