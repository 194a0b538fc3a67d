# Pouring onto the roof of a building whose face stands 20 m in front of the slewing axis,
# with the truck itself (cab and outriggers) in the scene. boom_base = arm-1 pivot, z up.
obstacles:
  - name: building
    type: box
    size: [20.0, 40.0, 13.8]   # roof 10 m above the pivot, 13.8 m above the ground
    position: [30.0, 0.0, 3.1]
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
    z: -3.8
