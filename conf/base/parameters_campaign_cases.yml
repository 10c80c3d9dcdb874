# What material a campaign has (docs/cases.md): levels, drive modes, gears, directions.
campaign_cases:
  moving_speed_kmh: 5.0          # km/h; slower samples are not counted as driving
  min_duration_s: 60.0           # s of driving for a level or drive mode to count as one of the campaign
  hold_share: 0.98               # a drive mode whose moving samples are >= 98 % in one gear holds it
  levels_by_speed:               # the level each drive mode uses at each speed (auto-levelling)
    bin_kmh: 1.0                 # km/h speed bins
    min_samples: 20              # samples (2 s at 10 Hz) for a bin to count
    min_band_kmh: 5.0            # narrower bands (hysteresis flicker) join their neighbour
    samples: decelerating        # decelerating: the level held while slowing down, as in a
                                 # coastdown (auto-levelling raises at a lower speed than it
                                 # lowers); all: every moving sample
