"""Monte Carlo campaigns of closed-loop runs on the Dask backend (``smqtool simulate ... --runs N``).

* :mod:`~smqtool.campaign.spec`: what a campaign flies and draws (the ``campaign`` section of an
  uncertainty file), :mod:`~smqtool.campaign.draws`: run k's seed, parameters and scenario;
* :mod:`~smqtool.campaign.runner`: the runs on the backend, ``results.csv`` (:mod:`~smqtool.campaign.table`),
  resume;
* :mod:`~smqtool.campaign.summary`: the success criterion, the Wilson interval, per-metric statistics
  (:mod:`~smqtool.campaign.aggregate` summarises the rows);
* :mod:`~smqtool.campaign.reproduce`: the single-run scenario file and command of a run;
* :mod:`~smqtool.campaign.result`: the result objects.
"""

from __future__ import annotations

from smqtool.campaign.result import CampaignResult, CampaignSummary, RunRow
from smqtool.campaign.runner import run_campaign
from smqtool.campaign.spec import CampaignDraws, CampaignSpec, load_campaign_uncertainty
from smqtool.campaign.summary import SuccessCriterion, parse_success, wilson

__all__ = [
    "CampaignDraws",
    "CampaignResult",
    "CampaignSpec",
    "CampaignSummary",
    "RunRow",
    "SuccessCriterion",
    "load_campaign_uncertainty",
    "parse_success",
    "run_campaign",
    "wilson",
]
