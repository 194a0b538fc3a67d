# Hard-scene bench (issue 16), a high-voltage line; 46 m boom (config/boom_46m.yaml), boom_base = arm-1 pivot,
# z up, the truck's cab and outriggers included. 110 kV, 14 m above the pivot, 18 m in front; industry clearance 6.1 m.
obstacles:
  - name: line_110kv
    type: power_line
    start: [18.0, -50.0, 14.0]
    end: [18.0, 50.0, 14.0]
    voltage_kv: 110.0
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
