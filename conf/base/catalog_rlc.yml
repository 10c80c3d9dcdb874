# Datasets of the road-load pipelines rlc_coastdown / rlc_constant_speed (docs/road_load.md).
# One namespace per case: rlc_coastdown.<case>, rlc_coastdown.compound_normal,
# rlc_constant_speed.<case>. Results contract: 06_models/road_load/<method>_<case>.json and
# 08_reporting/road_load_comparison.csv.

# --- chain stages: RlcData objects passed in memory without copies (stages never mutate)
"rlc_coastdown.{case}.coast_segments":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_smoothed":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_speed":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_trimmed":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_filtered":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_bins":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_forces":   # forces per contribution, before direction balancing
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_normalised":   # forces at the case's mean ambient conditions
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_dewinded":   # forces without each run's along-road wind linear drag
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.coast_screened":   # without the drives of unknown grade that depart from the graded ones
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_coastdown.{case}.merged_bins":   # compound cases: the levels' bins merged by speed band
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: model_input}}
"rlc_coastdown.{case}.velocity_bins":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: model_input}}
"rlc_coastdown.{case}.road_load_fit":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: models}}
"rlc_coastdown.{case}.road_load_as_driven":   # fit + bootstrap CIs, before reference conditions
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: models}}
"rlc_constant_speed.{case}.cruise_segments":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_constant_speed.{case}.cruise_smoothed":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_constant_speed.{case}.cruise_corrected":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_constant_speed.{case}.cruise_trimmed":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_constant_speed.{case}.cruise_forces":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"rlc_constant_speed.{case}.velocity_bins":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: model_input}}
"rlc_constant_speed.{case}.road_load_fit":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: models}}
"rlc_constant_speed.{case}.road_load_as_driven":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: models}}

# --- inputs of the reference-condition correction, the dyno setting and the plausibility view
epa_test_car_list:      # US EPA Test Car List MY2022, electric vehicles (shipped; PROVENANCE.md)
  type: onroad.reporting.report_datasets.OptionalDataset   # absent file: plausibility not assessed
  dataset:
    type: pandas.CSVDataset
    filepath: data/01_raw/reference/epa_test_car_list_2022_electric.csv
  metadata: {kedro-viz: {layer: raw}}
campaign_dyno_vehicle_loss:   # optional reference/dyno_vehicle_loss.yml of the campaign (None if absent)
  type: onroad.datasets.reference.DynoVehicleLossDataset
  filepath: ${runtime_params:raw_dir, data/01_raw/sample_campaign}/reference/dyno_vehicle_loss.yml
  metadata: {kedro-viz: {layer: raw}}

# --- coastdown: the model (results contract; read by cycle_simulation)
"rlc_coastdown.{case}.road_load":
  type: json.JSONDataset
  filepath: data/06_models/road_load/coastdown_{case}.json
  versioned: true
  save_args: {indent: 2}
  metadata: {kedro-viz: {layer: models}}
"rlc_coastdown.{case}.points":
  type: pandas.CSVDataset
  filepath: data/07_model_output/road_load/coastdown_{case}_points.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: model_output}}
"rlc_coastdown.{case}.comparison":
  type: pandas.CSVDataset
  filepath: data/08_reporting/road_load/coastdown_{case}_comparison.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}
"rlc_coastdown.{case}.funnel":
  type: pandas.CSVDataset
  filepath: data/08_reporting/road_load/coastdown_{case}_funnel.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}
"rlc_coastdown.{case}.force_figure":
  type: onroad.datasets.figure.FigureHTMLDataset
  filepath: data/08_reporting/road_load/coastdown_{case}_force.html
  versioned: true
  metadata: {kedro-viz: {layer: reporting}}
"rlc_coastdown.{case}.segments_figure":
  type: onroad.datasets.figure.FigureHTMLDataset
  filepath: data/08_reporting/road_load/coastdown_{case}_segments.html
  versioned: true
  metadata: {kedro-viz: {layer: reporting}}
"rlc_coastdown.{case}.pitch_figure":
  type: onroad.datasets.figure.FigureHTMLDataset
  filepath: data/08_reporting/road_load/coastdown_{case}_pitch.html
  versioned: true
  metadata: {kedro-viz: {layer: reporting}}

# --- constant_speed: the model (results contract; read by cycle_simulation)
"rlc_constant_speed.{case}.road_load":
  type: json.JSONDataset
  filepath: data/06_models/road_load/constant_speed_{case}.json
  versioned: true
  save_args: {indent: 2}
  metadata: {kedro-viz: {layer: models}}
"rlc_constant_speed.{case}.points":
  type: pandas.CSVDataset
  filepath: data/07_model_output/road_load/constant_speed_{case}_points.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: model_output}}
"rlc_constant_speed.{case}.comparison":
  type: pandas.CSVDataset
  filepath: data/08_reporting/road_load/constant_speed_{case}_comparison.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}
"rlc_constant_speed.{case}.funnel":
  type: pandas.CSVDataset
  filepath: data/08_reporting/road_load/constant_speed_{case}_funnel.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}
"rlc_constant_speed.{case}.force_figure":
  type: onroad.datasets.figure.FigureHTMLDataset
  filepath: data/08_reporting/road_load/constant_speed_{case}_force.html
  versioned: true
  metadata: {kedro-viz: {layer: reporting}}
"rlc_constant_speed.{case}.segments_figure":
  type: onroad.datasets.figure.FigureHTMLDataset
  filepath: data/08_reporting/road_load/constant_speed_{case}_segments.html
  versioned: true
  metadata: {kedro-viz: {layer: reporting}}

"rlc_coastdown.{case}.precision":    # GTR 15 statistical precision per reference speed (results contract)
  type: pandas.CSVDataset
  filepath: data/08_reporting/road_load/coastdown_{case}_precision.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}

"rlc_coastdown.{case}.pitch_effect":
  type: pandas.CSVDataset
  filepath: data/07_model_output/road_load/coastdown_{case}_pitch_effect.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: model_output}}

# --- across cases and methods
road_load_comparison:
  type: pandas.CSVDataset
  filepath: data/08_reporting/road_load_comparison.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}
road_load_models_figure:
  type: onroad.datasets.figure.FigureHTMLDataset
  filepath: data/08_reporting/road_load/models.html
  versioned: true
  metadata: {kedro-viz: {layer: reporting}}
