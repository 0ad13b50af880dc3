description: a row of the thesis's inner-axis step tables (3.5, 3.11, 3.12), from rest
# The base of `gimbal-cosim report thesis` (orchestrator/gimbal_cosim/thesis/report.py,
# step_overrides): each row sets the step (the event's value and the metrics' r), the
# pre-filter, the controller mode and anti-windup, and its isolating changes, as overrides.
# Conditions: level base, gyro noise on (seeded), Dahl friction, 1 kHz.
include: ../systems/closed_loop.yaml
stop_time: 5.0
instances:
  environment: {parameters: {preset: zero}}
  controller: {parameters: {mode: cascade_pi, prefilter_hz_inner: 1.0, anti_windup: none}}
events:
  - {time: 0.0, instance: controller, variable: eps_ref, action: override, value: 0.5}
record:
  signals: [plant.eps, actuators.motor_torque_inner]
expect:
  metrics:
    # tabulated beside the thesis's figures, not judged: the bounds hold anything finite
    - {metric: overshoot, signal: plant.eps, r: 0.5, y0: 0.0, max: 1.0e9}
    - {metric: settling_time, signal: plant.eps, r: 0.5, y0: 0.0, max: 1.0e9}
