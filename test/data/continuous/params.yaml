# Planner parameters of a recorded session (over config/boom_46m.yaml).
planner_node:
  ros__parameters:
    seed: 0
    handover_lead_s: 1.0
