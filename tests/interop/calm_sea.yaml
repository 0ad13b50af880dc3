# The interop tests' sea: the Environment's default preset (rough) scaled to zero motion.
# libcosim 0.11.2 cannot set an Enumeration (preset: zero), a Real it can; a binding equal
# to the default (preset: rough) is left out of the exported files.
instances:
  environment: {parameters: {preset: rough, scale: 0.0}}
