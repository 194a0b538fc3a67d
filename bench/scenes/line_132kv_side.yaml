# Hard-scene bench (issue 16), a high-voltage line; 46 m boom (config/boom_46m.yaml), boom_base = arm-1 pivot,
# z up, the truck's cab and outriggers included. 132 kV along the truck's left, 16 m up, 15 m to the side; 6.1 m.
obstacles:
  - name: line_132kv
    type: power_line
    start: [-50.0, 15.0, 16.0]
    end: [50.0, 15.0, 16.0]
    voltage_kv: 132.0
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
