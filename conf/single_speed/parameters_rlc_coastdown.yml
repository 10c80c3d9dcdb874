# Run environment for a single-speed vehicle with one suspension level (the bundled
# compact_bev_1gear preset): `kedro run --env single_speed --params raw_dir=...`.
# Environments replace whole top-level keys, so each section is complete here.
rlc_coastdown:
  _defaults:
    select_coast_segments:
      case: unnamed
      min_speed_kmh: 5.0
      max_steering_angle_deg: 1.0
      exclude_brake: true
      suspension_level: null
      drive_mode: null
      min_segment_s: 3.0
    smooth:
      spec:
        method: ema
        alpha: 0.05
      edge_pad_s: 10.0
    choose_speed_signal:
      speed_signal: gnss_pitch_corrected
      fallback: true
      pitch_bias: estimate_offset
      altitude_window_m: 200.0
    trim_segments:
      trim_s: 5.0
      min_duration_s: 2.0
    filter_by_derivative:
      derivative_min_kmh_per_s: -3.0
      derivative_max_kmh_per_s: 0.0
    bin_by_speed:
      bin_width_kmh: 6.0
      min_bin_coverage: 0.9
    compute_force:
      rotating_mass: vehicle
    fit_road_load:
      speed_range_kmh:
      - 15.0
      - 160.0
      outlier_threshold_std: null
      weighting: none
      nonnegative: true
      min_points: 5
    estimate_uncertainty:
      n_resamples: 200
      confidence: 0.9
      seed: 0
  medium:
    select_coast_segments:
      min_speed_kmh: 5.0
      max_steering_angle_deg: 1.0
      exclude_brake: true
      drive_mode: null
      min_segment_s: 3.0
      case: medium
      suspension_level: medium
    smooth:
      spec:
        method: ema
        alpha: 0.05
      edge_pad_s: 10.0
    choose_speed_signal:
      speed_signal: gnss_pitch_corrected
      fallback: true
      pitch_bias: estimate_offset
      altitude_window_m: 200.0
    trim_segments:
      trim_s: 5.0
      min_duration_s: 2.0
    filter_by_derivative:
      derivative_min_kmh_per_s: -3.0
      derivative_max_kmh_per_s: 0.0
    bin_by_speed:
      bin_width_kmh: 6.0
      min_bin_coverage: 0.9
    compute_force:
      rotating_mass: vehicle
    fit_road_load:
      speed_range_kmh:
      - 15.0
      - 160.0
      outlier_threshold_std: null
      weighting: none
      nonnegative: true
      min_points: 5
    estimate_uncertainty:
      n_resamples: 200
      confidence: 0.9
      seed: 0
rlc_coastdown_compound: {}
