# The standard system closed by the controller (cascade PI by default), all at 1 kHz.
# Gauss-Seidel order from the graph (run.json shows it): environment, actuators,
# plant, controller. The loop actuators -> plant -> controller -> actuators is cut
# at the first listed of its instances, the actuators (standard.yaml lists them
# before the controller this file adds): each step the actuators take the command
# the controller computed at the end of the previous step from the plant at t_k,
# the plant their torque, and the controller then samples the plant at t_{k+1}.
# A reference event at the controller therefore reaches the actuators one step
# later than with the controller first (docs/SCENARIOS.md, "Coupling").
include: standard.yaml
description: closed loop (environment, controller, actuators, plant)
instances:
  controller:
    fmu: ../../fmus/Controller.fmu
    step: 0.001
connections:
  - controller.torque_cmd_outer -> actuators.torque_cmd_outer
  - controller.torque_cmd_inner -> actuators.torque_cmd_inner
  - plant.eta -> controller.eta
  - plant.eps -> controller.eps
  - plant.gyro_outer -> controller.gyro_outer
  - plant.gyro_inner -> controller.gyro_inner
