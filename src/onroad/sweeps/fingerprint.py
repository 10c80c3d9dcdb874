"""Fingerprints of a sweep's inputs: the key space of the result store.

A result is valid only for the data and the code that produced it. The fingerprint hashes the
content of the chain's input table (every value, column name and dtype), the static extras
(vehicle, ...) and the reference the loss compares with (``campaign_reference``), and the source files of the chain's stage functions and of
the loss function. Changing any of them opens a new partition of the store instead of mixing
old and new results. (Helpers the stage modules import from elsewhere are not hashed: after
changing shared numerics, start a fresh store or delete the partition.)
"""

from __future__ import annotations

import hashlib
import inspect
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.stages import Chain

from .grid import canonical_json


def _update(h: Any, value: Any) -> None:
    if isinstance(value, pd.DataFrame):
        h.update(b"DF")
        h.update(canonical_json([[str(c), str(t)] for c, t in value.dtypes.items()]).encode())
        h.update(pd.util.hash_pandas_object(value, index=True).to_numpy().tobytes())
    elif isinstance(value, pd.Series):
        h.update(b"S" + str(value.name).encode() + str(value.dtype).encode())
        h.update(pd.util.hash_pandas_object(value, index=True).to_numpy().tobytes())
    elif isinstance(value, np.ndarray):
        h.update(b"A" + str(value.dtype).encode() + str(value.shape).encode())
        h.update(np.ascontiguousarray(value).tobytes())
    elif isinstance(value, Mapping):
        h.update(b"{")
        for k in sorted(value, key=str):
            h.update(str(k).encode() + b":")
            _update(h, value[k])
        h.update(b"}")
    elif isinstance(value, (list, tuple)):
        h.update(b"[")
        for v in value:
            _update(h, v)
        h.update(b"]")
    else:
        h.update(canonical_json(value).encode())


def content_hash(value: Any) -> str:
    """Stable hash of tables, arrays and plain containers (16 hex chars)."""
    h = hashlib.blake2b(digest_size=8)
    _update(h, value)
    return h.hexdigest()


def code_hash(funcs: Iterable[Callable[..., Any]]) -> str:
    """Hash of the source files defining ``funcs`` (a changed algorithm invalidates results)."""
    h = hashlib.blake2b(digest_size=8)
    seen: set[str] = set()
    for func in funcs:
        try:
            path = inspect.getsourcefile(func) or ""
        except TypeError:
            path = ""
        if path in seen:
            continue
        seen.add(path)
        try:
            with open(path, "rb") as fh:
                h.update(fh.read())
        except OSError:
            h.update(getattr(func, "__qualname__", repr(func)).encode())
    return h.hexdigest()


def sweep_fingerprint(
    chain: Chain, data: Any, extras: Mapping[str, Any], loss_fn: Callable[..., Any]
) -> str:
    """The store partition key of one sweep input: data + extras + algorithm code."""
    funcs: list[Callable[..., Any]] = [s.func for s in chain.stages] + [loss_fn]
    h = hashlib.blake2b(digest_size=8)
    h.update(chain.name.encode())
    h.update(content_hash(data).encode())
    h.update(content_hash(dict(extras)).encode())
    h.update(code_hash(funcs).encode())
    return h.hexdigest()
