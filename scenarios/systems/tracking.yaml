# The closed tracking loop of thesis Chapter 4: environment (ship motion and the target)
# -> tracker (camera, detection, Kalman filter, 50 Hz) -> controller (cascade PI, 1 kHz)
# -> actuators -> plant -> back to the tracker (encoder angles) and the controller.
include: closed_loop.yaml
description: tracking loop (environment, tracker, controller, actuators, plant)
instances:
  tracker:
    fmu: ../../fmus/Tracker.fmu
    step: 0.02
connections:
  - environment.roll -> tracker.roll
  - environment.pitch -> tracker.pitch
  - environment.yaw -> tracker.yaw
  - environment.target_x -> tracker.target_x
  - environment.target_y -> tracker.target_y
  - environment.target_z -> tracker.target_z
  - environment.target_vx -> tracker.target_vx
  - environment.target_vy -> tracker.target_vy
  - environment.target_vz -> tracker.target_vz
  - plant.eta -> tracker.eta
  - plant.eps -> tracker.eps
  - tracker.eta_ref -> controller.eta_ref
  - tracker.eps_ref -> controller.eps_ref
