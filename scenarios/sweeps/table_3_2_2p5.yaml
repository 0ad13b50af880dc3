description: "thesis Table 3.2 with a 2.5 rad/s rate step (isolating run)"
scenario: base/rate_step_inner_2p5.yaml
set: {controller.Kp_rate_inner: 750}
grid:
  controller.Ki_rate_inner: [50, 100, 150, 200, 250]
