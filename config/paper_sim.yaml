# The simulated boom of Jin & Wu (2013), Section 5 (arms 10, 9, 9, 9, 9 m).
# A ROS 2 parameter file: `ros2 run boom_planner planner_node --ros-args --params-file` reads it,
# and so does `boom-plan --config`. ROS parameters cannot nest lists: arrays are parallel,
# one entry per joint [slew, arm_1 .. arm_5] or per arm [arm_1 .. arm_5].
/**:
  ros__parameters:
    boom:
      joint_names: [slew_joint, arm_1_joint, arm_2_joint, arm_3_joint, arm_4_joint, arm_5_joint]
      arm_lengths: [10.0, 9.0, 9.0, 9.0, 9.0]          # m, Section 5
      # Arm masses incl. delivery pipe and the concrete in it; a 46 m-class boom weighs ~14 t in all.
      arm_masses: [4500.0, 3200.0, 2600.0, 1800.0, 1200.0]  # kg
      # Table 1 intervals; slew +-270 deg as on most 5-arm trucks.
      joint_min_deg: [-270.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      joint_max_deg: [270.0, 90.0, 180.0, 180.0, 200.0, 240.0]
      base_height: 0.0      # m: boom_base is the arm-1 pivot on the slewing axis (paper frame)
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
      inertia_schedule: half_cosine   # half_cosine: w0 (1 + cos(pi t/Tmax))/2 | paper: w0 (1 + cos(t/Tmax))/2
      warm_start_fraction: 0.5        # share of the swarm seeded around the current configuration
      warm_start_spread_deg: 10.0
      stall_iterations: 40            # stop early after this many iterations without improvement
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
      self_clearance: 0.1             # m between non-adjacent arms that are not folded onto each other
      stack_angle_deg: 10.0           # arms closer than this to parallel lie stacked (pin offsets)
      power_line_rule: industry       # industry (20 ft / 50 ft) | osha (1926.1408 Table A)
    trajectory:
      sample_period: 0.1              # s between published trajectory points
      check_step: 0.05                # m: the most any arm point moves between two checked samples
      max_via_points: 2
      max_velocity_deg: [6.0, 4.0, 5.0, 6.0, 8.0, 10.0]        # deg/s
      max_acceleration_deg: [3.0, 2.0, 3.0, 4.0, 5.0, 6.0]     # deg/s^2
