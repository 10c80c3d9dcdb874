# Run environment for a single-speed vehicle with one suspension level (the bundled
# compact_bev_1gear preset): `kedro run --env single_speed --params raw_dir=...`.
# Environments replace whole top-level keys, so each section is complete here.
rlc_constant_speed:
  medium:
    select_constant_speed_segments:
      speed_band_kmh: 1.0
      min_mean_speed_kmh: 2.0
      max_steering_angle_deg: 10.0
      min_duration_s: 8.0
      exclude_brake: true
      drive_mode: null
      case: medium
      suspension_level: medium
    smooth:
      spec:
        method: moving_average
        window: 80
      edge_pad_s: 10.0
    correct_pitch:
      enabled: true
      fallback: true
      pitch_bias: estimate_offset
      altitude_window_m: 200.0
    trim_segments:
      trim_s: 4.0
      min_duration_s: 5.0
    compute_traction_force:
      inertia_correction: true
      torque_zero: neutral_median
      gearbox_efficiency: 0.98
      gearbox_drag_torque_nm: 0.3
    aggregate_segments:
      speed_signal: gnss
      pair_opposite_directions: true
      pair_speed_tolerance_kmh: 2.0
      pair_min_heading_difference_deg: 90.0
    fit_road_load:
      speed_range_kmh:
      - 15.0
      - 160.0
      outlier_threshold_std: 1.0
      weighting: duration
      nonnegative: true
      min_points: 5
    estimate_uncertainty:
      n_resamples: 200
      confidence: 0.9
      seed: 0
