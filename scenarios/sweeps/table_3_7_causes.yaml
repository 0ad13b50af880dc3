description: "isolating run for Table 3.7: the outer rate PI's Ki grid without friction"
# As table_3_6_causes.yaml, over Table 3.7's Ki grid (Kp = 300).
scenario: base/rate_step_outer.yaml
set: {controller.Kp_rate_outer: 300, actuators.friction_model: none, actuators.T_fric_motor_outer: 0.0,
      actuators.T_fric_motor_inner: 0.0}
grid:
  controller.Ki_rate_outer: [30, 75, 150, 225, 300]
