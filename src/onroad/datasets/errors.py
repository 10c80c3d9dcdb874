"""Errors about a campaign folder's content (raw-data contract).

Each message is one paragraph: the file, what is wrong, what to do. They are ``ValueError``
subclasses so that callers can catch them together with :class:`onroad.config.ConfigError` and
:class:`onroad.can.errors.CanError`.
"""

from __future__ import annotations


class CampaignError(ValueError):
    """The campaign folder does not follow the contract (e.g. neither ``can/`` nor ``decoded/``
    holds any drive, a drive appears twice)."""


class DecodedTableError(CampaignError):
    """A ``decoded/`` table cannot be read as ``columns.yml`` says."""


class ImuFormatError(CampaignError):
    """An ``imu/<drive>.csv`` export lacks a column or has unusable values."""


class ReferenceDataError(CampaignError):
    """A file under ``reference/`` does not have the contract's keys or columns."""


class IngestionError(CampaignError):
    """A drive cannot be ingested (unreadable recording with ``on_unreadable: raise``, no usable
    drive at all, ...)."""
