description: "thesis Table 3.1: inner rate PI, Kp (Ki = 50), 1 rad/s rate step"
scenario: base/rate_step_inner.yaml
set: {controller.Ki_rate_inner: 50}
grid:
  controller.Kp_rate_inner: [375, 500, 625, 750, 1000]
