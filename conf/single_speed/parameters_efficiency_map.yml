# Run environment for a single-speed vehicle with one suspension level (the bundled
# compact_bev_1gear preset): `kedro run --env single_speed --params raw_dir=...`.
# Environments replace whole top-level keys, so each section is complete here.
efficiency_map:
  _select:
    gear: 1
    direction: motoring
    soc_min_pct: 10
    soc_max_pct: 90
    min_torque_nm: 5.0
    min_motor_speed_rpm: 300.0
    exclude_around_shift_s: 1.0
    min_segment_samples: 5
    missing_gear: skip
    sign_check:
      min_abs_power_w: 5000.0
      min_samples: 50
      min_agreement: 0.5
  _smooth:
    spec:
      method: ema
      alpha: 0.8
    columns: all
  _compute:
    aux_power_missing: zero
  _limits:
    eta_min: 0.4
    eta_max: 1.0
  _normalise:
    scale: vehicle
  _plane:
    spec:
      method: idw
      power: 0.8
      neighbours: 20
      min_distance: 0.001
  _grid:
    speed_step_rpm: 250.0
    torque_step_nm: 5.0
    speed_range_rpm: null
    torque_range_nm: null
    min_samples_per_cell: 5
    node_estimate: plane
    plane_min_spread_steps: 0.15
  _compare:
    max_distance_norm: null
    min_samples: 10
    aggregate: plane
    max_extrapolation: 0.25
  _coverage:
    speed_step_rpm: 500.0
    torque_step_nm: 20.0
    min_samples_per_cell: 20
    reach_quantiles:
    - 0.005
    - 0.995
    envelope_quantile: 0.99
  _figures:
    max_points: 20000
  gear1_motoring:
    select_gear_samples:
      soc_min_pct: 10
      soc_max_pct: 90
      min_torque_nm: 5.0
      min_motor_speed_rpm: 300.0
      exclude_around_shift_s: 1.0
      min_segment_samples: 5
      missing_gear: skip
      sign_check:
        min_abs_power_w: 5000.0
        min_samples: 50
        min_agreement: 0.5
      gear: 1
      direction: motoring
    smooth:
      spec:
        method: ema
        alpha: 0.8
      columns: all
    compute_efficiency:
      aux_power_missing: zero
    limit_efficiency:
      eta_min: 0.4
      eta_max: 1.0
    normalise_operating_points:
      scale: vehicle
    smooth_operating_plane:
      spec:
        method: idw
        power: 0.8
        neighbours: 20
        min_distance: 0.001
    build_high_fidelity_grid:
      speed_step_rpm: 250.0
      torque_step_nm: 5.0
      speed_range_rpm: null
      torque_range_nm: null
      min_samples_per_cell: 5
      node_estimate: plane
      plane_min_spread_steps: 0.15
    compare_with_reference:
      max_distance_norm: null
      min_samples: 10
      aggregate: plane
      max_extrapolation: 0.25
    coverage_map:
      speed_step_rpm: 500.0
      torque_step_nm: 20.0
      min_samples_per_cell: 20
      reach_quantiles:
      - 0.005
      - 0.995
      envelope_quantile: 0.99
    figures:
      max_points: 20000
  gear1_regen:
    select_gear_samples:
      soc_min_pct: 10
      soc_max_pct: 90
      min_torque_nm: 5.0
      min_motor_speed_rpm: 300.0
      exclude_around_shift_s: 1.0
      min_segment_samples: 5
      missing_gear: skip
      sign_check:
        min_abs_power_w: 5000.0
        min_samples: 50
        min_agreement: 0.5
      gear: 1
      direction: regen
    smooth:
      spec:
        method: ema
        alpha: 0.8
      columns: all
    compute_efficiency:
      aux_power_missing: zero
    limit_efficiency:
      eta_min: 0.4
      eta_max: 1.0
    normalise_operating_points:
      scale: vehicle
    smooth_operating_plane:
      spec:
        method: idw
        power: 0.8
        neighbours: 20
        min_distance: 0.001
    build_high_fidelity_grid:
      speed_step_rpm: 250.0
      torque_step_nm: 5.0
      speed_range_rpm: null
      torque_range_nm: null
      min_samples_per_cell: 5
      node_estimate: plane
      plane_min_spread_steps: 0.15
    compare_with_reference:
      max_distance_norm: null
      min_samples: 10
      aggregate: plane
      max_extrapolation: 0.25
    coverage_map:
      speed_step_rpm: 500.0
      torque_step_nm: 20.0
      min_samples_per_cell: 20
      reach_quantiles:
      - 0.005
      - 0.995
      envelope_quantile: 0.99
    figures:
      max_points: 20000
