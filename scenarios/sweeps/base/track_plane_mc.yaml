description: the tracking scenario (thesis Chapter 4) for Monte Carlo over sea states and noise
# scenarios/track_plane.yaml with its metrics and their argued bounds, without the reference
# trace (a trace of one realisation; another sea state is meant to differ from it). A sweep
# sets the seeds: environment.seed > 0 redraws the nine phases of the rough sea's roll, pitch
# and yaw components (the same spectrum), tracker.seed the sensor noise and scene clutter,
# plant.seed the gyro noise.
include: ../../track_plane.yaml
expect:
  reference: null
