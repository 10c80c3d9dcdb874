# Ingestion pipeline (docs/ingestion.md). Units in the key names or comments.
ingestion:
  recordings:
    on_unreadable: skip        # skip: leave the drive out (excluded in the report), go on | raise: stop
    # samples this far (s) from the bulk of a drive's timestamps are impossible (clock reset,
    # corrupt record): dropped and counted, the drive becomes partial
    max_time_jump_s: 3600.0
  imu:
    # columns an imu/<drive>.csv must have (time: Unix s on the IMU clock)
    required_columns: [time, speed_gnss, pitch, altitude, latitude, longitude, accel_x]
  clock:                       # CAN <-> IMU offset by cross-correlating the speeds
    max_offset_s: 10.0         # search window +- (s)
    grid_step_s: 0.02          # correlation lattice (s); a parabola refines below it
    min_correlation: 0.9       # refuse to align below this Pearson r of the aligned speeds
    min_speed_std_kmh: 1.0     # refuse when the speed varies less (standstill), km/h
    min_overlap_s: 30.0        # refuse when CAN and IMU overlap less (s)
    # The CAN speed latency is a property of the vehicle: can_speed_latency_s in vehicle.yml
    # (default 0 s: the offsets then include it).
  resample:                    # onto the 10 Hz time base (onroad.schema.SAMPLE_RATE_HZ)
    max_gap_s: 0.5             # a spacing longer than this is a dropout (s) ...
    gap_period_factor: 2.5     # ... unless shorter than this many median sample periods
    downsample: mean           # mean: average signals faster than 10 Hz per cell | interpolate
    gap_signals: [vehicle_speed, engine_rpm, rear_motor_torque, hv_battery_current, hv_battery_voltage]
    duplicate_tolerance_s: 1.0e-6   # timestamps closer than this are duplicates (s)
  derive:
    # acceleration from vehicle speed: gradient | central_difference {half_width} |
    # savgol {window, polyorder}; windows in 10 Hz samples
    acceleration: {method: savgol, window: 11, polyorder: 2}
    # steering_angle_centred_deg = steering angle - the drive's zero offset, smoothed
    steering:
      min_speed_kmh: 30.0      # only samples at/above this speed can be straight driving
      window_deg: 10.0         # samples farther than this from the median (curves) left out
      bandwidth_deg: 0.5       # kernel width of the mode search (the driver's corrections)
      min_straight_s: 20.0     # fewer samples (s): the campaign's median offset is used
      smoothing_s: 0.5         # centred moving average of the centred angle (s)
      scope: campaign          # campaign: one zero for the sensor (median of the drives') | drive
      max_drive_deviation_deg: 1.0  # campaign scope: a drive this far off keeps its own (re-zeroed sensor), deg
    # the logged signals against each other (docs/ingestion.md "Unit checks"): the CAN speed vs
    # the speed from motor speed, gear ratio and wheel radius and vs the GNSS speed; the torque's
    # and the battery power's sign while speeding up, the battery power's size; the ambient
    # signals' range. A named mix-up (mph, m/s, knots, rad/s, an inverted sign, hPa, kelvin)
    # removes what it invalidates: a CAN speed the drive, else that signal.
    unit_checks:
      enabled: true
      min_speed_kmh: 20.0      # samples of the speed ratios: either speed above this, km/h
      min_samples: 100         # fewer qualifying 10 Hz samples: not checked
      consistent_within: 0.10  # |ratio - 1| up to this is consistent (tyre radius, speedometer, slip)
      mixup_within: 0.05       # a ratio this close (relative) to a unit factor names the mix-up
      min_acceleration_mps2: 1.0  # sign checks: samples speeding up faster (torque, battery power > 0), m/s^2
      min_traction_power_w: 20000.0  # battery size check: samples with mechanical power above this, W
      power_ratio_range: [0.9, 1.6]  # (battery - logged aux) / mechanical power outside this: reported
      aux_power_range_w: [20.0, 20000.0]  # what EV auxiliaries draw, W: never reaching 20 W = kW read as W
      min_drives_to_propagate: 2  # a drive a check cannot run on (short) takes the finding all
                               # (at least this many) checked drives of its source (one map) share
