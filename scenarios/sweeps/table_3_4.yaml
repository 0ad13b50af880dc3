description: "thesis Table 3.4: inner position PI, Ki (Kp = 8), 1.0 rad step, 1 Hz pre-filter"
scenario: base/position_step_inner.yaml
set: {controller.Kp_pos_inner: 8}
grid:
  controller.Ki_pos_inner: [0.1, 1, 3, 5]
