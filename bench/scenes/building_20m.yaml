# Hard-scene bench (issue 16), a building with a line above its edge; 46 m boom (config/boom_46m.yaml), boom_base = arm-1 pivot,
# z up, the truck's cab and outriggers included. Face 20 m in front, roof 14 m up; a 20 kV line 8 m above the edge, 1 m in front of it.
obstacles:
  - name: building
    type: box
    size: [20.0, 40.0, 17.8]
    position: [30.0, 0.0, 5.1]
    clearance: 1.0
  - name: line_20kv
    type: power_line
    start: [19.0, -40.0, 22.0]
    end: [19.0, 40.0, 22.0]
    voltage_kv: 20.0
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
