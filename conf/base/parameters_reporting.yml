# reporting: the campaign report (docs/report.md).
reporting:
  page:
    title: "onroad campaign report"
    footer: "onroad: road load, efficiency maps and shift strategy from on-road CAN logs (method after the seed study, TUM 2025)."
  overview:
    gnss_track_step_s: 2.0            # s between kept GNSS positions per drive (10 Hz table: 1 of 20 rows)
  cycle_simulation:
    timeseries_cycles: all            # cycles in the time-series figure's menu: all, or a list of names
    timeseries_parameter_sets: [reference, estimated]
    timeseries_every_s: 1.0           # s; keep one sample per second of each trace (0 = every sample)
  sweeps:
    loss_units:                       # algorithm -> what the sweep loss is, with its unit (axis titles)
      rlc_coastdown: "force RMSE vs reference / N"
      rlc_constant_speed: "force RMSE vs reference / N"
      efficiency_map: "efficiency MAE vs dynamometer / %-points"
      gear_strategy: "boundary deviation vs reference (metric of loss_params)"
      default: "loss"
