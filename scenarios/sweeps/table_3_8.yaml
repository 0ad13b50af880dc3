description: "thesis Table 3.8: outer position PI, Kp (Ki = 0.05), 1.0 rad step, 1 Hz pre-filter"
scenario: base/position_step_outer.yaml
set: {controller.Ki_pos_outer: 0.05}
grid:
  controller.Kp_pos_outer: [2, 3, 4, 5]
