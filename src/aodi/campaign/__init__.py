"""Robustness campaigns: Monte Carlo over an uncertainty set, on Dask, resumable, reported.

* :mod:`.spec` - the campaign file (an analysis file with ``[uncertain.NAME]`` tables);
* :mod:`.evaluate` - one sample's verdicts and responses (the unit of work);
* :mod:`.run` - chunks on a local or remote Dask cluster, one Parquet part each, resume;
* :mod:`.summary` - P(stable) with its Wilson interval, quantiles, the worst sample.
"""

from .run import RunInfo as RunInfo
from .run import read_nominal as read_nominal
from .run import read_table as read_table
from .run import run_campaign as run_campaign
from .spec import CampaignSpec as CampaignSpec
from .spec import load_campaign as load_campaign
from .spec import parse_campaign as parse_campaign
from .summary import CampaignSummary as CampaignSummary
from .summary import summarize_campaign as summarize_campaign

__all__ = [
    "CampaignSpec",
    "CampaignSummary",
    "RunInfo",
    "load_campaign",
    "parse_campaign",
    "read_nominal",
    "read_table",
    "run_campaign",
    "summarize_campaign",
]
