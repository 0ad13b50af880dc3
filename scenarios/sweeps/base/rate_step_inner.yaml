description: inner rate loop alone, 1 rad/s rate step from rest (thesis Tables 3.1, 3.2)
# The thesis tunes the rate PI loops first, on the nonlinear model, and tabulates the rate
# step's overshoot, 2 % settling time and steady-state error; it states neither the step size
# nor the record length (docs/SWEEPS.md: 1 rad/s assumed, Simulink's unit step). Rate mode:
# the position loops are off, rate_cmd = rate_ref. Level base, gyro noise on (seeded), Dahl
# friction, 1 kHz, as the thesis report's step scenarios. The inner axis starts near its lower
# end stop (-0.3 rad; stops at -20 / +80 deg) so that 1.5 s at 1 rad/s stays clear of the upper.
include: ../../systems/closed_loop.yaml
stop_time: 1.5
instances:
  environment: {parameters: {preset: zero}}
  plant: {parameters: {eps0: -0.3}}
  controller: {parameters: {mode: rate}}
events:
  - {time: 0.0, instance: controller, variable: rate_ref_inner, action: override, value: 1.0}
record:
  signals: [plant.gyro_inner, plant.eps, controller.torque_cmd_inner, actuators.motor_torque_inner]
expect:
  metrics:
    # Bounds: the thesis's position-step criteria (10 %, 2 s) and its "< 1 %" steady-state
    # error column, applied to the rate step; they make `status` a verdict, not a measurement.
    - {metric: overshoot, signal: plant.gyro_inner, r: 1.0, y0: 0.0, max: 10.0}
    - {metric: settling_time, signal: plant.gyro_inner, r: 1.0, y0: 0.0, band: 0.02, max: 2.0}
    - {metric: steady_state_error, signal: plant.gyro_inner, r: 1.0, min: -0.01, max: 0.01}
    - {metric: peak, signal: actuators.motor_torque_inner, max: 35.3}
