description: inner rate loop alone, 2.5 rad/s rate step from rest (thesis Tables 3.1, 3.2, isolating run)
# As rate_step_inner.yaml with a 2.5 rad/s step: the step whose saturated slew (35.3 N m on
# about 2.9 kg m^2) lasts as long as the thesis's 0.23 s settling time, to test whether the
# thesis's rate figures are those of a larger step (docs/SWEEPS.md). 0.6 s from -0.3 rad
# reaches 1.2 rad, clear of the upper end stop (1.396 rad).
include: ../../systems/closed_loop.yaml
stop_time: 0.6
instances:
  environment: {parameters: {preset: zero}}
  plant: {parameters: {eps0: -0.3}}
  controller: {parameters: {mode: rate}}
events:
  - {time: 0.0, instance: controller, variable: rate_ref_inner, action: override, value: 2.5}
record:
  signals: [plant.gyro_inner, plant.eps, controller.torque_cmd_inner, actuators.motor_torque_inner]
expect:
  metrics:
    # Bounds: the thesis's position-step criteria (10 %, 2 s) and its "< 1 %" steady-state
    # error column, applied to the rate step; they make `status` a verdict, not a measurement.
    - {metric: overshoot, signal: plant.gyro_inner, r: 2.5, y0: 0.0, max: 10.0}
    - {metric: settling_time, signal: plant.gyro_inner, r: 2.5, y0: 0.0, band: 0.02, max: 2.0}
    - {metric: steady_state_error, signal: plant.gyro_inner, r: 2.5, min: -0.025, max: 0.025}
    - {metric: peak, signal: actuators.motor_torque_inner, max: 35.3}
