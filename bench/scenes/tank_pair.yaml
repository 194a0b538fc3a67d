# Hard-scene bench (issue 16), a spherical tank; 46 m boom (config/boom_46m.yaml), boom_base = arm-1 pivot,
# z up, the truck's cab and outriggers included. Two tanks, 12 m and 18 m, either side of the work area.
obstacles:
  - name: tank_small
    type: sphere
    radius: 6.0
    position: [16.0, 12.0, 2.2]
    clearance: 1.0
  - name: tank_large
    type: sphere
    radius: 9.0
    position: [18.0, -16.0, 5.2]
    clearance: 1.0
  - name: cab                  # the folded boom rests above it in transport
    type: box
    size: [2.4, 2.5, 3.0]
    position: [7.5, 0.0, -2.3]
    clearance: 0.3
  - name: outrigger_front_left
    type: box
    size: [0.6, 6.0, 0.8]
    position: [1.5, 3.5, -3.4]
    clearance: 0.3
  - name: outrigger_front_right
    type: box
    size: [0.6, 6.0, 0.8]
    position: [1.5, -3.5, -3.4]
    clearance: 0.3
  - name: ground
    type: ground
    z: -3.8                    # the arm-1 pivot stands 3.8 m above the ground
