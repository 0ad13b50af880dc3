# pi_step_outer_0p5.yaml with the controller swapped for the native C FMU
# (controller_src/native, docs/NATIVE.md): the FMU is named and nothing else
# changes (the description, expectations and reference trace are inherited).
include: pi_step_outer_0p5.yaml
instances:
  controller: {fmu: ../fmus/ControllerC.fmu}
