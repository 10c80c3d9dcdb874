# Parameter sweeps: full-factorial sensitivity analysis of the algorithms' design parameters
# (docs/sweeps.md; seed study 2.7, 3.3, chapter 4). One block = one namespace sweeps.<name>:
#   kedro run --pipeline=sweeps --namespaces=sweeps.rlc_coastdown
# Keys starting with "_" are shared defaults (YAML anchors), not sweeps.
#
#   algorithm    the algorithm whose CHAIN is evaluated (onroad.pipelines.<algorithm>.nodes)
#   base_case    its production case (parameters_<algorithm>.yml) that fills every parameter
#                not in the grid; the robust selection is written for this case
#   factors      "<stage>.<param>": [levels] — levels may be mappings (smoothing specs)
#   loss_params  passed to the algorithm's sweep_loss (e.g. the reference model's name)
#   executor     kind: processes (local pool of `workers`; workers: 1 = in-process)
#                kind: dask with scheduler_address: "tcp://host:8786" (null = a LocalCluster
#                of `workers` single-threaded processes, started and closed by the sweep)
#   limit / sample   evaluate only the first `limit` / a random `sample` (seeded by `seed`) of
#                the configurations (a quick look; null = the full factorial)
#   max_task_configs  configurations per task (the unit of parallel work and of resumption)
#   flush_configs / flush_seconds  write a result part after this many configurations / seconds
#   significance_level  ANOVA p below which a factor counts as influential (seed: 0.05)
#   max_median_ratio  robust selection: only levels whose median loss is <= this multiple of
#                the factor's best level median compete on IQR (null = the bare lowest-IQR rule)
#   selection_mode  sequential: factors in order of influence, each compared given the levels
#                chosen before (while >= min_selection_configs scored configurations remain);
#                marginal: every factor over the whole grid
#   pairs        factor pairs for the mean-loss heatmaps (null = all pairs of the
#                n_pair_factors most influential factors)
#   worker_log_level  logging threshold inside worker processes (ERROR: the algorithms'
#                per-configuration warnings are not repeated thousands of times; null = as is)
#   segment_filters  {stage: path of the segment ids in its output}: stages that only drop
#                whole segments; parameter sets keeping the same segments share everything below
#                (e.g. filter_by_derivative: samples.segment). Verified by benchmarks/sweep.py.
sweeps:
  _defaults: &defaults
    executor: {kind: processes, workers: 2, scheduler_address: null}
    limit: null
    sample: null
    seed: 0
    max_task_configs: 2000
    flush_configs: 20000
    flush_seconds: 30.0
    significance_level: 0.05
    max_median_ratio: 1.5
    selection_mode: sequential
    min_selection_configs: 30
    pairs: null
    n_pair_factors: 4
    worker_log_level: ERROR

  # Seed Table 4.1 (293,760 configurations). Derivative limits: the seed's km/h per sample at
  # 10 Hz times 10 = km/h per second (the algorithm's unit). SG<p>_<w>: polyorder p, window w
  # samples; SG5_5 is not a valid Savitzky-Golay filter (polyorder must be < window): its
  # 17,280 configurations are recorded as failed (error column), as a full grid must.
  rlc_coastdown:
    <<: *defaults
    algorithm: rlc_coastdown
    base_case: low
    loss_params: {reference: low}      # RMSE in N against reference/road_load.yml "low"
    segment_filters: {filter_by_derivative: samples.segment}
    factors:
      select_coast_segments.max_steering_angle_deg: [1, 3, 10]          # deg
      smooth.spec:
        - {method: moving_average, window: 5}
        - {method: moving_average, window: 20}
        - {method: moving_average, window: 50}
        - {method: moving_average, window: 100}
        - {method: ema, alpha: 0.03}
        - {method: ema, alpha: 0.05}
        - {method: ema, alpha: 0.1}
        - {method: ema, alpha: 0.2}
        - {method: ema, alpha: 0.4}
        - {method: savgol, polyorder: 3, window: 5}
        - {method: savgol, polyorder: 5, window: 5}
        - {method: savgol, polyorder: 3, window: 25}
        - {method: savgol, polyorder: 5, window: 25}
        - {method: savgol, polyorder: 3, window: 50}
        - {method: savgol, polyorder: 5, window: 50}
        - {method: savgol, polyorder: 3, window: 100}
        - {method: savgol, polyorder: 5, window: 100}
      choose_speed_signal.speed_signal: [can_raw, can_pitch_corrected, gnss_raw, gnss_pitch_corrected]
      trim_segments.trim_s: [1, 3, 5, 10]                               # s
      filter_by_derivative.derivative_min_kmh_per_s: [-5.0, -4.0, -3.0, -2.0]      # km/h/s (seed -0.5..-0.2 km/h/sample)
      filter_by_derivative.derivative_max_kmh_per_s: [-0.1, 0.0, 0.1, 0.2, 0.3, 0.4]  # km/h/s (seed -0.01..0.04)
      bin_by_speed.bin_width_kmh: [2, 4, 6, 10, 15]                     # km/h
      fit_road_load.outlier_threshold_std: [null, 0.5, 1.0]             # std devs (null = none)

  # Seed Table 4.3 (15,552 configurations). "Speed threshold" = the band max - min of the
  # speed in a segment; "min number of samples" 10/20/40 at 10 Hz = 1/2/4 s; trim None = 0 s.
  rlc_constant_speed:
    <<: *defaults
    algorithm: rlc_constant_speed
    base_case: low
    loss_params: {reference: low}
    factors:
      select_constant_speed_segments.speed_band_kmh: [1, 2, 4, 8]              # km/h
      select_constant_speed_segments.min_mean_speed_kmh: [2, 4, 10]            # km/h
      select_constant_speed_segments.max_steering_angle_deg: [1, 3, 5, 10]     # deg
      select_constant_speed_segments.min_duration_s: [1.0, 2.0, 4.0]           # s (seed 10/20/40 samples)
      smooth.spec:
        - {method: moving_average, window: 5}
        - {method: moving_average, window: 20}
        - {method: moving_average, window: 50}
        - {method: moving_average, window: 100}
        - {method: ema, alpha: 0.03}
        - {method: ema, alpha: 0.05}
        - {method: ema, alpha: 0.1}
        - {method: ema, alpha: 0.2}
        - {method: ema, alpha: 0.4}
      trim_segments.trim_s: [0, 1, 4, 8]                                       # s
      fit_road_load.outlier_threshold_std: [null, 0.5, 1.0]                    # std devs

  # Seed Table 4.5 in full (2,160,000 configurations, random forests included): declared for
  # completeness; run it on a cluster, or use the seed's two stages below.
  efficiency_map:
    <<: *defaults
    algorithm: efficiency_map
    base_case: gear1_motoring
    loss_params: {}                    # RMSE in percentage points against the dyno grid
    factors: &efficiency_factors
      select_gear_samples.soc_min_pct: [0, 10, 20, 30, 40]              # %
      select_gear_samples.soc_max_pct: [60, 70, 80, 90, 100]            # %
      smooth.spec: &efficiency_smoothing
        - {method: none}
        - {method: moving_average, window: 3}
        - {method: moving_average, window: 5}
        - {method: moving_average, window: 7}
        - {method: moving_average, window: 10}
        - {method: ema, alpha: 0.4}
        - {method: ema, alpha: 0.6}
        - {method: ema, alpha: 0.8}
        - {method: savgol, window: 5, polyorder: 1}
        - {method: savgol, window: 10, polyorder: 1}
        - {method: savgol, window: 15, polyorder: 1}
        - {method: savgol, window: 5, polyorder: 3}
        - {method: savgol, window: 10, polyorder: 3}
        - {method: savgol, window: 15, polyorder: 3}
        - {method: savgol, window: 10, polyorder: 5}
        - {method: savgol, window: 15, polyorder: 5}
      smooth.columns: &efficiency_columns [all, mechanical, electrical]
      limit_efficiency.eta_min: [0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4]   # 0..1
      limit_efficiency.eta_max: [0.95, 0.96, 0.97, 0.98, 0.99, 1.0]                                   # 0..1
      smooth_operating_plane.spec: &efficiency_plane
        - {method: none}
        - {method: gaussian, sigma_bins: 1.0, n_bins: 50}
        - {method: gaussian, sigma_bins: 1.0, n_bins: 100}
        - {method: gaussian, sigma_bins: 2.0, n_bins: 50}
        - {method: gaussian, sigma_bins: 2.0, n_bins: 100}
        - {method: gaussian, sigma_bins: 3.0, n_bins: 50}
        - {method: gaussian, sigma_bins: 3.0, n_bins: 100}
        - {method: grid, interpolation: linear}
        - {method: grid, interpolation: nearest}
        - {method: grid, interpolation: cubic}
        - {method: idw, power: 0.8, neighbours: 10}
        - {method: idw, power: 0.8, neighbours: 20}
        - {method: idw, power: 1.0, neighbours: 10}
        - {method: idw, power: 1.0, neighbours: 20}
        - {method: idw, power: 1.5, neighbours: 10}
        - {method: idw, power: 1.5, neighbours: 20}
        - {method: idw, power: 2.0, neighbours: 10}
        - {method: idw, power: 2.0, neighbours: 20}
        - {method: idw, power: 3.0, neighbours: 20}
        - {method: random_forest, n_estimators: 50, max_depth: 5}
        - {method: random_forest, n_estimators: 50, max_depth: 10}
        - {method: random_forest, n_estimators: 100, max_depth: 5}
        - {method: random_forest, n_estimators: 100, max_depth: 10}
        - {method: random_forest, n_estimators: 200, max_depth: 5}
        - {method: random_forest, n_estimators: 200, max_depth: 10}

  # The seed's first efficiency-map analysis (Figure 4.10 / 4.11): the four limits (1,800).
  efficiency_map_limits:
    <<: *defaults
    algorithm: efficiency_map
    base_case: gear1_motoring
    loss_params: {}
    pairs:
      - [limit_efficiency.eta_min, limit_efficiency.eta_max]
      - [select_gear_samples.soc_min_pct, select_gear_samples.soc_max_pct]
    factors:
      select_gear_samples.soc_min_pct: [0, 10, 20, 30, 40]
      select_gear_samples.soc_max_pct: [60, 70, 80, 90, 100]
      limit_efficiency.eta_min: [0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4]
      limit_efficiency.eta_max: [0.95, 0.96, 0.97, 0.98, 0.99, 1.0]

  # The seed's second efficiency-map analysis (Figure 4.12-4.15): smoothing (1,200).
  efficiency_map_smoothing:
    <<: *defaults
    algorithm: efficiency_map
    base_case: gear1_motoring
    loss_params: {}
    factors:
      smooth.spec: *efficiency_smoothing
      smooth.columns: *efficiency_columns
      smooth_operating_plane.spec: *efficiency_plane

  # Seed Table 4.7 (120,960 configurations), loss = the seed's parametric RMSE of the upshift line.
  gear_strategy:
    <<: *defaults
    algorithm: gear_strategy
    base_case: normal
    loss_params: {metric: parametric_rmse_kmh_nm}
    factors:
      smooth.smoothing:
        - {method: none}
        - {method: ema, alpha: 0.4}
        - {method: ema, alpha: 0.6}
        - {method: ema, alpha: 0.8}
        - {method: moving_average, window: 3}
        - {method: moving_average, window: 5}
        - {method: moving_average, window: 7}
      remove_outliers.epsilon: [0.025, 0.05, 0.1, 0.125]                 # normalised units
      remove_outliers.min_samples: [2, 3, 4]
      merge_close_points.threshold: [0.0005, 0.001, 0.005, 0.01, 0.025, 0.05]
      cluster_medoids.n_clusters: [5, 6, 7, 8]
      fit_boundary_spline.order: [1, 2, 3]
      fit_boundary_spline.n_knots: [3, 5, 7, 9]
      fit_boundary_spline.fit_emphasis: [0.1, 0.3, 0.5, 0.7, 0.9]
