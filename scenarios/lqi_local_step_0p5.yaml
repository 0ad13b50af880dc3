description: local LQI (gains from gimbal-cosim design), 0.5 rad steps on both axes, 1 Hz pre-filters
# Assumed conditions as the PI step scenarios: level base, gyro noise on, Dahl friction, 1 kHz.
include: systems/closed_loop.yaml
stop_time: 4.0
instances:
  environment: {parameters: {preset: zero}}
  controller: {parameters: {mode: local_lqi}}
events:
  - {time: 0.0, instance: controller, variable: eps_ref, action: override, value: 0.5}
  - {time: 0.0, instance: controller, variable: eta_ref, action: override, value: 0.5}
record:
  signals: [plant.eta, plant.eps, controller.eta_ref_filtered, controller.eps_ref_filtered,
            controller.torque_cmd_outer, controller.torque_cmd_inner]
expect:
  metrics:
    # the thesis's design criteria (Chapter 3), which its local LQI meets for 0.5 rad (Tables 3.11-3.13)
    - {metric: overshoot, signal: plant.eps, r: 0.5, y0: 0.0, max: 10.0}
    - {metric: settling_time, signal: plant.eps, r: 0.5, y0: 0.0, max: 2.0}
    - {metric: overshoot, signal: plant.eta, r: 0.5, y0: 0.0, max: 10.0}
    - {metric: settling_time, signal: plant.eta, r: 0.5, y0: 0.0, max: 2.0}
plots:
  - {title: "local LQI: 0.5 rad steps", signals: [plant.eta, plant.eps, controller.eta_ref_filtered, controller.eps_ref_filtered], file: position.png}
  - {title: "local LQI: torque commands", signals: [controller.torque_cmd_outer, controller.torque_cmd_inner], file: torque.png}
