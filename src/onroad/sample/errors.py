"""Errors of the sample campaign generator."""

from __future__ import annotations


class SampleError(ValueError):
    """Bad generator configuration or missing/unreadable sample truth."""


class CampaignExistsError(SampleError):
    """The target campaign folder already holds a campaign and overwriting was not allowed."""
