# The physics-based sample campaign generator (docs/sample_campaign.md).
# `kedro run --pipeline=sample_data` writes `campaign_dir` (raw-data contract) and, outside it,
# the ground truth `truth_dir`. Deterministic from `seed`; `scale` multiplies the driving
# (1.0 = the CI campaign of ~2 h; ~17 gives the seed study's ~40 h).
sample_data:
  preset: taycan_2gear
  seed: 0
  scale: 1.0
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
      road_load:                      # TRUE road load in neutral, still air, per suspension level
        very_low: {f0: 171.0, f1: 0.060, f2: 0.02385}
        low: {f0: 178.0, f1: 0.090, f2: 0.02455}
        medium: {f0: 184.0, f1: 0.170, f2: 0.02590}
        high: {f0: 191.0, f1: 0.290, f2: 0.02735}
      normal_mode: {switch_kmh: 65.0, below: medium, above: low}   # auto-levelling
      steering_drag_n_per_deg2: 0.12  # extra cornering resistance while steering, N/deg^2
      ambient: &ambient               # per-drive day conditions (the truth is at reference_c)
        temperature_c: [12.0, 28.0]   # air density scales the aero part by (273.15+ref)/(273.15+T)
        reference_c: 20.0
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
        regen_fade_kmh: [3.0, 8.0]    # regeneration fades to zero between these vehicle speeds
        liftoff_regen_force_n: 350    # mild recuperation when the pedal is released (in gear)
        losses:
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
      gearbox: {mesh_efficiency: 0.99, drag_nm: 0.12, drag_nm_per_krpm: 0.02}
      battery:
        ocv_soc_pct: [0, 5, 10, 20, 40, 60, 80, 90, 95, 100]
        ocv_v: [680, 705, 722, 742, 768, 790, 812, 826, 833, 842]
        r_int_ohm: 0.10
        capacity_ah: 107.0            # ~84 kWh net at ~780 V
        soc_start_pct: [55, 92]       # each drive starts at a random SOC in this range
      aux:                            # dcdc_power_hv: HV DCDC + climate, W
        base_w: 420.0
        hvac_w: [0.0, 2200.0]         # per-drive climate load range
        variation_w: 250.0            # slow random variation (std)
        noise_w: 15.0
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
          sport_plus:
            upshift: [[80.0, 0.0], [80.0, 100.0], [117.0, 133.0], [117.0, 400.0]]
            free_deceleration_speed_kmh: 54.0
            braking_speed_kmh: 38.0
          range: {hold_gear: 2}
      sensors: &taycan_sensors
        speed_bias: 0.008             # CAN speed = (1 + bias) * true (nominal vs true rolling radius)
        speed_noise_kmh: 0.03
        speed_zero_below_kmh: 1.5     # wheel-speed sensors read 0 below this
        torque_gain: 1.008            # CAN torque = gain * true + offset + noise
        torque_offset_nm: 0.1
        torque_noise_nm: 0.6
        rpm_noise: 2.0
        current_noise_a: 0.4
        current_offset_a: 0.10
        voltage_noise_v: 0.25
        steering_noise_deg: 0.3
        latency_s: {torque: 0.02, speed: 0.03, current: 0.01, voltage: 0.01}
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
      roads:
        flat: {length_m: 80000, grade_rms_pct: 0.05, wavelength_m: [300, 1500], constant_grade_pct: [-0.3, 0.3], heading_rms_deg: 5, wind_mps: [0.3, 2.0], gust_mps: 0.3}
        autobahn: {length_m: 40000, grade_rms_pct: 0.9, wavelength_m: [600, 8000], heading_rms_deg: 25, wind_mps: [0.5, 3.5], gust_mps: 0.6}
        country: {length_m: 25000, grade_rms_pct: 2.0, wavelength_m: [300, 4000], heading_rms_deg: 60, wind_mps: [0.5, 3.0], gust_mps: 0.5}
      origin: {latitude_deg: 48.77, longitude_deg: 9.18, altitude_m: 300.0}
      logged: [vehicle_speed, engine_rpm, rear_motor_torque, gear_selected, gear_selected_neutral,
               accelerator_pedal, brake_pedal_activated, steering_wheel_angle, hv_battery_current,
               hv_battery_voltage, hv_battery_soc, dcdc_power_hv, suspension_level, drive_mode,
               spoiler_level, air_intake_level_1, air_intake_level_2]
    # ------------------------------------------------- single-speed compact BEV (ID.3-like)
    compact_bev_1gear:
      vehicle:
        name: Single-speed rear-wheel-drive compact BEV (sample)
        mass_kg: 1794
        test_load_kg: 150
        wheel_radius_m: 0.342
        gear_ratios: [11.53]
        driven_axles: 1
        frontal_area_m2: 2.36
        drag_coefficient: 0.267
        rotating_mass_kg: 62.0        # WLTP allowance 0.03*(1794+25) = 54.6 kg
        rotor_inertia_kgm2: 0.010
        write_rotating_mass: false
        gear_shift_min_interval_s: 2.0
      road_load:
        medium: {f0: 152.0, f1: 0.350, f2: 0.02930}
      steering_drag_n_per_deg2: 0.10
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
        regen_fade_kmh: [3.0, 8.0]
        liftoff_regen_force_n: 300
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
      gearbox: {mesh_efficiency: 0.985, drag_nm: 0.2, drag_nm_per_krpm: 0.03}
      battery:
        ocv_soc_pct: [0, 5, 10, 20, 40, 60, 80, 90, 95, 100]
        ocv_v: [300, 318, 330, 342, 352, 360, 372, 382, 388, 396]
        r_int_ohm: 0.06
        capacity_ah: 156.0            # ~58 kWh at ~360 V
        soc_start_pct: [50, 90]
      aux: {base_w: 350.0, hvac_w: [0.0, 1500.0], variation_w: 200.0, noise_w: 15.0}
      shift: {interruption_s: 0.0, modes: {}}
      sensors: *taycan_sensors
      campaign:
        start: "2026-07-01T08:00:00"
        dbc_name: powertrain.dbc
        drives:
          - {kind: coastdown, suspension: medium, mode: normal, pairs: 1, road: country, format: blf, imu: true}
          - {kind: cruise, suspension: medium, mode: normal, speeds_kmh: [30, 50, 70, 90, 110, 130], hold_s: 60, road: autobahn, format: blf}
          - {kind: mixed, suspension: medium, mode: normal, duration_s: 360, road: country, format: blf}
      roads:
        autobahn: {length_m: 40000, grade_rms_pct: 0.9, wavelength_m: [600, 8000], heading_rms_deg: 25, wind_mps: [0.5, 3.5], gust_mps: 0.6}
        country: {length_m: 25000, grade_rms_pct: 2.0, wavelength_m: [300, 4000], heading_rms_deg: 60, wind_mps: [0.5, 3.0], gust_mps: 0.5}
      origin: {latitude_deg: 52.42, longitude_deg: 10.79, altitude_m: 60.0}
      logged: [vehicle_speed, rear_motor_torque, gear_selected_neutral, accelerator_pedal,
               brake_pedal_activated, steering_wheel_angle, hv_battery_current,
               hv_battery_voltage, hv_battery_soc, dcdc_power_hv, drive_mode]
