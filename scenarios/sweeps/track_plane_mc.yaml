description: "Monte Carlo of the tracking scenario: 60 sea-state realisations with their own sensor and gyro noise, and the nominal run"
# Each sample draws three seeds (> 0): the rough sea's phases (environment), the tracker's
# sensor noise and clutter, the gyro noise (plant). Sample i is drawn from its own generator
# seeded (seed, i), so raising `samples` keeps the variants already run (and cached).
scenario: base/track_plane_mc.yaml
list:
  # the nominal run: scenarios/track_plane.yaml's own realisation (seed 0 keeps the preset's phases)
  - {environment.seed: 0, tracker.seed: 0, plant.seed: 0}
random:
  samples: 60
  seed: 20240607
  parameters:
    environment.seed: {integers: [1, 2147483647]}
    tracker.seed: {integers: [1, 2147483647]}
    plant.seed: {integers: [1, 2147483647]}
