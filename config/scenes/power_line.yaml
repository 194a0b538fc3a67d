# A 20 kV overhead line crossing the site 14 m above the pivot, 25 m in front of the truck.
# Its clearance comes from the configured rule: 20 ft (6.1 m) up to 350 kV (industry rule).
obstacles:
  - name: line_20kv
    type: power_line
    start: [25.0, -40.0, 14.0]
    end: [25.0, 40.0, 14.0]
    voltage_kv: 20.0
  - name: ground
    type: ground
    z: -3.8
