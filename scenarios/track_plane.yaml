description: tracking a light aircraft from a ship on a rough sea (thesis Chapter 4)
# The thesis's scene (thesis Chapter 4, docs/TRACKER.md): the aircraft starts 5000 m ahead at 21.8 deg left and
# 15.6 deg up of the initial boresight and flies to starboard at 55 m/s, climbing 2.5 m/s
# (a Cessna 172 at cruise; gimbal_environment/target.py). Rough sea (79-93 % of the Table 2.6
# bounds), gyro noise on, Dahl friction; cascade PI (thesis gains); the camera at 50 Hz.
include: systems/tracking.yaml
stop_time: 20.0
instances:
  environment: {parameters: {preset: rough}}
  tracker: {parameters: {video_file: "${out}/camera.mp4"}}
record:
  interval: 0.01
  signals: [plant.eta, plant.eps, plant.los_x, plant.los_y, plant.los_z,
            tracker.eta_ref, tracker.eps_ref, tracker.est_x, tracker.est_y, tracker.est_vx, tracker.est_vy,
            tracker.est_px, tracker.est_py, tracker.est_pz, tracker.pixel_err, tracker.detected,
            tracker.track_state, tracker.locked,
            environment.target_x, environment.target_y, environment.target_z, environment.roll, environment.pitch,
            controller.torque_cmd_outer, controller.torque_cmd_inner]
derived:
  - {name: pointing_error, function: angle_between, scale: 1000.0, unit: mrad,
     args: {a: [plant.los_x, plant.los_y, plant.los_z],
            b: [environment.target_x, environment.target_y, environment.target_z]}}
  - {name: estimate_error, function: angle_between, scale: 1000.0, unit: mrad,
     args: {a: [tracker.est_px, tracker.est_py, tracker.est_pz],
            b: [environment.target_x, environment.target_y, environment.target_z]}}
  # the true target on the thesis's picture plane (range 5000 m), to compare with est_x, est_y
  - {name: true_right, function: tan_right, scale: 5000.0, unit: m,
     args: {a: [environment.target_x, environment.target_y, environment.target_z]}}
  - {name: true_up, function: tan_up, scale: 5000.0, unit: m,
     args: {a: [environment.target_x, environment.target_y, environment.target_z]}}
expect:
  metrics:
    # Lock: the aircraft starts inside the field of view (21.8 / 15.6 deg off the boresight
    # against half-angles of 29.2 / 22.5 deg), so the first frame (t = 0) finds it; its result
    # is an output at t = 0.02 s. One more frame allowed.
    - {metric: first_time, signal: tracker.locked, level: 1, max: 0.04}
    # No loss: the gate (+-30 px = +-29 mrad) is centred on the filter's prediction, whose
    # error is the estimate error below (a few mrad at most), projected with the attitude at
    # the frame, so neither the target's nor the gimbal's motion takes the target out of it.
    - {metric: drops, signal: tracker.locked, level: 1, max: 0}
    # Pointing error after the initial slew (0.41 / 0.27 rad through the 1 Hz pre-filters:
    # settled within the 2 s criterion, +2 s margin). A linear estimate in two parts:
    # (1) the rate loops' LOS wander under this sea (stabilise_rough_sea.yaml: 34 mrad RMS
    #     across the LOS) reduced by the position loop at the sea's frequencies,
    #     |jw / (jw + Kp_pos)| = 0.63 / 5.04 = 0.125: 4.3 mrad;
    # (2) lag: the references reach the loops 1.5 frames (0.03 s: one frame of processing,
    #     half a frame of hold) plus the pre-filter's tau = 0.159 s late, and they move at
    #     0.045 rad/s RMS (the deck motion they cancel; measured in this run): 8.5 mrad.
    # 12.8 mrad, times 1.5 for what the linear estimate leaves out (the axes' cross-coupling
    # on the moving deck, friction, the rate loops' own bandwidth): RMS <= 19.2 mrad; peak <=
    # 3 x RMS (crest factor of a few summed sinusoids).
    - {metric: rms, signal: derived.pointing_error, t_from: 4.0, max: 19.2}
    - {metric: peak, signal: derived.pointing_error, t_from: 4.0, max: 57.6}
    # The target's distance from the image centre is that pointing error seen through the lens
    # (f = 965.7 px per rad: 0.966 px per mrad) plus the centroid error (< 1 px): <= 19.5 px.
    - {metric: rms, signal: tracker.pixel_err, t_from: 4.0, max: 19.5}
    # Estimate error (estimate propagated to the output time against the truth there): the
    # thesis's filter predicts a position variance P + Q = 15.5 + 25 m^2 per axis one frame
    # ahead (steady state, R = Q = 25 m^2), 6.4 m per axis, 1.8 mrad RMS as an angle at 5000 m;
    # the real measurement is better than R assumes (centroids to < 0.3 px, 1.5 m), so that
    # is a ceiling. Peak <= 3 x.
    - {metric: rms, signal: derived.estimate_error, t_from: 1.0, max: 1.8}
    - {metric: peak, signal: derived.estimate_error, t_from: 1.0, max: 5.4}
  reference:
    # regression trace of the closed loop (gimbal-cosim check --update-reference). 0.2 mrad:
    # 1/70 of the pointing error it would catch a change in, and far above what an OpenCV or
    # numpy version moves the sub-pixel centroids (1e-3 px, 1e-3 mrad); one record interval.
    file: references/track_plane.csv
    signals: [plant.eta, plant.eps]
    time_tol: 0.01
    value_tol: 2.0e-4
plots:
  - {title: "gimbal angles and the tracker's references", signals: [plant.eta, tracker.eta_ref, plant.eps, tracker.eps_ref], file: references.png}
  - {title: "pointing error (LOS to the true target)", signals: [derived.pointing_error], file: pointing_error.png}
  - {title: "estimate error of the filter", signals: [derived.estimate_error], file: estimate_error.png}
  - {title: "track", signals: [tracker.track_state, tracker.detected], file: track.png}
  - {title: "target on the picture plane (thesis Figs 4.5-4.6): true and estimated",
     signals: [derived.true_up, tracker.est_y], x: [derived.true_right, tracker.est_x], t_from: 0.02,
     file: path.png}
  - {title: "target position on the picture plane (thesis Fig 4.6): true and estimated",
     signals: [derived.true_right, tracker.est_x, derived.true_up, tracker.est_y], t_from: 0.02,
     file: position.png}
