# Efficiency maps per gear and direction (docs/efficiency_map.md; seed study 3.3.2, Tables 3.6,
# 4.5; defaults = the seed's selection, Table 4.6).
# How to estimate, not which cases exist: the cases come from the campaign (docs/cases.md):
# efficiency_map.gear<N>_motoring and gear<N>_regen for every gear of vehicle.yml. A case
# without material finishes as "not estimated" with its reason.
#   defaults:   one block per stage of the chain (+ figures), used by every case
#   overrides:  optional, per case, only what differs, e.g.
#               overrides: {gear2_regen: {limit_efficiency: {eta_min: 0.3}}}
efficiency_map:
  defaults:
    select_gear_samples:
      gear: 1                      # set by the case
      direction: motoring          # set by the case: motoring (torque > 0) | regen (torque < 0)
      soc_min_pct: 10              # Table 4.6 id 1, %
      soc_max_pct: 90              # Table 4.6 id 2, %
      min_torque_nm: 5.0           # |torque| at least, N m (sign per direction)
      min_motor_speed_rpm: 300.0   # 1/min; below, T*w is too small for a meaningful ratio
      exclude_around_shift_s: 1.0  # s; torque interruption around gear changes
      max_torque_rate_nm_per_s: 100.0  # steady state: samples whose torque changes faster (N m/s,
                                   # central difference) are left out; null = no limit. A torque
                                   # step between two 10 Hz samples reaches torque and current
                                   # at different times (message phases, latencies): loss errors
                                   # of kW. 100 N m/s = 10 N m per sample
      min_segment_samples: 5       # samples (10 Hz) of a contiguous run to keep it
      power_calibration:           # scale of the logged T*w vs the battery power, and the lags of
                                   # torque and speed behind the current, from the data
                                   # (docs/efficiency_map.md "Power calibration"); assumption:
                                   # the motor + inverter loss at (|T|, w) is the same motoring
                                   # and regenerating
        method: estimate           # estimate | fixed (power_scale, torque_lag_s, speed_lag_s) | none
        cell_speed_rpm: 500.0      # cells of the per-cell loss surface, 1/min
        cell_torque_nm: 10.0       # N m (|torque|)
        min_cell_samples: 20       # samples for a cell to take part (per direction to be "shared")
        min_shared_cells: 5        # cells driven in both directions, at least
        fallback: loss_model       # fewer: one smooth loss model per gear carries the loss (its
                                   # terms as the simulation's outside-map model) | none: not estimated
        min_direction_samples: 200 # motoring and regenerating samples, at least each
        estimate_lags: true        # fit the torque and speed lags (else 0)
        max_abs_lag_s: 0.25        # s; a fitted lag is clipped to +- this
        max_scale_deviation: 0.08  # |scale - 1| beyond this: not applied (a mapping error, named)
        outlier_mad: 4.0           # residuals beyond this many robust std left out (iterated)
        exclude_around_shift_s: 1.0  # s around a gear change
        min_abs_torque_nm: 5.0     # N m
        min_motor_speed_rpm: 300.0 # 1/min
      sign_check:                  # battery sign convention, detected per drive
        min_abs_power_w: 5000.0    # W; only samples with |T*w| above this vote
        min_samples: 50            # voting samples a drive needs to be judged
        min_agreement: 0.5         # fraction with sign(U*I - P_aux) == sign(T*w)
    smooth:
      spec: {method: ema, alpha: 0.8}   # Table 4.6 id 3 (EMA0.8); windows in 10 Hz samples
      columns: all                       # Table 4.6 id 4: all | mechanical | electrical
    compute_efficiency:
      aux_power_missing: zero      # zero | drop: a NaN dcdc_power_hv counts as 0 W or drops the sample
    limit_efficiency:              # the seed's Table 4.6: 0.4 .. 1.0; a cut on the momentary
                                   # efficiency biases the low-load cells (the loss-power map
                                   # needs none): null = no limit
      eta_min: null                # fraction 0..1, or null
      eta_max: null                # fraction 0..1.5, or null
    normalise_operating_points:
      scale: vehicle               # vehicle (max_motor_speed_rpm, max_motor_torque_nm) | data
      positions: neighbours        # sample (the seed: where each sample was logged) | neighbours (the
                                   # mean operating point of the samples position_lag_samples before
                                   # and after it: the logged torque's noise is in the sample's loss
                                   # power too; docs/efficiency_map.md "Errors in variables")
      position_lag_samples: 2      # 10 Hz samples; beyond the reach of the smooth stage's filter
    smooth_operating_plane:
      quantity: loss               # loss (the loss power U*I - P_aux - T*w, W) | efficiency (the seed)
      spec: {method: idw, power: 0.8, neighbours: 20, min_distance: 0.001}   # Table 4.6 id 7 (IDW0.8_20)
    build_high_fidelity_grid:
      speed_step_rpm: 250.0        # high-fidelity grid spacing, 1/min (Table 3.6 id 9)
      torque_step_nm: 5.0          # N m
      speed_range_rpm: null        # [min, max] 1/min, or null = the data's range (Table 3.6 id 8)
      torque_range_nm: null        # [min, max] N m (negative for regen), or null
      min_samples_per_cell: 5      # a node needs this many samples within one step (and inside their range)
      max_efficiency_se: 0.02      # ... and its efficiency known to +- this (one standard error from
                                   # the spread of its samples' loss power; fraction, 0.02 = 2
                                   # points); null = no limit. Low-load regen nodes, where eta
                                   # moves 1 point per 1 % of the mechanical power, need many samples
      node_estimate: loss          # loss (plane through the loss power, eta at the node's own
                                   # T*w) | plane (plane through the efficiency, the seed) | mean
      plane_min_spread_steps: 0.15 # grid steps; the plane takes a slope only along directions in
                                   # which the node's samples spread (weighted std) at least this
                                   # much (one trajectory = a line: no slope across it); 0 = plain plane
    compare_with_reference:
      max_distance_norm: null      # normalised plane; null = 0.75 x lab grid nearest-neighbour distance
      min_samples: 10              # samples assigned to a lab point to compare it
      aggregate: plane             # plane | mean
      max_extrapolation: 0.25      # lab point inside its samples' range +- this x max_distance_norm
    coverage_map:
      speed_step_rpm: 500.0        # coverage cells, 1/min
      torque_step_nm: 20.0         # N m
      min_samples_per_cell: 20     # samples (2 s at 10 Hz) for a cell to count as covered
      reach_quantiles: [0.005, 0.995]  # of the gear's motor speeds: its reachable speed range
      envelope_quantile: 0.99      # of |torque| per speed cell over all gears: the motor envelope
    figures:
      max_points: 20000            # samples drawn in the individual-points figure
  overrides: {}
