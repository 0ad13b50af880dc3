# pi_step_outer_0p5.yaml as libcosim can run it: libcosim 0.11.2 cannot set an Enumeration
# (the environment's preset: zero), so the deck is stilled with the default preset scaled to
# zero (a Real); our master gives the same results for both forms (docs/INTEROP.md).
include: ../pi_step_outer_0p5.yaml
instances:
  environment: {parameters: {preset: rough, scale: 0.0}}
