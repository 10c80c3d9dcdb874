# The generated sample campaign (raw-data contract) and, outside it, its ground truth.
# Save-only; keep these folders equal to sample_data.campaign_dir / truth_dir.
sample_campaign:
  type: onroad.datasets.sample_campaign.SampleCampaignDataset
  filepath: data/01_raw/sample_campaign
  truth:
    filepath: data/01_raw/sample_truth
  metadata:
    kedro-viz:
      layer: raw
