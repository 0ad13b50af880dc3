description: "thesis Table 3.9: outer position PI, Ki (Kp = 5), 1.0 rad step, 1 Hz pre-filter"
scenario: base/position_step_outer.yaml
set: {controller.Kp_pos_outer: 5}
grid:
  controller.Ki_pos_outer: [0.05, 0.1, 0.5, 1.0]
