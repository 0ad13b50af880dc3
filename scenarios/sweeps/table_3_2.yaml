description: "thesis Table 3.2: inner rate PI, Ki (Kp = 750), 1 rad/s rate step"
scenario: base/rate_step_inner.yaml
set: {controller.Kp_rate_inner: 750}
grid:
  controller.Ki_rate_inner: [50, 100, 150, 200, 250]
