# Run environment for a single-speed vehicle with one suspension level (the bundled
# compact_bev_1gear preset): `kedro run --env single_speed --params raw_dir=...`.
# Environments replace whole top-level keys, so each section is complete here.
cycle_simulation:
  cycles: all
  simulation:
    regeneration:
      enabled: false
      max_torque_nm: null
      max_power_w: 150000.0
      min_speed_kmh: 5.0
    aux_power_w: 0.0
    idle_power_w: 0.0
    gearbox_efficiency: 1.0
    gearbox_drag_nm: 0.0
    gearbox_drag_nm_per_krpm: 0.0
    rotor_inertia_kgm2: 0.0
    min_efficiency: 0.05
    outside_map_fallback: constant_loss
    fallback_hysteresis_kmh: 5.0
  estimated_inputs:
    road_load_dataset: rlc_coastdown.{case}.road_load
    efficiency_map_dataset: efficiency_map.{case}.efficiency_map
    efficiency_map_cases: null
    shift_boundary_dataset: gear_strategy.{mode}.shift_boundary
    downshift_rule_dataset: gear_strategy.{mode}.downshift_rule
  runs:
    normal:
      drive_mode: normal
      road_load: medium
      reference_road_load: medium
      shift_strategy: normal
  parameter_sets:
    reference:
      road_load: reference
      efficiency_map: reference
      shift_strategy: reference
    estimated:
      road_load: estimated
      efficiency_map: estimated
      shift_strategy: estimated
    estimated_road_load_only:
      road_load: estimated
      efficiency_map: reference
      shift_strategy: reference
    estimated_efficiency_map_only:
      road_load: reference
      efficiency_map: estimated
      shift_strategy: reference
    estimated_shift_strategy_only:
      road_load: reference
      efficiency_map: reference
      shift_strategy: estimated
  variation_sets:
    all: estimated
    road_load: estimated_road_load_only
    efficiency_map: estimated_efficiency_map_only
    shift_strategy: estimated_shift_strategy_only
  replay:
    enabled: true
    regeneration:
      enabled: true
      max_torque_nm: null
      max_power_w: 150000.0
      min_speed_kmh: 5.0
    aux_power_w: 0.0
    idle_power_w: estimate
    idle_max_abs_torque_nm: 2.0
    drivetrain_loss: estimate
    drivetrain_loss_fit:
      cross_validate: true
      min_speed_kmh: 10.0
      max_abs_accel_mps2: 2.0
      shift_guard_intervals: 10
      f_scale_nm: 2.0
      min_intervals: 200
      max_efficiency_loss: 0.1
    gearbox_efficiency: null
    gearbox_drag_nm: null
    gearbox_drag_nm_per_krpm: null
    rotor_inertia_kgm2: null
    drive_mode_runs:
      normal: normal
    default_run: normal
    road_load_by_suspension:
      medium: medium
    smoothing:
      method: none
    grade_source: altitude
    altitude_smoothing:
      method: savgol
      window: 51
      polyorder: 2
    grade_min_speed_kmh: 5.0
    max_abs_grade: 0.3
    use_measured_neutral: true
    use_measured_brake: true
    min_valid_samples: 50
    min_distance_km: 0.5
    runs: {}
  figures:
    cycles:
    - ftm_rural
    - ftm_city
    - ftm_highway
    - ftp75
    - hwfet
    - wltc_class3b
    - wltc_class3b_city
    parameter_sets:
    - reference
    - estimated
