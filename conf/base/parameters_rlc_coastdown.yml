# Road-load coefficients from coastdowns (docs/road_load.md; seed study 3.3.1, Tables 3.4/4.2).
# How to estimate, not which cases exist: the cases come from the campaign (docs/cases.md):
# rlc_coastdown.<level> for every suspension level and fixed_level (level not logged), and
# rlc_coastdown.compound_<mode> per drive mode (auto-levelling: per speed band the level the
# mode uses). A case without coastdowns finishes as "not estimated" with its reason.
#   defaults:   one block per stage of the chain, used by every case
#   overrides:  optional, per case, only what differs, e.g.
#               overrides: {low: {select_coast_segments: {max_steering_angle_deg: 2.0}}}
rlc_coastdown:
  defaults:
    select_coast_segments:
      min_speed_kmh: 5.0            # coasting above this CAN speed, km/h
      max_steering_angle_deg: 1.0   # Table 4.2 ID 1: |steering wheel angle| limit, deg (on the
                                    # zero-offset corrected, lightly smoothed angle)
      max_lateral_acceleration_mps2: 0.3  # drives that log no steering angle: |v^2 x curvature of the
                                    # GNSS track| limit, m/s^2 (~1 deg of steering wheel at
                                    # 100 km/h; cornering drag ~2 N on 2.5 t); null = not filtered
      lateral_acceleration_drives: without_steering  # the coasts' 1 deg steering limit is strict
                                    # already (~0.3 m/s^2 at 100 km/h) | all
      curvature_window_m: 100.0     # road length of the track curvature (three points), m
      max_excursion_s: 1.0          # s; a shorter excursion beyond the limit does not split a run
      exclude_brake: true           # drop samples with the brake pedal pressed
      suspension_level: null        # set by the case (a level, "none" = not logged, null = any)
      drive_mode: null              # null = any
      min_segment_s: 3.0            # shortest raw coasting run kept, s
      leg_standstill_kmh: 2.0       # CAN speed at or below this is a standstill: it ends a leg
                                    # (out-and-back coastdowns turn round there), km/h
      min_time_since_drive_start_s: 0.0  # warm-up: leave out samples earlier in their drive, s
                                       # (0 = keep all; 1800 = ISO 28580's 30 min tyre warm-up)
    smooth:
      spec: {method: ema, alpha: 0.05}   # Table 4.2 ID 3: EMA0.05 (per 10 Hz sample; rescaled to the data's rate)
      edge_pad_s: 10.0              # point-reflection padding of each segment end before filtering, s (0 = seed)
    choose_speed_signal:
      speed_signal: gnss_pitch_corrected # Table 4.2 ID 2: can_raw | can_pitch_corrected | gnss_raw | gnss_pitch_corrected
      fallback: true                # no GNSS -> CAN; no pitch -> GNSS-altitude grade -> uncorrected (noted)
      pitch_bias: estimate_offset   # IMU mounting bias vs the GNSS-altitude grade: estimate_offset | estimate_offset_and_gain | none
      pitch_bias_fit: altitude_profile  # against what: altitude_profile (the altitude the pitch implies over
                                    # the driven distance, fitted to the GNSS altitude) | grade_window (the
                                    # pitch against the altitude slope over altitude_window_m: off where the
                                    # grade changes within the window or a segment is shorter than it)
      pitch_bias_min_road_m: 200.0  # altitude_profile: fewest metres of road behind a drive's bias (0.3 m of
                                    # GNSS altitude noise over 200 m is ~0.03 deg, ~13 N on 2.5 t); less: the
                                    # drive's grade comes from GNSS altitude instead of the pitch, noted
      altitude_window_m: 200.0      # road length of the altitude-slope regression, m
    trim_segments:
      trim_s: 5.0                   # Table 4.2 ID 6: cut from both ends of each segment, s
      min_duration_s: 2.0           # segments shorter than this after trimming are dropped, s
    filter_by_derivative:
      derivative_min_kmh_per_s: -3.0  # Table 4.2 ID 4: seed -0.3 km/h per sample at 10 Hz
      derivative_max_kmh_per_s: 0.0   # Table 4.2 ID 5: seed 0 km/h per sample
    bin_by_speed:
      transform: speed_bins         # speed_bins (= seed) | coastdown_time (GTR 15: dt from v+5 to v-5 km/h)
      bin_width_kmh: 6.0            # Table 4.2 ID 7 "bucket size" 6 (the seed's bins are 6 km/h wide)
      min_bin_coverage: 0.9         # a sub-segment must span >= 90 % of its bin
      reference_speeds_kmh: {from: 20, to: 130, step: 10}  # coastdown_time only, km/h (GTR 15; up to 150 if the runs start above 155 km/h)
      delta_v_kmh: 5.0              # coastdown_time only: half-width of the interval, km/h
    compute_force:
      rotating_mass: vehicle        # vehicle (vehicle.yml, else WLTP allowance) | wltp
    normalise_conditions:           # each segment's force to the case's mean T and p before the fit
      enabled: true                 # false = seed (drives of different days fitted as they are)
      k0_per_k: 0.0086              # rolling-resistance temperature factor, 1/K (as reference_conditions)
      fit: {speed_range_kmh: [15.0, 160.0], nonnegative: true, min_points: 5}  # fit splitting rolling / aero
      iterations: 3                 # refits of the normalised forces (the split at the mean conditions)
    remove_along_road_wind:         # each run's along-road wind linear drag 3.6^2 f2 2 v u, removed before the
                                    # direction balance (out-and-back runs cancel it only when both directions
                                    # cover the same speeds in the same wind; docs/road_load.md)
      source: drives_yml            # drives_yml (station wind on the run's GNSS heading) | none
      fit: {speed_range_kmh: [15.0, 160.0], nonnegative: true, min_points: 5}  # the plain fit giving f2
    screen_ungraded_drives:         # drives without any grade source (no IMU pitch, no GNSS altitude) in a
                                    # case that has graded drives: over the speeds both cover, compared
                                    # with the graded drives' road load (each drive's direction offset
                                    # removed); a test track follows it, a public road of unknown grade
                                    # does not (docs/road_load.md, step 10)
      enabled: true                 # false = keep every ungraded drive uncorrected (the former behaviour)
      max_grade_variation_pct: 0.2  # leave a drive out when the scatter (std) of its deviation over the common
                                    # speed bins exceeds the climbing force m g of this grade, % (0.2 % = 49 N
                                    # on 2.5 t; test tracks scatter <= 0.1 %, a public road 0.4-1 %)
      max_grade_offset_pct: 0.5     # ... or the mean of its deviation that of this grade, % (a mean grade the
                                    # directions do not balance; the graded drives' own bias is in it too)
      min_common_bins: 3            # fewer speed bins in common with the graded drives: not checked, kept (noted)
      min_contributions_per_direction: 3  # a drive's direction offset needs this many contributions each way
      min_heading_share: 0.5        # as balance_directions: headings, else the legs between standstills
    balance_directions:             # out-and-back runs: remove each drive's direction-antisymmetric
                                    # force s*(a + b v) fitted jointly with the road load
      terms: offset_and_speed       # none (= seed: plain per-bin mean) | offset (a: grade, N) |
                                    # offset_and_speed (+ b v: along-road wind, N/(km/h))
      min_contributions_per_direction: 3  # fewer speed-bin contributions in a direction: no term
      min_speed_span_kmh: 30.0      # the speed term needs both directions to span this, km/h
      speed_term_min_t: 8.0         # keep a drive's speed (wind) term only when |coef / std err| >= this
      min_heading_share: 0.5        # share of a drive's segments with a GNSS heading to use
                                    # headings; else the legs between standstills
    fit_road_load:
      speed_range_kmh: [15.0, 160.0]  # fit range (seed: the lab range, Table 5.1), km/h
      outlier_threshold_std: null   # Table 4.2 ID 8: None (keep all bins)
      weighting: none               # none (= seed: every bin counts once) | duration
      nonnegative: true             # bound f0, f1, f2 >= 0
      min_points: 5                 # fewest speed bins accepted for a fit (>= 3)
      prior:                        # physical anchors (robust_quadratic): they decide only where the bins
                                    # do not span the speeds (runs ending at 60 km/h: the curve below them)
        f2: aero                    # aero: 0.5 rho c_w A from vehicle.yml's drag_coefficient, frontal_area_m2 | none
        f2_rel_std: 0.25            # its standard deviation, fraction (wheels, cooling flow, yaw on the road)
        air_density_kg_m3: 1.20     # ASSUMED air density for the prior (20 degC, 100 kPa; winter ~1.27)
        f1_n_per_kmh: 0.0           # f1 prior mean, N/(km/h) (as rlc_constant_speed)
        f1_std_n_per_kmh: 1.0       # its standard deviation, N/(km/h): weak; the EPA coastdown targets of
                                    # the 2022 EVs have f1 0.04-1.9 N/(km/h) (5-95 %), within 2 std
    estimate_uncertainty:
      n_resamples: 200              # bootstrap replicates over segments (0 = skip)
      confidence: 0.9               # 90 % percentile interval -> ci90
      seed: 0
    reference_conditions:           # docs/road_load_reference_conditions.md
      standard: gtr15               # gtr15 (20 degC, 100 kPa) | sae_j2263 (20 degC, 98.21 kPa)
      k0_per_k: 0.0086              # GTR 15 default rolling-resistance temperature factor, 1/K
                                    # (ASSUMED for the tyres; a lab value replaces it)
      wind_source: auto             # auto | anemometer (on-board) | drives_yml (stationary) | none
      wind_without_heading: expectation  # drives.yml wind on runs without a GNSS heading: its expectation over
                                    # road directions, E[u^2] = E[c^2] = w^2/2 (ASSUMED, noted) | none
      crosswind_correction: true    # also remove the crosswind's drag rise 3.6^2 f2 (k + 1/2) E[c^2] from f0
                                    # (beyond GTR 15; c from the wind source above), false = GTR 15 only
      yaw_drag_per_rad2: 3.0        # ASSUMED k of c_d(yaw) = c_d0 (1 + k yaw^2), 1/rad^2, where vehicle.yml
                                    # has none: +9 % at 10 deg (low-drag saloons rise up to ~10 % at small
                                    # yaw, Windsor 2014); a wind-tunnel value goes in vehicle.yml
      plausibility:                 # the estimate among the EPA Test Car List MY2022 EVs
        standard: sae_j2263         # EPA targets are at 20 degC, 98.21 kPa
        window_fraction: 0.10       # comparable cars: ETW within +-10 % of test_mass_kg
        window_lb: null             # or a fixed +- window in lb (wins when set)
        speeds_kmh: [50.0, 100.0]   # forces compared, km/h
        vehicle_types: null         # null = cars and trucks; e.g. [Car]
        min_comparable: 5           # fewer comparable cars: not assessed (widen the window)
    coastdown_precision:            # GTR 15 Annex 4 4.3.1.4.2 over opposite-direction run pairs
      reference_speeds_kmh: {from: 20, to: 130, step: 10}  # km/h
      delta_v_kmh: 5.0              # km/h
      max_precision_pct: 3.0        # p_j limit, %
      min_pairs: 3
      min_heading_difference_deg: 135.0  # opposite runs: GNSS headings at least this far apart
      max_midpoint_distance_m: null      # ... over the same stretch of road: midpoints within, m (null = any)
      max_gap_s: null               # null = any time between the two runs of a pair
    merge_cases:                    # compound_<mode> cases only (the mode is set by the case)
      drive_mode: null
  overrides: {}
