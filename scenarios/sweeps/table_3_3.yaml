description: "thesis Table 3.3: inner position PI, Kp (Ki = 0.1), 1.0 rad step, 1 Hz pre-filter"
scenario: base/position_step_inner.yaml
set: {controller.Ki_pos_inner: 0.1}
grid:
  controller.Kp_pos_inner: [7, 8, 9, 10]
