description: "thesis Table 3.7: outer rate PI, Ki (Kp = 300), 1 rad/s rate step"
scenario: base/rate_step_outer.yaml
set: {controller.Kp_rate_outer: 300}
grid:
  controller.Ki_rate_outer: [30, 75, 150, 225, 300]
