# The physics-based sample campaign generator (docs/sample_campaign.md).
# `kedro run --pipeline=sample_data` writes `campaign_dir` (raw-data contract) and, outside it,
# the ground truth `truth_dir`. Deterministic from `seed`; `scale` multiplies the driving
# (1.0 = the CI campaign of ~2.5 h; ~17 gives the seed study's ~40 h). Every `difficulty`
# parameter is a fixed value, a [lo, hi] range drawn per seed, {abs: [lo, hi]} (a magnitude with
# a random sign) or {choices: [...], weights: [...]}.
sample_data:
  preset: taycan_2gear
  seed: 0
  scale: 1.0
  variant: null                 # e.g. no_coastdowns, one_level_one_mode+no_steering (onroad.sample.variants)
  overrides: {}                 # deep-merged into the preset, e.g. {difficulty: {sensors: {steering_offset_deg: 1.0}}}
  overwrite: false              # refuse to write over an existing campaign unless true
  campaign_dir: data/01_raw/sample_campaign
  truth_dir: data/01_raw/sample_truth
  progress: true
  presets:
    # ---------------------------------------------------------------- two-gear (seed Table 3.1)
    taycan_2gear:
      vehicle:
        name: Two-gear rear-wheel-drive BEV (sample, seed study Table 3.1)
        mass_kg: 2282                 # curb mass
        test_load_kg: 150             # driver + logging equipment
        wheel_radius_m: 0.358         # true dynamic rolling radius
        gear_ratios: [15.56, 8.16]    # overall motor-to-wheel ratios
        driven_axles: 1
        frontal_area_m2: 2.33
        drag_coefficient: 0.22
        rotating_mass_kg: 81.0        # TRUE equivalent mass of wheels + driveline (neutral);
                                      # WLTP allowance 0.03*(2282+25) = 69.2 kg
        rotor_inertia_kgm2: 0.012     # motor rotor, adds J*i^2/r^2 in gear
        write_rotating_mass: false    # vehicle.yml gets null (pipelines use the WLTP allowance)
        gear_shift_min_interval_s: 2.0
        wheelbase_m: 2.90
        steering_ratio: 15.0          # steering-wheel angle / road-wheel angle
      # TRUE road load per suspension level at the reference conditions: neutral gear, warm
      # tyres, 20 degC, 100 kPa, still air, the nominal test mass (vehicle.yml test_mass_kg)
      road_load:
        very_low: {f0: 171.0, f1: 0.060, f2: 0.02385}
        low: {f0: 178.0, f1: 0.090, f2: 0.02455}
        medium: {f0: 184.0, f1: 0.170, f2: 0.02590}
        high: {f0: 191.0, f1: 0.290, f2: 0.02735}
      levelling: {below: medium, above: low}   # auto-levelling (suspension: auto); speeds in difficulty.levelling
      ambient: &ambient
        tyre_warmup_f0_excess: 0.05   # cold tyres: f0 is 5 % higher at the drive start ...
        tyre_warmup_tau_s: 600.0      # ... decaying with this time constant
      reference:                      # lab-like deviations of reference/road_load.yml
        lab_sigma_rel: {f0: 0.03, f1: 0.30, f2: 0.015}
        certificate: {f0: 192.4, f1: 1.200, f2: 0.01976, v_min_kmh: 15, v_max_kmh: 160}
        epa: {f0: 169.7, f1: 1.200, f2: 0.02240, v_min_kmh: 15, v_max_kmh: 160}
        v_range_kmh: {very_low: [15, 160], low: [15, 160], medium: [15, 160], high: [15, 95],
                      normal: [15, 160]}
        efficiency_noise_pct_points: 0.3
        efficiency_grid: {speed_step_rpm: 500, torque_step_nm: 20, torque_min_nm: 10}
      motor:
        max_torque_nm: 357
        max_power_kw: 190
        max_speed_rpm: 16000
        regen_max_torque_nm: 300
        regen_max_power_kw: 150
        losses:                       # nominal values; difficulty.motor scales them per seed
          k_cu_w_per_nm2: 0.055       # copper, W/(N m)^2
          k_fw: 0.55                  # field-weakening current, fraction of base torque per unit overspeed
          k_h_w_per_radps: 1.6        # hysteresis, W/(rad/s)
          k_e_w_per_radps2: 0.0016    # eddy current, W/(rad/s)^2
          c_fe_torque: 0.4            # iron-loss rise with load
          c_fr_w_per_radps: 0.25      # bearing friction
          c_wind_w_per_radps3: 3.0e-7 # windage
          standby_w: 320.0            # inverter + motor control when enabled
          k_sw_w: 2200.0              # switching loss at full current
          k_cond_w: 2000.0            # conduction loss at full current
      gearbox: {oil_warm_c: 80.0}    # loss constants in difficulty.drivetrain
      battery:
        ocv_soc_pct: [0, 5, 10, 20, 40, 60, 80, 90, 95, 100]
        ocv_v: [680, 705, 722, 742, 768, 790, 812, 826, 833, 842]
        r_int_ohm: 0.10
        capacity_ah: 107.0            # ~84 kWh net at ~780 V
        soc_start_pct: [55, 92]       # each drive starts at a random SOC in this range
      aux:                            # dcdc_power_hv: HV DCDC + cabin heating / cooling, W
        base_w: 420.0
        variation_w: 250.0            # slow random variation (std)
        noise_w: 15.0
        heating_below_c: 18.0         # cabin heating below this ambient (difficulty.aux)
        cooling_above_c: 24.0         # air conditioning above it
      shift:                          # TRUE shift strategy per drive mode (gear 1 <-> 2)
        interruption_s: 0.4           # torque interruption per shift (ramp down, swap, ramp up)
        modes:
          normal:
            upshift: [[75.0, 0.0], [75.0, 130.0], [92.0, 172.0], [92.0, 400.0]]   # [km/h, N m]
            free_deceleration_speed_kmh: 54.0
            braking_speed_kmh: 40.0
          sport:
            upshift: [[80.0, 0.0], [80.0, 100.0], [117.0, 133.0], [117.0, 400.0]]
            free_deceleration_speed_kmh: 54.0
            braking_speed_kmh: 38.0
          sport_plus:                 # shifts latest; driven only briefly (a handful of shifts)
            upshift: [[86.0, 0.0], [86.0, 90.0], [124.0, 140.0], [124.0, 400.0]]
            free_deceleration_speed_kmh: 60.0
            braking_speed_kmh: 44.0
          range: {hold_gear: 2}
      sensors: &taycan_sensors        # bias, gain, offset, speed latency: difficulty.sensors
        speed_noise_kmh: 0.03
        speed_zero_below_kmh: 1.5     # wheel-speed sensors read 0 below this
        torque_offset_nm: 0.1
        torque_noise_nm: 0.6
        rpm_noise: 2.0
        current_noise_a: 0.4
        current_offset_a: 0.10
        voltage_noise_v: 0.25
        steering_noise_deg: 0.3
        latency_s: {torque: 0.02, current: 0.01, voltage: 0.01}
        jitter_s: 0.003               # frame-time jitter (std) of the 10 Hz and 1 Hz messages
        imu:
          rate_hz: 100.0
          clock_offset_s: [1.5, 7.0]  # |IMU - CAN| offset, random sign per drive
          gnss_speed_noise_kmh: 0.15
          pitch_noise_deg: 0.04
          mounting_bias_deg: [0.3, 0.8]   # per drive (unknown to the pipelines)
          body_pitch_deg_per_mps2: 0.10   # nose up when accelerating
          body_pitch_tau_s: 0.25
          accel_noise_mps2: 0.05
          altitude_noise_m: 0.3
        dropout: {duration_s: 2.5}
        duplicates: {n: 40}
      campaign: &taycan_campaign
        start: "2026-06-01T08:00:00"   # first drive start (UTC); later drives on later days
        dbc_name: powertrain.dbc
        dbc_style: vw                  # Intel byte order, VW/Porsche names (onroad.sample.dbc_styles)
        drives:
          - {kind: coastdown, suspension: very_low, mode: sport, pairs: 1, road: flat, format: blf}
          - {kind: coastdown, suspension: low, mode: sport, pairs: 1, road: flat, format: asc, imu: true}
          - {kind: coastdown, suspension: medium, mode: sport, pairs: 1, road: flat, format: blf, spoil: [brake]}
          - {kind: coastdown, suspension: auto, mode: normal, pairs: 1, road: autobahn, format: blf, imu: true, spoil: [steering]}
          - {kind: coastdown, suspension: auto, mode: normal, pairs: 1, road: country, format: log, imu: true, spoil: [steering, brake], dropout: true}
          - {kind: cruise, suspension: low, mode: sport, speeds_kmh: [30, 45, 60, 75, 90, 110, 130, 150], hold_s: 60, road: autobahn, format: blf, imu: true}
          - {kind: mixed, suspension: auto, mode: normal, duration_s: 330, road: country, format: blf, imu: true}
          - {kind: mixed, suspension: auto, mode: normal, duration_s: 300, road: autobahn, format: mf4, duplicates: true}
          - {kind: shift_passes, suspension: auto, mode: normal, passes: 16, road: country, format: blf}
          - {kind: shift_passes, suspension: low, mode: sport, passes: 16, road: country, format: trc, imu: true}
          - {kind: mixed, suspension: auto, mode: range, duration_s: 200, road: country, format: blf}
          - {kind: mixed, suspension: auto, mode: normal, duration_s: 200, road: country, format: decoded}
          - {kind: shift_passes, suspension: auto, mode: sport_plus, passes: [3, 8], road: country, format: blf, once: true}
      roads:                           # grade_rms_pct: [lo, hi] drawn per drive; curves: straights + arcs
        flat: &flat {length_m: 80000, grade_rms_pct: 0.05, wavelength_m: [300, 1500], constant_grade_pct: [-0.3, 0.3], wind_mps: [0.3, 2.0], gust_mps: 0.2}
        autobahn: &autobahn {length_m: 40000, grade_rms_pct: [0.8, 1.6], max_grade_pct: 4.0, wavelength_m: [600, 8000], straight_m: [400, 3000], curve_m: [300, 1500], curve_radius_m: [900, 4000], wind_mps: [0.5, 4.5], gust_mps: 0.3, drafting: true}
        country: &country {length_m: 25000, grade_rms_pct: [1.4, 2.6], max_grade_pct: 6.5, wavelength_m: [300, 4000], straight_m: [100, 900], curve_m: [80, 400], curve_radius_m: [250, 1200], wind_mps: [0.5, 3.5], gust_mps: 0.3}
      origin: {latitude_deg: 48.77, longitude_deg: 9.18, altitude_m: 300.0}
      logged: [vehicle_speed, engine_rpm, rear_motor_torque, gear_selected, gear_selected_neutral,
               accelerator_pedal, brake_pedal_activated, steering_wheel_angle, hv_battery_current,
               hv_battery_voltage, hv_battery_soc, dcdc_power_hv, suspension_level, drive_mode,
               spoiler_level, air_intake_level_1, air_intake_level_2]
      # ---- difficulty: each parameter fixed, [lo, hi] (uniform) or {choices, weights};
      # drawn per campaign (vehicle/logger) or per drive (day/driver): docs/sample_campaign.md
      difficulty: &difficulty
        sensors:                                 # per campaign
          steering_offset_deg: {abs: [0.5, 2.0]} # steering-angle sensor zero, deg (random sign)
          speed_latency_s: [0.0, 0.1]            # CAN vehicle-speed latency, s
          torque_gain_error: {abs: [0.004, 0.02]} # CAN torque / true torque - 1
          speed_bias: {abs: [0.004, 0.015]}      # CAN speed = (1 + bias) * true
        driver:                                  # per drive
          steering_correction_deg: [0.2, 0.6]    # std of low-frequency corrections, deg
          steering_correction_tau_s: [4.0, 20.0]
          recuperation: {choices: ["off", low, high], weights: [0.25, 0.45, 0.30]}
        recuperation:                            # per campaign: lift-off force per setting, N
          low_n: [200.0, 450.0]
          high_n: [800.0, 1500.0]
        brake_blend:                             # per campaign
          full_regen_decel_mps2: [1.2, 2.5]      # all-regenerative braking up to this decel
          ramp_mps2: [1.0, 2.5]                  # then the regen share falls over this span ...
          min_regen_share: [0.15, 0.5]           # ... to this share
          fade_low_kmh: [2.0, 6.0]               # friction only below
          fade_high_kmh: [8.0, 20.0]             # full regeneration above
        ambient:
          temperature_c: [-5.0, 32.0]            # per drive, deg C
          pressure_kpa: [95.0, 103.0]            # per drive, kPa
          k0_per_k: [0.00731, 0.00989]           # per campaign: GTR 15 K0 = 8.6e-3 +- 15 %
          logging: {choices: [can, drives_yml, mixed]}   # per campaign
        mass:                                    # per campaign
          offset_kg: [-20.0, 80.0]               # actual - nominal test mass
          weighing_difference_kg: [0.0, 8.0]     # before - after
        levelling:                               # per campaign
          lower_kmh: [55.0, 85.0]
          hysteresis_kmh: [3.0, 15.0]
          delay_s: [0.5, 4.0]
        aero:
          yaw_drag_per_rad2: [2.0, 5.0]          # per campaign: cd(yaw) = cd0 (1 + k yaw^2)
          drafting_time_share: [0.05, 0.35]      # per drive: share of motorway time behind a truck
          drafting_reduction: [0.10, 0.40]       # per episode: aero force reduction
        wind:                                    # per drive
          gust_intensity: [0.15, 0.35]
          direction_std_deg: [5.0, 20.0]
          station_speed_error: [-0.25, 0.25]
          station_direction_error_deg: [-20.0, 20.0]
        tyres:
          cornering_stiffness_n_per_rad: [220000.0, 340000.0]   # per campaign
        drivetrain:                              # per campaign (loss torque at the motor)
          drag_nm: [0.10, 0.40]
          churning_nm_per_krpm2: [0.002, 0.006]
          mesh_loss: [0.004, 0.012]
          mesh_loss_full_load: [0.004, 0.015]
          cold_drag_factor: [0.5, 2.0]
          oil_tau_s: [600.0, 1800.0]
        motor:                                   # per campaign: factors on motor.losses
          copper_scale: [0.75, 1.25]
          iron_scale: [0.75, 1.25]
          mechanical_scale: [0.75, 1.25]
          inverter_scale: [0.75, 1.25]
        aux:                                     # per campaign
          heating_w_per_k: [150.0, 350.0]
          heating_max_w: [4000.0, 7000.0]
          cooling_w_per_k: [50.0, 150.0]
          cabin_tau_s: [300.0, 900.0]
        anemometer:                              # per campaign
          fitted: {choices: [true, false], weights: [0.35, 0.65]}
          speed_gain: [0.95, 1.10]
          angle_gain: [1.0, 1.3]
          angle_offset_deg: [-2.0, 2.0]
        shift:                                   # per campaign and drive mode
          speed_scale: [0.93, 1.07]
          free_deceleration_offset_kmh: [-4.0, 4.0]
          braking_offset_kmh: [-4.0, 4.0]
    # ------------------------------------------------- single-speed compact BEV (ID.3-like)
    compact_bev_1gear:
      vehicle:
        name: Single-speed rear-wheel-drive compact BEV (sample)
        mass_kg: 1794
        test_load_kg: 150
        wheel_radius_m: 0.342
        gear_ratios: [11.53]
        motor_coupled_in_neutral: false  # true: no clutch behind the reduction, in neutral the motor
                                      # turns with the wheels and its spin loss brakes them (part of
                                      # the coastdown road load below; docs/sample_campaign.md)
        driven_axles: 1
        frontal_area_m2: 2.36
        drag_coefficient: 0.267
        rotating_mass_kg: 62.0        # WLTP allowance 0.03*(1794+25) = 54.6 kg
        rotor_inertia_kgm2: 0.010
        write_rotating_mass: false
        gear_shift_min_interval_s: 2.0
        wheelbase_m: 2.77
        steering_ratio: 14.5
      # TRUE road load in neutral at the reference conditions (as above); with motor_coupled_in_neutral
      # it holds the warm drivetrain spin loss at zero torque (drawn per seed, difficulty.drivetrain)
      road_load:
        medium: {f0: 152.0, f1: 0.350, f2: 0.02930}
      ambient: *ambient
      reference:
        lab_sigma_rel: {f0: 0.03, f1: 0.30, f2: 0.015}
        v_range_kmh: {medium: [15, 140]}
        efficiency_noise_pct_points: 0.3
        efficiency_grid: {speed_step_rpm: 500, torque_step_nm: 20, torque_min_nm: 10}
      motor:
        max_torque_nm: 310
        max_power_kw: 150
        max_speed_rpm: 16000
        regen_max_torque_nm: 260
        regen_max_power_kw: 100
        losses:
          k_cu_w_per_nm2: 0.060
          k_fw: 0.50
          k_h_w_per_radps: 1.4
          k_e_w_per_radps2: 0.0014
          c_fe_torque: 0.4
          c_fr_w_per_radps: 0.22
          c_wind_w_per_radps3: 2.5e-7
          standby_w: 260.0
          k_sw_w: 1800.0
          k_cond_w: 1700.0
      gearbox: {oil_warm_c: 75.0}
      battery:
        ocv_soc_pct: [0, 5, 10, 20, 40, 60, 80, 90, 95, 100]
        ocv_v: [300, 318, 330, 342, 352, 360, 372, 382, 388, 396]
        r_int_ohm: 0.06
        capacity_ah: 156.0            # ~58 kWh at ~360 V
        soc_start_pct: [50, 90]
      aux: {base_w: 350.0, variation_w: 200.0, noise_w: 15.0, heating_below_c: 18.0, cooling_above_c: 24.0}
      shift: {interruption_s: 0.0, modes: {}}
      sensors: *taycan_sensors
      campaign:
        start: "2026-07-01T08:00:00"
        dbc_name: vehicle_can.dbc
        dbc_style: generic             # another OEM: Motorola byte order, other names
        drives:                        # no IMU on this vehicle; ASC recordings
          - {kind: coastdown, suspension: medium, mode: normal, pairs: 1, road: flat, format: asc}
          - {kind: cruise, suspension: medium, mode: normal, speeds_kmh: [30, 50, 70, 90, 110, 130], hold_s: 60, road: autobahn, format: asc}
          - {kind: mixed, suspension: medium, mode: normal, duration_s: 360, road: country, format: asc}
      roads:
        flat: *flat
        autobahn: *autobahn
        country: *country
      origin: {latitude_deg: 52.42, longitude_deg: 10.79, altitude_m: 60.0}
      logged: [vehicle_speed, rear_motor_torque, gear_selected_neutral, accelerator_pedal,
               brake_pedal_activated, steering_wheel_angle, hv_battery_current,
               hv_battery_voltage, hv_battery_soc, dcdc_power_hv, drive_mode]
      difficulty: *difficulty
