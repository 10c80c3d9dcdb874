# Road-load coefficients from constant-speed driving (docs/road_load.md; seed 3.3.1, Tables 3.5/4.4).
# How to estimate, not which cases exist: the cases come from the campaign (docs/cases.md):
# rlc_constant_speed.<level> for every suspension level and fixed_level (level not logged), and
# all_levels (every level pooled, the seed's Table 5.8). A case without constant-speed driving
# finishes as "not estimated" with its reason.
#   defaults:   one block per stage of the chain, used by every case
#   overrides:  optional, per case, only what differs
rlc_constant_speed:
  defaults:
    select_constant_speed_segments:
      speed_band_kmh: 1.0           # Table 4.4 ID 1: max - min of the speed within a segment, km/h
      min_mean_speed_kmh: 2.0       # Table 4.4 ID 2, km/h
      max_steering_angle_deg: 10.0  # Table 4.4 ID 3, deg (zero-offset corrected angle)
      max_lateral_acceleration_mps2: 0.5  # |v^2 x curvature of the GNSS track| limit, m/s^2 (null = not
                                    # filtered): cornering drag ~(m a_y)^2 / C_alpha is ~5 N on 2.4 t at
                                    # 0.5 m/s^2, ~20 N at 1 m/s^2. The steering limit above does not grow
                                    # stricter with speed: 10 deg of steering wheel is ~5 m/s^2 at 130 km/h
      lateral_acceleration_drives: all  # where the track limit applies: all (every drive with positions;
                                    # the steering limit still applies too) | without_steering (only
                                    # drives that log no angle, as rlc_coastdown does)
      curvature_window_m: 100.0     # road length of the track curvature (three points), m
      max_excursion_s: 1.0          # s; a shorter excursion beyond the limit does not split a run
      min_duration_s: 8.0           # Table 4.4 ID 4: seed 80 samples at 10 Hz
      exclude_brake: true
      suspension_level: null        # set by the case (a level, "none" = not logged, null = any)
      drive_mode: null              # null = any
      min_time_since_drive_start_s: 0.0  # warm-up: leave out samples earlier in their drive, s
                                       # (0 = keep all; 1800 = ISO 28580's 30 min tyre warm-up)
    smooth:
      spec: {method: moving_average, window: 80}   # Table 4.4 ID 5: MA80 (10 Hz samples = 8 s)
      edge_pad_s: 10.0              # point-reflection padding of each segment end before filtering, s (0 = seed)
    correct_pitch:
      enabled: true
      fallback: true                # no pitch -> GNSS-altitude grade -> uncorrected (noted)
      pitch_bias: estimate_offset   # estimate_offset | estimate_offset_and_gain | none
      pitch_bias_fit: altitude_profile  # against what: altitude_profile (the altitude the pitch implies over
                                    # the driven distance, fitted to the GNSS altitude) | grade_window (the
                                    # pitch against the altitude slope over altitude_window_m: off where the
                                    # grade changes within the window or a segment is shorter than it)
      pitch_bias_min_road_m: 200.0  # altitude_profile: fewest metres of road behind a drive's bias (0.3 m of
                                    # GNSS altitude noise over 200 m is ~0.03 deg, ~13 N on 2.5 t); less: the
                                    # drive's grade comes from GNSS altitude instead of the pitch, noted
      altitude_window_m: 200.0
      without_grade_source: exclude # a drive with no IMU pitch, no GNSS altitude and not declared road_grade: flat in drives.yml: exclude its segments | keep (= seed, uncorrected)
    trim_segments:
      trim_s: 4.0                   # Table 4.4 ID 6, s
      min_duration_s: 5.0           # shortest segment kept after trimming, s
    compute_traction_force:
      inertia_correction: true      # subtract (m + m_rot) dv/dt of the segment (false = seed)
      torque_zero: neutral_median   # torque zero offset from the drive's neutral samples | none (= seed)
      gearbox_efficiency: 0.98      # ASSUMED load-dependent (mesh) efficiency of the reducer (1.0 = seed)
      gearbox_drag_torque_nm: 0.3   # ASSUMED spin loss at the motor shaft, N m (~190 W at 6000 rpm; 0 = seed)
      torque_gain: calibration      # divide the torque by the campaign's power calibration (the torque
                                    # signal's gain from the battery power, docs/efficiency_map.md) | none (= seed)
      wheel_speed_scale:            # a calibration on a motor speed derived from the vehicle speed holds the
        min_speed_kmh: 20.0         # wheel-speed bias too: divided by median(CAN / GNSS speed) over the case's
        min_samples: 600            # samples above this speed (km/h), from at least this many samples, and
        max_deviation: 0.05         # only within this of 1 (beyond: a unit error; the calibration is not used)
    aggregate_segments:
      speed_signal: gnss            # gnss (no rolling-radius bias; CAN where missing) | can
      pair_opposite_directions: true  # average out-and-back segments at one speed (wind cancels); false = seed
      pair_speed_tolerance_kmh: 2.0   # speeds of a pair differ by at most this, km/h
      pair_min_heading_difference_deg: 90.0  # "opposite": GNSS headings at least this far apart, deg
    fit_road_load:
      speed_range_kmh: [15.0, 160.0]
      robust: huber                 # huber (drafting, gusts weigh less) | none (= seed: least squares with the outlier cut below)
      huber_k: 1.345                # Huber threshold in robust standard deviations of the residuals
      outlier_threshold_std: null   # Table 4.4 ID 7 (seed 1.0, std of the residuals); robust: none only
      weighting: duration           # duration (a point weighs its samples) | none (= seed)
      nonnegative: true
      min_points: 5
      prior:                        # physical anchors (robust_quadratic); the data decide where they span the speeds
        f2: aero                    # aero: 0.5 rho c_w A from vehicle.yml's drag_coefficient, frontal_area_m2 | none
        f2_rel_std: 0.25            # standard deviation of the f2 prior, fraction of it (cooling flow, wheels, yaw)
        air_density_kg_m3: 1.20     # ASSUMED air density for the prior (20 degC, 100 kPa; winter ~1.27)
        f1_n_per_kmh: 0.0           # f1 prior mean, N/(km/h): the speed dependence of rolling resistance is small
        f1_std_n_per_kmh: 1.0       # its standard deviation, N/(km/h) (weak)
    estimate_uncertainty:
      n_resamples: 200
      confidence: 0.9
      seed: 0
    reference_conditions:           # as rlc_coastdown (docs/road_load_reference_conditions.md)
      standard: gtr15               # gtr15 (20 degC, 100 kPa) | sae_j2263 (20 degC, 98.21 kPa)
      k0_per_k: 0.0086              # GTR 15 default rolling-resistance temperature factor, 1/K (ASSUMED)
      wind_source: auto             # auto | anemometer | drives_yml | none
      wind_without_heading: expectation  # drives.yml wind on runs without a GNSS heading: its expectation over
                                    # road directions, E[u^2] = E[c^2] = w^2/2 (ASSUMED, noted) | none
      crosswind_correction: true    # also remove the crosswind's drag rise 3.6^2 f2 (k + 1/2) E[c^2] from f0
                                    # (beyond GTR 15; c from the wind source above), false = GTR 15 only
      yaw_drag_per_rad2: 3.0        # ASSUMED k of c_d(yaw) = c_d0 (1 + k yaw^2), 1/rad^2, where vehicle.yml
                                    # has none: +9 % at 10 deg (low-drag saloons rise up to ~10 % at small
                                    # yaw, Windsor 2014); a wind-tunnel value goes in vehicle.yml
      plausibility:
        standard: sae_j2263
        window_fraction: 0.10
        window_lb: null
        speeds_kmh: [50.0, 100.0]
        vehicle_types: null
        min_comparable: 5
  overrides: {}
