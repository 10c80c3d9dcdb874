# Campaign folder that follows the raw-data contract (docs: README "Your own campaign").
# Override at run time: kedro run --params raw_dir=/path/to/campaign
raw_dir: data/01_raw/sample_campaign
