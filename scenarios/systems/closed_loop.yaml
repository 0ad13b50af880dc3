# The standard system closed by the controller (cascade PI by default), all at 1 kHz.
# Gauss-Seidel order from the graph: environment, controller, actuators, plant
# (the loop controller -> actuators -> plant -> controller is cut at the first
# listed, the controller, which therefore samples the plant at t_k).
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
