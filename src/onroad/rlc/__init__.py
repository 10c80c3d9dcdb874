"""Shared parts of the two road-load pipelines (``rlc_coastdown``, ``rlc_constant_speed``):
:mod:`.data` (RlcData, errors, parameter helpers, filter funnel), :mod:`.selection` (selection
masks and segments), :mod:`.preprocessing` (smoothing, trimming), :mod:`.models` (points, fit,
contract model, comparison, funnel, bootstrap), :mod:`.ambient` (the test conditions of the
samples a fit used) and :mod:`.reference` (reference conditions, units, dynamometer settings,
EPA plausibility)."""

from onroad.rlc.data import *  # noqa: F403
from onroad.rlc.selection import *  # noqa: F403
from onroad.rlc.preprocessing import *  # noqa: F403
from onroad.rlc.models import *  # noqa: F403
from onroad.rlc.ambient import *  # noqa: F403
from onroad.rlc.reference import *  # noqa: F403
