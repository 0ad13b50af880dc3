description: inner cascade PI, 1.0 rad position step with the 1 Hz pre-filter (thesis Tables 3.3, 3.4)
# The thesis's position-loop tables give, at its chosen gains, 1.7 % / 1.0 s: Table 3.5's
# row for 1.0 rad with the 1 Hz pre-filter, so that is the step assumed for Tables 3.3-3.4.
# Conditions as the thesis report's step scenarios (scenarios/pi_step_inner_0p5.yaml): level
# base, gyro noise on (seeded), Dahl friction, no anti-windup, 1 kHz, the rate loop at the
# thesis's gains (750, 50); 5 s.
include: ../../systems/closed_loop.yaml
stop_time: 5.0
instances:
  environment: {parameters: {preset: zero}}
  controller: {parameters: {mode: cascade_pi, prefilter_hz_inner: 1.0}}
events:
  - {time: 0.0, instance: controller, variable: eps_ref, action: override, value: 1.0}
record:
  signals: [plant.eps, controller.eps_ref_filtered, actuators.motor_torque_inner]
expect:
  metrics:
    # The thesis's design criteria (Chapter 3 intro) and its "< 1 %" steady-state error.
    - {metric: overshoot, signal: plant.eps, r: 1.0, y0: 0.0, max: 10.0}
    - {metric: settling_time, signal: plant.eps, r: 1.0, y0: 0.0, band: 0.02, max: 2.0}
    - {metric: steady_state_error, signal: plant.eps, r: 1.0, min: -0.01, max: 0.01}
    - {metric: peak, signal: actuators.motor_torque_inner, max: 35.3}
