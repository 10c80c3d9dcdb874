"""onroad.sample: the physics-based sample campaign generator (docs/sample_campaign.md).

``generate_campaign(preset, campaign_dir, truth_dir, seed=0, scale=1.0, progress=True)`` writes a
campaign folder that follows the raw-data contract plus its ground truth;
``onroad.sample.truth.load_truth(truth_dir)`` reads the truth back.
"""

from onroad.sample.campaign import Campaign, CampaignSummary, build_campaign
from onroad.sample.errors import CampaignExistsError, SampleError
from onroad.sample.truth import SampleTruth, load_truth
from onroad.sample.writer import generate_campaign, write_campaign

__all__ = [
    "Campaign",
    "CampaignExistsError",
    "CampaignSummary",
    "SampleError",
    "SampleTruth",
    "build_campaign",
    "generate_campaign",
    "load_truth",
    "write_campaign",
]
