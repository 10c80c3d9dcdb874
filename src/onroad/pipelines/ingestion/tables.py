"""Table shapes of the ingestion pipeline and the conversions between them (no Kedro, no I/O).

* **long** (``drives_decoded``, ``imu_aligned``): one row per signal sample,
  columns :data:`LONG_COLUMNS` - ``drive``, ``signal`` (canonical name), ``time_s`` (seconds
  since the drive's first CAN sample, CAN clock), ``value`` (float, canonical unit; NaN for
  enumerations), ``text`` (enumeration name, else missing), ``source`` (``Message.Signal``,
  ``decoded:<column>`` or ``imu:<column>``). Samples keep their logged order (duplicates and
  backward steps included: the resampling step sorts and counts them).
* **wide** (``drives_resampled``, ``drives_primary``): one row per 10 Hz sample.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np
import pandas as pd

from onroad.can.signal_map import SIGNAL_UNITS
from onroad.can.value_tables import as_number
from onroad.config.columns import TIME_UNIT_TO_S, ColumnRef, ColumnsSpec
from onroad.datasets.errors import DecodedTableError
from onroad.physics.unit_labels import apply_label, header_unit, label_conversion
from onroad.schema import ENUM_SIGNALS, TEXT_SIGNALS

LONG_COLUMNS = ("drive", "signal", "time_s", "value", "text", "source")


_CATEGORICAL = ("drive", "signal", "text", "source")


def empty_long() -> pd.DataFrame:
    cols = {c: pd.Categorical.from_codes([], pd.Index([], dtype=str)) for c in _CATEGORICAL}
    cols.update(time_s=np.empty(0), value=np.empty(0))
    return pd.DataFrame(cols)[list(LONG_COLUMNS)]


def signals_to_long(
    drive: str, signals: Mapping[str, tuple[np.ndarray, np.ndarray, str]], origin_s: float
) -> pd.DataFrame:
    """Long rows of one drive from ``name -> (absolute time s, values, source)``.

    Numeric values go to ``value``; object/str values (enumeration names) to ``text``. The
    text-like columns are categorical (a 40 h campaign has tens of millions of rows).
    """
    times, values, names, sources, texts = [], [], [], [], []
    for name, (t, v, source) in signals.items():
        t = np.asarray(t, dtype=float)
        v = np.asarray(v)
        if t.size == 0:
            continue
        numeric = v.dtype.kind in "fiub"
        times.append(t - origin_s)
        values.append(v.astype(float) if numeric else np.full(t.size, np.nan))
        names.append((name, t.size))
        sources.append((source, t.size))
        texts.append(None if numeric else np.array([None if x is None else str(x) for x in v],
                                                   dtype=object))
    if not times:
        return empty_long()
    n_total = sum(n for _, n in names)
    text = np.full(n_total, None, dtype=object)
    pos = 0
    for (_, n), tx in zip(names, texts):
        if tx is not None:
            text[pos: pos + n] = tx
        pos += n
    return pd.DataFrame({
        "drive": pd.Categorical.from_codes(np.zeros(n_total, dtype=np.int8),
                                           pd.Index([drive], dtype=str)),
        "signal": _repeat_categorical(names),
        "time_s": np.concatenate(times),
        "value": np.concatenate(values),
        "text": _str_categorical(text),
        "source": _repeat_categorical(sources),
    })


def _repeat_categorical(items: list[tuple[str, int]]) -> pd.Categorical:
    cats = list(dict.fromkeys(k for k, _ in items))
    index = {k: i for i, k in enumerate(cats)}
    codes = np.repeat(np.array([index[k] for k, _ in items], dtype=np.int32),
                      [n for _, n in items])
    return pd.Categorical.from_codes(codes, pd.Index(cats, dtype=str))


def _str_categorical(values) -> pd.Categorical:
    """Categorical with text categories (so that parts with no value still combine)."""
    cat = pd.Categorical(values)
    cats = pd.Index([str(x) for x in cat.categories], dtype=str)
    return pd.Categorical.from_codes(cat.codes, cats)


def concat_long(frames: Iterable[pd.DataFrame]) -> pd.DataFrame:
    """Concatenate long tables, keeping the text-like columns categorical."""
    from pandas.api.types import union_categoricals

    frames = [f for f in frames if len(f)]
    if not frames:
        return empty_long()
    cols: dict[str, object] = {}
    for c in LONG_COLUMNS:
        if c in _CATEGORICAL:
            cols[c] = union_categoricals([_str_categorical(f[c]) for f in frames])
        else:
            cols[c] = np.concatenate([f[c].to_numpy(dtype=float) for f in frames])
    return pd.DataFrame(cols)


def long_to_signals(frame: pd.DataFrame) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``name -> (time_s, values)`` of one drive's long rows (text signals as object arrays)."""
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for name, part in frame.groupby("signal", sort=False, observed=True):
        t = part["time_s"].to_numpy(dtype=float)
        text = part["text"]
        if text.notna().any():
            vals = text.astype(object).where(text.notna(), None).to_numpy(dtype=object)
        else:
            vals = part["value"].to_numpy(dtype=float)
        out[str(name)] = (t, vals)
    return out


def _numeric(series: pd.Series, column: str, path: str) -> np.ndarray:
    if pd.api.types.is_numeric_dtype(series) or pd.api.types.is_bool_dtype(series):
        return series.to_numpy(dtype=float, na_value=np.nan)
    conv = pd.to_numeric(series, errors="coerce")
    bad = series.notna() & conv.isna()
    if bad.any():  # true/false text (a boolean written by a spreadsheet or pandas)
        flags = series[bad].astype(str).str.strip().str.lower().map({"true": 1.0, "false": 0.0})
        conv = conv.where(~bad, flags.reindex(series.index))
        bad = series.notna() & conv.isna()
    if bad.mean() > 0.5:
        example = series[bad].iloc[0]
        raise DecodedTableError(
            f"{path}: column {column!r} is not numeric (e.g. {example!r}). Check the decimal "
            "mark and separator in decoded/columns.yml (`csv: {decimal: ','}`) or map this "
            "column with `values:` if it is an enumeration."
        )
    return conv.to_numpy(dtype=float, na_value=np.nan)


def _enum_text(series: pd.Series, name: str, column: str, path: str) -> np.ndarray:
    """Enumeration names of a text column; for ``ENUM_SIGNALS`` they must be canonical."""
    vals = np.array([None if pd.isna(x) else str(x).strip() for x in series], dtype=object)
    allowed = ENUM_SIGNALS.get(name)
    if allowed is not None:
        bad = sorted({v for v in vals if v is not None and v not in allowed})
        if bad:
            raise DecodedTableError(
                f"{path}: column {column!r} ({name}) holds {bad[:5]}, which are not the canonical "
                f"names {list(allowed)}. Add `values: {{<raw>: <canonical>, ...}}` to its entry "
                "in decoded/columns.yml."
            )
    return vals


def table_time_unix_s(table: pd.DataFrame, spec: ColumnsSpec, path: str,
                      start_unix_s: float | None) -> tuple[np.ndarray, bool]:
    """Absolute time (Unix s) of each row per ``columns.yml``; second item: True when the
    absolute origin is known (``unix``, or ``drive_start`` with a drives.yml ``start``)."""
    col = spec.time.column
    if col not in table.columns:
        raise DecodedTableError(
            f"{path} has no time column {col!r} (close matches in the file: "
            f"{_close_columns([col], table)}; columns: {list(table.columns)[:12]}). Fix the "
            "header of the file, or set `time: {column: ...}` in decoded/columns.yml to the name "
            "of its time column."
        )
    if spec.time.unit == "datetime":
        stamps = pd.to_datetime(table[col], errors="coerce", utc=True)
        t = (stamps - pd.Timestamp(0, tz="UTC")).dt.total_seconds().to_numpy(dtype=float)
        rel = t if spec.time.origin == "unix" else t - np.nanmin(t)
    else:
        rel = _numeric(table[col], col, path) * TIME_UNIT_TO_S[spec.time.unit]
    if not np.isfinite(rel).any():
        raise DecodedTableError(
            f"{path}: the time column {col!r} holds no usable time (every value is empty or "
            f"not a {spec.time.unit} value). Check `time: {{unit: ...}}` in decoded/columns.yml "
            "and the file's content."
        )
    _check_row_period(rel, spec, path)
    if spec.time.origin == "unix":
        return rel, True
    if spec.time.origin == "drive_start" and start_unix_s is not None:
        return rel + float(start_unix_s), True
    return rel, False


ROW_PERIOD_RANGE_S = (1e-4, 5.0)
"""Median spacing of a driving log's rows, s: between 10 kHz and 0.2 Hz (the contract's signals
come at 1-100 Hz). Outside it the time column's unit is wrong (ms read as s: 100 s apart)."""


def _check_row_period(rel_s: np.ndarray, spec: ColumnsSpec, path: str) -> None:
    """Refuse a time column whose rows are a median spacing outside :data:`ROW_PERIOD_RANGE_S`
    apart (a unit mix-up in ``time: {unit: ...}``), naming the unit that fits."""
    steps = np.diff(np.unique(rel_s[np.isfinite(rel_s)]))
    if steps.size < 10:
        return
    period_s = float(np.median(steps))
    lo, hi = ROW_PERIOD_RANGE_S
    if lo <= period_s <= hi:
        return
    declared = TIME_UNIT_TO_S.get(spec.time.unit, 1.0)
    fits = [u for u, f in TIME_UNIT_TO_S.items()
            if u != spec.time.unit and 1e-3 <= period_s / declared * f <= 1.0]
    fix = (f"it looks like {fits[0]}: set `time: {{unit: {fits[0]}}}`" if fits else
           "check `time: {unit: ...}`")
    raise DecodedTableError(
        f"{path}: the rows of its time column {spec.time.column!r} (unit {spec.time.unit}) are a "
        f"median {period_s:g} s apart, where a driving log's are {lo:g}-{hi:g} s; {fix} in "
        "decoded/columns.yml and run again.")


def _close_columns(missing: list[str], table: pd.DataFrame) -> str:
    import difflib

    cols = [str(c) for c in table.columns]
    found = {m: difflib.get_close_matches(m, cols, n=3, cutoff=0.6) for m in missing}
    parts = [f"{', '.join(repr(c) for c in close)} for {m!r}" for m, close in found.items() if close]
    return "; ".join(parts) if parts else "none"


def read_columns(
    table: pd.DataFrame, spec: ColumnsSpec, path: str, start_unix_s: float | None
) -> tuple[dict[str, tuple[np.ndarray, np.ndarray, str]], bool, dict[str, str]]:
    """Canonical signals of one decoded table, decoded as far as possible.

    Without a ``signals`` map, columns that already carry canonical names are used.

    A header that names another unit of the signal's quantity in trailing brackets
    (``"Speed [mph]"``) converts the column when columns.yml sets neither ``scale`` nor
    ``offset`` (:func:`header_conversion`).

    Returns:
        (``name -> (time Unix s, values, source)``, whether the absolute origin is known,
        dropped ``name -> one-paragraph reason``, ``name -> sentence`` on a header unit that
        converted the column or disagrees with columns.yml): a mapped column that is missing
        (the reason lists the table's close matches, e.g. ``'Velocty [km/h]'`` for
        ``'Velocity [km/h]'``), not numeric, or an enumeration with non-canonical names drops
        that signal only.

    Raises:
        DecodedTableError: the time column is missing, not numeric or in another unit than
            columns.yml says (nothing can be used).
    """
    from onroad.config.columns import CANONICAL_SIGNALS

    t, absolute = table_time_unix_s(table, spec, path, start_unix_s)
    refs = dict(spec.signals) or {
        c: ColumnRef(column=c) for c in table.columns if c in CANONICAL_SIGNALS
    }
    out: dict[str, tuple[np.ndarray, np.ndarray, str]] = {}
    dropped: dict[str, str] = {}
    notes: dict[str, str] = {}
    for name, ref in refs.items():
        missing = [c for c in ref.source_columns if c not in table.columns]
        if missing:
            dropped[name] = (
                f"{path} lacks the column(s) {missing} that decoded/columns.yml maps to "
                f"{name!r} (close matches in the file: {_close_columns(missing, table)}). Fix "
                "the header of the file or the column name in columns.yml."
            )
            continue
        try:
            if ref.values is not None:
                raw = table[ref.source_columns[0]]
                lookup = {str(k): v for k, v in ref.values.items()}
                vals = np.array([None if pd.isna(x) else lookup.get(str(x).removesuffix(".0"),
                                lookup.get(str(x))) for x in raw], dtype=object)
                if name not in TEXT_SIGNALS:  # a number: the map's names as numbers
                    vals = np.array([np.nan if pd.isna(x) else as_number(x if v is None else v)
                                     for x, v in zip(raw, vals)], dtype=float)
            elif name in TEXT_SIGNALS:
                vals = _enum_text(table[ref.source_columns[0]], name, ref.source_columns[0], path)
            else:
                scale, offset, note = header_conversion(name, ref)
                if note:
                    notes[name] = note
                vals = sum(_numeric(table[c], c, path) for c in ref.source_columns)
                vals = np.asarray(vals, dtype=float) * scale + offset
        except DecodedTableError as exc:
            dropped[name] = str(exc)
            continue
        out[name] = (t, vals, "decoded:" + "+".join(ref.source_columns))
    return out, absolute, dropped, notes


def header_conversion(name: str, ref: ColumnRef) -> tuple[float, float, str | None]:
    """``(scale, offset, sentence)`` of a numeric column map entry, from its header's unit.

    Where every mapped column's header names the same known unit of the signal's quantity in
    trailing brackets (``"Speed [mph]"``), the entry is read with the rule of a DBC's unit
    (:func:`onroad.physics.unit_labels.apply_label`): without an explicit ``scale``/``offset``
    in columns.yml that unit's conversion; an explicit scale is kept, with a sentence when it
    does not fit the header's unit (``[kW]`` with ``scale: -1``, ``[km/h]`` with
    ``scale: 0.621371``; ``scale: 1.0`` overrides the header silently). A bracket that is no
    known unit (``"Current (HV)"``) says nothing.
    """
    unit = SIGNAL_UNITS.get(name, "")
    convs = [label_conversion(unit, header_unit(c)) for c in ref.source_columns]
    if (not all(c is not None and c.known for c in convs)
            or len({(c.scale, c.offset) for c in convs}) != 1):
        return ref.scale, ref.offset, None
    cols = ", ".join(repr(c) for c in ref.source_columns)
    return apply_label(convs[0], ref.scale, ref.offset,
                       bool({"scale", "offset"} & ref.model_fields_set),
                       f"{name} ({cols}): its header says {convs[0].label!r}",
                       "decoded/columns.yml", name)


def apply_columns_spec(
    table: pd.DataFrame, spec: ColumnsSpec, path: str, start_unix_s: float | None
) -> tuple[dict[str, tuple[np.ndarray, np.ndarray, str]], bool]:
    """The strict form of :func:`read_columns`: ``name -> (time Unix s, values, source)`` and
    whether the absolute origin is known; any signal that :func:`read_columns` would drop is a
    :class:`DecodedTableError` (its reason, with close matches)."""
    out, absolute, dropped, _notes = read_columns(table, spec, path, start_unix_s)
    if dropped:
        raise DecodedTableError(next(iter(dropped.values())))
    return out, absolute
