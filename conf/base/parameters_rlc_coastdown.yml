# Road-load coefficients from coastdowns (docs/road_load.md; seed study 3.3.1, Tables 3.4/4.2).
# One case = one modular-pipeline namespace rlc_coastdown.<case>; add a case by adding a block.
# Keys starting with "_" are shared defaults (YAML anchors), not cases.
rlc_coastdown:
  _defaults:
    select_coast_segments: &select
      case: unnamed
      min_speed_kmh: 5.0            # coasting above this CAN speed, km/h
      max_steering_angle_deg: 1.0   # Table 4.2 ID 1: |steering wheel angle| limit, deg
      exclude_brake: true           # drop samples with the brake pedal pressed
      suspension_level: null        # very_low | low | medium | high | null (= any)
      drive_mode: null              # range | normal | sport | sport_plus | null (= any)
      min_segment_s: 3.0            # shortest raw coasting run kept, s
    smooth: &smooth
      spec: {method: ema, alpha: 0.05}   # Table 4.2 ID 3: EMA0.05 (per 10 Hz sample; rescaled to the data's rate)
      edge_pad_s: 10.0              # point-reflection padding of each segment end before filtering, s (0 = seed)
    choose_speed_signal: &choose
      speed_signal: gnss_pitch_corrected # Table 4.2 ID 2: can_raw | can_pitch_corrected | gnss_raw | gnss_pitch_corrected
      fallback: true                # no GNSS -> CAN; no pitch -> GNSS-altitude grade -> uncorrected (noted)
      pitch_bias: estimate_offset   # IMU mounting bias vs the GNSS-altitude grade: estimate_offset | estimate_offset_and_gain | none
      altitude_window_m: 200.0      # road length of the altitude-slope regression, m
    trim_segments: &trim
      trim_s: 5.0                   # Table 4.2 ID 6: cut from both ends of each segment, s
      min_duration_s: 2.0           # segments shorter than this after trimming are dropped, s
    filter_by_derivative: &derivative
      derivative_min_kmh_per_s: -3.0  # Table 4.2 ID 4: seed -0.3 km/h per sample at 10 Hz
      derivative_max_kmh_per_s: 0.0   # Table 4.2 ID 5: seed 0 km/h per sample
    bin_by_speed: &bins
      bin_width_kmh: 6.0            # Table 4.2 ID 7 "bucket size" 6 (the seed's bins are 6 km/h wide)
      min_bin_coverage: 0.9         # a sub-segment must span >= 90 % of its bin
    compute_force: &force
      rotating_mass: vehicle        # vehicle (vehicle.yml, else WLTP allowance) | wltp
    fit_road_load: &fit
      speed_range_kmh: [15.0, 160.0]  # fit range (seed: the lab range, Table 5.1), km/h
      outlier_threshold_std: null   # Table 4.2 ID 8: None (keep all bins)
      weighting: none               # none (= seed: every bin counts once) | duration
      nonnegative: true             # bound f0, f1, f2 >= 0
      min_points: 5                 # fewest speed bins accepted for a fit (>= 3)
    estimate_uncertainty: &uncertainty
      n_resamples: 200              # bootstrap replicates over segments (0 = skip)
      confidence: 0.9               # 90 % percentile interval -> ci90
      seed: 0

  very_low:
    select_coast_segments: {<<: *select, case: very_low, suspension_level: very_low}
    smooth: *smooth
    choose_speed_signal: *choose
    trim_segments: *trim
    filter_by_derivative: *derivative
    bin_by_speed: *bins
    compute_force: *force
    fit_road_load: *fit
    estimate_uncertainty: *uncertainty
  low:
    select_coast_segments: {<<: *select, case: low, suspension_level: low}
    smooth: *smooth
    choose_speed_signal: *choose
    trim_segments: *trim
    filter_by_derivative: *derivative
    bin_by_speed: *bins
    compute_force: *force
    fit_road_load: *fit
    estimate_uncertainty: *uncertainty
  medium:
    select_coast_segments: {<<: *select, case: medium, suspension_level: medium}
    smooth: *smooth
    choose_speed_signal: *choose
    trim_segments: *trim
    filter_by_derivative: *derivative
    bin_by_speed: *bins
    compute_force: *force
    fit_road_load: *fit
    estimate_uncertainty: *uncertainty
  normal:                           # drive mode normal: auto-levelling medium/low, IMU drives
    select_coast_segments: {<<: *select, case: normal, drive_mode: normal}
    smooth: *smooth
    choose_speed_signal: *choose
    trim_segments: *trim
    filter_by_derivative: *derivative
    bin_by_speed: *bins
    compute_force: *force
    fit_road_load: *fit
    estimate_uncertainty: *uncertainty

# Compound models (seed 5.1.3): built only when both cases exist above.
rlc_coastdown_compound:
  compound_normal:
    merge_cases:
      case: compound_normal
      low_speed_case: medium        # used below the switch speed
      high_speed_case: low          # used at and above it
      switch_speed_kmh: 65.0        # normal mode lowers medium -> low above 65 km/h
    fit_road_load: *fit
    estimate_uncertainty: *uncertainty
