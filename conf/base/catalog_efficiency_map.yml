# Datasets of the efficiency_map pipeline (docs/efficiency_map.md; results contract).
# One namespace per case: efficiency_map.<case> with <case> = gear<N>_<motoring|regen>.

# --- chain stages: MapState objects passed in memory without copies (they are never mutated)
"efficiency_map.{case}.gear_samples":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"efficiency_map.{case}.smoothed_samples":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"efficiency_map.{case}.efficiency_samples":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"efficiency_map.{case}.limited_samples":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: feature}}
"efficiency_map.{case}.normalised_samples":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: model_input}}
"efficiency_map.{case}.plane_samples":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: model_input}}
"efficiency_map.{case}.map_model":
  type: MemoryDataset
  copy_mode: assign
  metadata: {kedro-viz: {layer: models}}

# --- the map per gear and direction (results contract; read by cycle_simulation)
"efficiency_map.{case}.efficiency_map":
  type: pandas.CSVDataset
  filepath: data/06_models/efficiency_map/{case}.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: models}}

# --- comparison with the dynamometer grid
"efficiency_map.{case}.comparison_points":
  type: pandas.CSVDataset
  filepath: data/08_reporting/efficiency_map/{case}_comparison_points.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}
"efficiency_map.{case}.comparison_metrics":
  type: MemoryDataset
  metadata: {kedro-viz: {layer: reporting}}
efficiency_map_comparison:
  type: pandas.CSVDataset
  filepath: data/08_reporting/efficiency_map_comparison.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}

# --- coverage map: which operating points to drive next
"efficiency_map.{case}.coverage_map":
  type: pandas.CSVDataset
  filepath: data/08_reporting/efficiency_map/{case}_coverage.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}
"efficiency_map.{case}.under_covered_cells":
  type: pandas.CSVDataset
  filepath: data/08_reporting/efficiency_map/{case}_under_covered.csv
  versioned: true
  save_args: {index: false}
  metadata: {kedro-viz: {layer: reporting}}

# --- figures (Figures 5.16-5.19, A.1-A.5)
"efficiency_map.{case}.figure_{kind}":
  type: onroad.datasets.figure.FigureHTMLDataset
  filepath: data/08_reporting/efficiency_map/{case}_{kind}.html
  versioned: true
  metadata: {kedro-viz: {layer: reporting}}

# --- the campaign's torque-signal calibration, a property of the logger like its clock offsets
# (one node, shared by the consumers of the logged torque outside the maps: the constant-speed
# road load and the drive replay; docs/efficiency_map.md "Power calibration")
power_calibration:
  type: onroad.datasets.optional.DefaultedJSONDataset
  filepath: data/03_primary/power_calibration.json
  versioned: true
  save_args: {indent: 2}
  default:                      # read by a run that leaves out the node (--namespaces, --nodes)
    calibration_status: not_estimated
    applied: false
    note: "no power calibration of this campaign on disk yet (data/03_primary/power_calibration.json): run a pipeline that includes the node estimate_power_calibration (efficiency_map, rlc_constant_speed, cycle_simulation or the default one)"
  metadata:
    kedro-viz:
      layer: primary
