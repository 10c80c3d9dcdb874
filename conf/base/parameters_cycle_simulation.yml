# Driving-cycle energy simulation and drive replay (seed study 3.4, 5.4, Appendix B;
# docs/cycle_simulation.md). Units in the key names: km/h, N m, W, s.
cycle_simulation:
  # Cycles to simulate: "all" (every <name>.csv of the cycles folder, catalog entry
  # cycle_simulation.cycle_files) or a list of file stems.
  cycles: all

  # Settings shared by every cycle run.
  simulation:
    regeneration:                 # the vehicle regenerates as the campaign shows; the parameter
      enabled: true               # sets with "regeneration: off" are the seed's set-up (none)
      blending: campaign          # campaign: the brake blending the replay estimates from the
                                  # drives (cycle_simulation/regen_blending.csv); none: all of it
      max_torque_nm: null         # regenerative motor-torque limit (magnitude); null = vehicle max
      max_power_w: vehicle        # regenerative mechanical-power limit at the motor: vehicle.yml
                                  # max_regen_power_kw, else the campaign's own (W if a number)
      min_speed_kmh: 5.0          # only without a blending: below this only the friction brakes act
    reference_regen_map: equal_loss   # the lab reference has no regen map: the motoring map's
                                  # loss power at the mirrored torque (equal_loss) or its
                                  # efficiency (equal_efficiency)
    aux_power_w: 0.0              # constant auxiliary power; the seed leaves it out (0)
    idle_power_w: 0.0             # drivetrain standby power at zero motor torque; the seed: 0
    gearbox_efficiency: 1.0       # gearbox + final-drive mesh efficiency (outside the maps); 1.0 = the seed
    gearbox_drag_nm: 0.0          # gearbox drag torque at the motor side, in gear; 0 = the seed
    gearbox_drag_nm_per_krpm: 0.0 # its speed-proportional part, N m per 1000 1/min
    rotor_inertia_kgm2: 0.0       # motor rotor inertia (adds J*j*a/r in gear); 0 = the seed
    min_efficiency: 0.05          # efficiency floor (protects P/eta in sparse map corners)
    outside_map_fallback: loss_model      # outside a map's covered cells: a loss-power model
                                          # fitted to the covered cells (loss_model), the nearest
                                          # node's loss power below its torque (constant_loss) or
                                          # its efficiency (nearest); docs/cycle_simulation.md
    outside_map_loss_model:       # P_loss(w, |T|) = sum c_k * term_k, c_k >= 0 (NNLS), W; w in rad/s
      terms: [const, w, ww, www, t, tt, tw]   # const: standby W; w, ww: iron (hysteresis, eddy) and
                                  # friction; www: windage; t: conduction (~|I|); tt: copper
                                  # (I^2 R); tw: load-dependent iron loss
      pool: gear                  # gear: one model per gear from its motoring and regen cells (the
                                  # same loss at (|T|, w) both ways); direction: one per map
      weighting: relative         # relative: node residuals divided by (its loss + relative_floor_w),
                                  # so low-load cells count as much as full load; uniform
      relative_floor_w: 100.0     # W; keeps the relative weight finite for near-lossless nodes
      residual: none              # nearest: add the model's residual at the nearest covered node
                                  # (continuous at the coverage edge, but carries that one
                                  # noisy low-load node's error); none: the model alone
      hole_fill: model            # holes inside the covered hull: model + residual interpolated
                                  # from the covered nodes (model) or the loss itself (linear)
      min_nodes: 12               # covered nodes a model needs (fewer: constant_loss for that map)
    fallback_hysteresis_kmh: 5.0  # only when a strategy has no downshift rule at all

  # Which road load each drive mode uses: the first source with an estimate (docs/cases.md):
  # coastdown (the mode's auto-levelling compound, else its level, else fixed_level), then
  # constant speed (its level, fixed_level, all_levels), then the lab reference; else skip.
  # One run per drive mode of the campaign; cycle_simulation/inputs_used.csv says what each used.
  road_load_sources: [coastdown, constant_speed, reference]
  # The cycles use an estimate's coefficients at reference conditions (20 degC, 100 kPa: the
  # lab reference's) where its file has them (results contract "reference_conditions"), else
  # as driven; inputs_used.csv says which. as_driven: always as driven.
  road_load_at: reference

  # Parameter sets: each parameter from "estimated" (on-road pipelines) or "reference" (lab);
  # regeneration: campaign (default, as above) or off (the seed's set-up); baseline: the set it
  # is compared with (default reference).
  parameter_sets:
    reference: {road_load: reference, efficiency_map: reference, shift_strategy: reference}
    estimated: {road_load: estimated, efficiency_map: estimated, shift_strategy: estimated}
    estimated_road_load_only: {road_load: estimated, efficiency_map: reference, shift_strategy: reference}
    estimated_efficiency_map_only: {road_load: reference, efficiency_map: estimated, shift_strategy: reference}
    estimated_shift_strategy_only: {road_load: reference, efficiency_map: reference, shift_strategy: estimated}
    seed_reference: {road_load: reference, efficiency_map: reference, shift_strategy: reference,
                     regeneration: "off", baseline: seed_reference}
    seed_estimated: {road_load: estimated, efficiency_map: estimated, shift_strategy: estimated,
                     regeneration: "off", baseline: seed_reference}
  # Table 5.11 rows: varied parameter -> parameter set compared with its baseline.
  variation_sets:
    all: estimated
    road_load: estimated_road_load_only
    efficiency_map: estimated_efficiency_map_only
    shift_strategy: estimated_shift_strategy_only
    all_seed_setup: seed_estimated

  # Validation without a lab: every drive of drives_primary replayed with the estimated set.
  replay:
    regeneration:                 # the vehicle regenerates on the road
      enabled: true
      max_torque_nm: null
      max_power_w: vehicle        # vehicle.yml max_regen_power_kw, else the campaign's own
                                  # 99.5th percentile of regenerative motor power (W if a number)
      min_speed_kmh: 5.0
    aux_power_w: 0.0              # used only where aux_power_w is not logged
    wind:                         # the replayed drive's own wind on its road load (the estimate's
                                  # is without wind at reference conditions): 3.6^2 f2 (2 v u + u^2
                                  # + (k + 1/2) c^2) per interval (docs/cycle_simulation.md)
      source: none                # drives_yml (station wind on the GNSS track) | anemometer | auto (the
                                  # anemometer where it covers half the drive, else drives.yml) | none.
                                  # none by default: the added wind moves the drivetrain-loss fit's drag
                                  # separation (taycan seed 31 winter: replay 1.2 -> 4.4 %); the anemometer's
                                  # speed gain error would enter every interval
      yaw_drag_per_rad2: 3.0      # ASSUMED k of c_d(yaw) = c_d0 (1 + k yaw^2), 1/rad^2, as the road-load
                                  # chains' reference_conditions; vehicle.yml's value wins
      heading_window_m: 50.0      # road length of the GNSS track heading the station wind is projected on, m
      min_anemometer_share: 0.5   # auto: the anemometer when it covers this share of the intervals
    can_speed_scale:              # the CAN speed divided by its median ratio to the GNSS speed
      method: gnss                # (the wheel-speed bias, ~1-3 %: a replay scales with it) | none
      min_speed_kmh: 20.0         # samples above this GNSS speed count, km/h
      min_samples: 600            # fewer: the CAN speed as logged
      max_deviation: 0.05         # |scale - 1| beyond this: a mapping error, not applied
    charging:                     # standstills at a charger (a logger that records while the car
                                  # charges): left out of the measured and the simulated energy,
                                  # reported per drive (charging_s, charging_kwh; docs/cycle_simulation.md)
      enabled: true
      max_speed_kmh: 0.5          # standstill: CAN speed at or below this, km/h
      min_power_w: 500.0          # charging: battery power U*I below minus this, W (at standstill only a
                                  # charger feeds the battery: the slowest mains charger gives ~1 kW net
                                  # of the auxiliaries, a solar roof ~0.2 kW)
      min_duration_s: 10.0        # less charging time within one standstill: not a charging stop, s
    idle_power_w: estimate        # W, or "estimate": median (U*I - P_aux) at |torque| <= idle_max_abs_torque_nm
    idle_max_abs_torque_nm: 2.0
    drivetrain_loss: estimate     # estimate: gearbox mesh/drag + rotor inertia fitted on the campaign's
                                  # in-gear driving (docs); conf: the keys below / in simulation
    drivetrain_loss_fit:
      cross_validate: true        # k-fold by drive: a drive is replayed with the loss (and the
      folds: 5                    # blending) fitted on the drives of the other folds (<= 1: leave-one-out)
      drag: separate              # separate (where speeds are driven in two gears, the drag apart from a
                                  # road-load nuisance per speed cell) | with_road_load | none
      regressor: logged           # slopes fitted against the logged torque (the demand of the
                                  # speed trace carries the grade, acceleration and cornering
                                  # errors: as regressor they bias the slopes) | model
      min_speed_kmh: 10.0
      max_abs_accel_mps2: 2.0
      shift_guard_intervals: 10   # intervals left out on each side of a gear change
      f_scale_nm: 2.0             # soft-L1 scale of the robust fit, N m
      min_intervals: 200          # fewer usable intervals: no loss model
      max_slope_change: 0.15      # bound on |1/a - 1| (regressor model: |a - 1|) of the slopes
      nuisance_speed_step_kmh: 10.0   # speed cells of the road-load nuisance term
      min_cell_intervals: 20      # 1-s rows per cell and gear for drag and road load to separate
      max_drag_std_nm: 0.5        # the separated drag must be determined to this (jackknife std over
                                  # drives at the median motor speed, N m), else it is fitted with the
                                  # road load (and said so). 0.5 N m is ~11 N at the wheels behind an
                                  # 8:1 reduction on 0.36 m tyres, ~3 % of the road load at 100 km/h:
                                  # below the replay's 4 % aim (1 N m, the former value, was ~6 %)
      min_regen_intervals: 200    # rows regenerating beyond min_regen_torque_nm needed to fit
      min_regen_torque_nm: 10.0   # the mesh efficiency apart from the torque gain (else eta = 1)
      window_intervals: 10        # regression rows are means over this many intervals (1 s)
    blending:                     # regenerated share of the braking demand vs deceleration, speed
      method: estimate            # estimate (from the logged torque while braking) | none
      decel_edges_mps2: [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0]
      speed_edges_kmh: [0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 30.0, 45.0, 60.0, 80.0, 100.0, 130.0, 160.0, 250.0]
      min_intervals_per_cell: 20  # fewer: the cell takes its nearest populated neighbour's share
      min_intervals: 200          # fewer braking intervals: no blending (all regenerated)
      above_observed_decel: campaign_force  # braking harder than the drives did at that speed: the
                                  # share seen there, up to the hardest regeneration (force) seen at
                                  # any speed; the friction brakes take the rest (series blending
                                  # above its threshold) | row_force (up to the largest force seen at
                                  # that deceleration: for a vehicle whose regeneration falls with
                                  # harder braking) | constant_force (the force of that speed's
                                  # hardest braking) | constant_share (the share seen there, a force
                                  # growing with the deceleration: capacity never observed)
    recuperation:                 # each drive's lift-off recuperation, read from its own log
      liftoff_min_speed_kmh: 30.0 # above the speeds where regeneration fades
      liftoff_guard_intervals: 10 # away from braking, neutral and gear changes (1 s)
      liftoff_quantile: 0.01      # the most negative wheel force without brake (1 % quantile)
      liftoff_min_intervals: 100  # fewer in-gear intervals without brake: unknown (no cap)
      off_below_n: 100.0          # label "off" below this lift-off force, N
      cap_without_brake: true     # without the brake pedal regenerate at most the lift-off force
    aux_standstill_min_samples: 50  # drives without logged aux power: median standstill power
    gearbox_efficiency: null      # null = as in simulation; drivetrain keys may be set here for
    gearbox_drag_nm: null         # the replay only (gearbox_efficiency, gearbox_drag_nm,
    gearbox_drag_nm_per_krpm: null  # gearbox_drag_nm_per_krpm, rotor_inertia_kgm2)
    rotor_inertia_kgm2: null
    smoothing: {method: savgol, window: 21, polyorder: 3}  # speed trace (10 Hz samples, 2.1 s):
                                  # 0.03-0.1 km/h of CAN speed noise is 0.1-0.4 m/s^2 of
                                  # acceleration noise per interval, whose driving half costs
                                  # energy the braking half does not return; filters spec
    grade_sources: [altitude, flat]   # tried in order: altitude (GNSS), imu (pitch, biased by
                                  # the mounting), flat (drives.yml road_grade: flat); else none
    altitude_window_m: 200.0      # grade = slope of the GNSS altitude over this much road (local
                                  # linear regression, as in the road-load pipelines), m
    grade_min_speed_kmh: 5.0
    max_abs_grade: 0.3            # |sin(grade)| clip
    use_measured_neutral: true    # no motor power while the log says neutral
    use_measured_brake: true      # braking for the downshift rule from the brake signal
    min_valid_samples: 50
    min_distance_km: 0.5          # shorter drives are not replayed

  figures:
    cycles: [ftm_rural, ftm_city, ftm_highway, ftp75, hwfet, wltc_class3b, wltc_class3b_city]
    parameter_sets: [reference, estimated]
