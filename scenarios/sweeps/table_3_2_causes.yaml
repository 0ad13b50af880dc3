description: "isolating runs for Tables 3.1-3.2: Table 3.2's Ki grid without gravity and/or with the clamping anti-windup"
# Two causes of the inner rate step's overshoot in our model: the integrator winding up
# during the saturated slew (grows with Ki; the clamping anti-windup holds the integrator
# while the torque is at its limit) and the inner gimbal's gravity torque changing as the
# axis turns through 1.5 rad (its CG is 9 mm off the axis: about 7 N m), which the slow rate
# integral (Kp/Ki = 15 s at the thesis's gains) does not follow. Each is removed in turn.
scenario: base/rate_step_inner.yaml
set: {controller.Kp_rate_inner: 750}
grid:
  controller.Ki_rate_inner: [50, 100, 150, 200, 250]
  plant.g: [9.81, 0.0]
  controller.anti_windup: [none, clamp]
plot: {x: controller.Ki_rate_inner, metrics: [overshoot]}
