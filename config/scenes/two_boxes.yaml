# Fig. 7 of Jin & Wu (2013): two obstacles with the Section 5 boom (config/paper_sim.yaml)
# between them at its start [0, 60, 150, 150, 162, 150] deg; goal (30, 0, 20).
# boom_base is the arm-1 pivot (z up); positions are box centres, sizes full extents (m).
obstacles:
  - name: upper_block          # above arms 2-3, below the path up to the goal
    type: box
    size: [6.0, 6.0, 4.0]
    position: [17.0, 0.0, 19.5]
    clearance: 1.0
  - name: lower_block          # below arms 3-4
    type: box
    size: [8.0, 6.0, 8.0]
    position: [20.0, 0.0, 3.0]
    clearance: 1.0
  - name: ground
    type: ground
    z: -3.8                    # the pivot stands 3.8 m above the ground on a 36-46 m truck
