description: "isolating run for Table 3.6: the outer rate PI's Kp grid without friction"
# Our outer rate step creeps into its 2 % band from below: the Dahl bearing friction and the
# motor's Coulomb friction (18.1 + 2.71 N m) leave a rate error T / Kp that the integral
# removes over Kp / Ki. Without friction that creep, and with it the scatter of the settling
# times over Kp, should go.
scenario: base/rate_step_outer.yaml
set: {controller.Ki_rate_outer: 150, actuators.friction_model: none, actuators.T_fric_motor_outer: 0.0,
      actuators.T_fric_motor_inner: 0.0}
grid:
  controller.Kp_rate_outer: [75, 150, 225, 300, 375, 450]
