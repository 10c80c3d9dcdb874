# Ingestion pipeline (docs/ingestion.md). Units in the key names or comments.
ingestion:
  recordings:
    on_unreadable: skip        # skip: log the error, report the drive, go on | raise: stop
  imu:
    # columns an imu/<drive>.csv must have (time: Unix s on the IMU clock)
    required_columns: [time, speed_gnss, pitch, altitude, latitude, longitude, accel_x]
  clock:                       # CAN <-> IMU offset by cross-correlating the speeds
    max_offset_s: 10.0         # search window +- (s)
    grid_step_s: 0.02          # correlation lattice (s); a parabola refines below it
    min_correlation: 0.9       # refuse to align below this Pearson r of the aligned speeds
    min_speed_std_kmh: 1.0     # refuse when the speed varies less (standstill), km/h
    min_overlap_s: 30.0        # refuse when CAN and IMU overlap less (s)
    # how much the CAN vehicle_speed lags the GNSS speed for the same motion (ESP wheel-speed
    # filtering), s. The correlation measures clock offset minus this latency; it is added back.
    # 0.03 s: the sample campaign's speed sensor model (a typical ESP delay). Set it to your
    # vehicle's value (0 if unknown: the offset then includes the latency).
    can_speed_latency_s: 0.03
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
