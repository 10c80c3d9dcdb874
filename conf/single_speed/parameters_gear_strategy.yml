# Run environment for a single-speed vehicle with one suspension level (the bundled
# compact_bev_1gear preset): `kedro run --env single_speed --params raw_dir=...`.
# Environments replace whole top-level keys, so each section is complete here.
gear_strategy:
  _defaults:
    extract_shift_events:
      state_method: interruption
      interruption_search_s: 1.0
      interruption_min_drop: 0.5
      ramp_tolerance_nm: 2.0
      ramp_min_step: 0.05
      pre_shift_s: 0.4
      speed_pre_shift_s: 0.2
      guard_s: 0.5
      min_speed_kmh: 3.0
      brake_window_s: 1.0
      coast_pedal_pct: 2.0
      kickdown_pedal_pct: 80.0
      upshift_from_gear: 1
    smooth:
      smoothing:
        method: none
    normalise_events:
      features:
      - vehicle_speed_kmh
      - motor_torque_nm
      - mechanical_power_w
      - accelerator_pedal_pct
      min_upshift_events: 10
    remove_outliers:
      epsilon: 0.05
      min_samples: 4
      features: null
      min_core_share: 0.8
    merge_close_points:
      threshold: 0.005
    cluster_medoids:
      n_clusters: 5
      domains:
      - motor_torque_nm
      - mechanical_power_w
      - accelerator_pedal_pct
      random_state: 0
      n_init: 10
    fit_boundary_spline:
      order: 1
      n_knots: 4
      fit_emphasis: 0.3
      anchor_ends: true
      knot_placement: quantile
      n_boundary_points: 50
    estimate_downshift_rule:
      mad_threshold: 3.5
      min_free_deceleration_events: 3
      min_braking_events: 2
    metrics:
      n_points: 100
      n_levels: 200
      clip_to_common_range: true
    gear_domains:
      speed_bin_kmh: 5.0
      torque_bin_nm: 20.0
      min_samples: 5
  normal:
    extract_shift_events:
      state_method: interruption
      interruption_search_s: 1.0
      interruption_min_drop: 0.5
      ramp_tolerance_nm: 2.0
      ramp_min_step: 0.05
      pre_shift_s: 0.4
      speed_pre_shift_s: 0.2
      guard_s: 0.5
      min_speed_kmh: 3.0
      brake_window_s: 1.0
      coast_pedal_pct: 2.0
      kickdown_pedal_pct: 80.0
      upshift_from_gear: 1
    smooth:
      smoothing:
        method: none
    normalise_events:
      features:
      - vehicle_speed_kmh
      - motor_torque_nm
      - mechanical_power_w
      - accelerator_pedal_pct
      min_upshift_events: 10
    remove_outliers:
      epsilon: 0.05
      min_samples: 4
      features: null
      min_core_share: 0.8
    merge_close_points:
      threshold: 0.005
    cluster_medoids:
      n_clusters: 5
      domains:
      - motor_torque_nm
      - mechanical_power_w
      - accelerator_pedal_pct
      random_state: 0
      n_init: 10
    fit_boundary_spline:
      order: 1
      n_knots: 4
      fit_emphasis: 0.3
      anchor_ends: true
      knot_placement: quantile
      n_boundary_points: 50
    estimate_downshift_rule:
      mad_threshold: 3.5
      min_free_deceleration_events: 3
      min_braking_events: 2
    metrics:
      n_points: 100
      n_levels: 200
      clip_to_common_range: true
    gear_domains:
      speed_bin_kmh: 5.0
      torque_bin_nm: 20.0
      min_samples: 5
    select_mode_drives:
      drive_mode: normal
      drives: null
      moving_speed_kmh: 5.0
      hold_share: 0.98
