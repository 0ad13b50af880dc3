description: outer rate loop alone, 1 rad/s rate step from rest (thesis Tables 3.6, 3.7)
# As rate_step_inner.yaml, on the outer (yaw) axis, which has no end stops; 5 s, so that the
# thesis's "> 4" s rows can be told apart. The inner axis holds zero rate at eps = 0.
include: ../../systems/closed_loop.yaml
stop_time: 5.0
instances:
  environment: {parameters: {preset: zero}}
  controller: {parameters: {mode: rate}}
events:
  - {time: 0.0, instance: controller, variable: rate_ref_outer, action: override, value: 1.0}
record:
  signals: [plant.gyro_outer, plant.eta, controller.torque_cmd_outer, actuators.motor_torque_outer]
expect:
  metrics:
    # Bounds as in rate_step_inner.yaml: the thesis's criteria, applied to the rate step.
    - {metric: overshoot, signal: plant.gyro_outer, r: 1.0, y0: 0.0, max: 10.0}
    - {metric: settling_time, signal: plant.gyro_outer, r: 1.0, y0: 0.0, band: 0.02, max: 2.0}
    - {metric: steady_state_error, signal: plant.gyro_outer, r: 1.0, min: -0.01, max: 0.01}
    - {metric: peak, signal: actuators.motor_torque_outer, max: 203.0}
