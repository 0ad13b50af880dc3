description: cascade PI, 0.5 rad step on the outer axis with the 1 Hz pre-filter (thesis Table 3.10, first row)
# Assumed conditions (the thesis does not state them for its step tables): level base, the
# gyro noise of Section 2.5 on (seeded), Dahl friction, no anti-windup, 1 kHz.
include: systems/closed_loop.yaml
stop_time: 4.0
instances:
  environment: {parameters: {preset: zero}}
events:
  - {time: 0.0, instance: controller, variable: eta_ref, action: override, value: 0.5}
record:
  interval: 0.002
  signals: [plant.eta, controller.eta_ref_filtered, controller.torque_cmd_outer, actuators.motor_torque_outer]
expect:
  metrics:
    # The thesis's design criteria (Chapter 3 intro), which its cascade PI meets here
    # (Table 3.10: 1.3 % / 1.6 s).
    - {metric: overshoot, signal: plant.eta, r: 0.5, y0: 0.0, max: 10.0}
    - {metric: settling_time, signal: plant.eta, r: 0.5, y0: 0.0, band: 0.02, max: 2.0}
    # The motor saturates at its peak torque (203 N m) whatever the command.
    - {metric: peak, signal: actuators.motor_torque_outer, max: 203.0}
  reference:
    # regression trace (gimbal-cosim check --update-reference). Tolerances: one record interval
    # in time; 1e-5 rad in value, 300 times what the seeded gyro noise moves the angle
    # (1.2e-4 rad/s per sample through the 750 N m s/rad rate gain: ~3e-8 rad), so the trace
    # checks the dynamics, not the noise generator's bits.
    file: references/pi_step_outer_0p5.csv
    signals: [plant.eta]
    time_tol: 0.002
    value_tol: 1.0e-5
plots:
  - {title: "outer axis: 0.5 rad step", signals: [plant.eta, controller.eta_ref_filtered], file: position.png}
  - {title: "outer axis: torques", signals: [controller.torque_cmd_outer, actuators.motor_torque_outer], file: torque.png}
