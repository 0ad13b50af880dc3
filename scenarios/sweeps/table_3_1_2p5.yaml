description: "thesis Table 3.1 with a 2.5 rad/s rate step (isolating run)"
scenario: base/rate_step_inner_2p5.yaml
set: {controller.Ki_rate_inner: 50}
grid:
  controller.Kp_rate_inner: [375, 500, 625, 750, 1000]
