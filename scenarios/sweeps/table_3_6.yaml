description: "thesis Table 3.6: outer rate PI, Kp (Ki = 150), 1 rad/s rate step"
scenario: base/rate_step_outer.yaml
set: {controller.Ki_rate_outer: 150}
grid:
  controller.Kp_rate_outer: [75, 150, 225, 300, 375, 450]
