"""CAN <-> IMU clock offset by cross-correlating the two speed signals (seed study section 3.2).

The CAN logger and the IMU/GNSS unit run on their own clocks; the offset between them is
unknown (seconds). Both ``vehicle_speed`` (CAN, km/h) and ``speed_gnss`` (IMU, km/h) describe
the same motion, so the offset is the lag that maximises their cross-correlation:

1. both series are interpolated onto one fine lattice (``grid_step_s``) anchored at the first
   CAN sample, and their means are removed;
2. the Pearson correlation of the overlapping parts is computed by FFT for every lag within
   ``±max_offset_s`` (local means and variances of each lag's overlap, so a partial overlap
   does not bias the peak);
3. the peak is refined to sub-sample resolution by a parabola through the peak and its two
   neighbours;
4. quality: the Pearson correlation of CAN speed and IMU speed shifted by the offset over their
   overlap. The offset is refused (``ok=False`` with a reason) when the speed barely varies
   (a standstill-only drive), the overlap is too short, the peak sits at the edge of the search
   window, or the correlation is below ``min_correlation``.

Sign convention: ``offset_s`` = IMU clock minus CAN clock; an event at CAN time ``t`` appears at
IMU time ``t + offset_s``, so ``t_can = t_imu - offset_s``. The correlation finds the lag between
the two speed *signals*; a known latency of the CAN speed behind the motion
(``can_speed_latency_s``) is added to it, otherwise it would be mistaken for clock offset.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.signal import correlate

from onroad.signals.resample import clean_timestamps


@dataclass(frozen=True)
class ClockOffset:
    """Result of :func:`estimate_clock_offset`.

    Attributes:
        offset_s: IMU clock minus CAN clock, s (NaN when it could not be estimated at all).
        correlation: Pearson correlation of the aligned speeds (NaN when not computed), -1..1.
        ok: True when the offset may be used to align the IMU.
        reason: why it was refused, or a short "ok" summary.
        overlap_s: length of the aligned overlap of the two recordings, s.
    """

    offset_s: float
    correlation: float
    ok: bool
    reason: str
    overlap_s: float = float("nan")

    def to_dict(self) -> dict:
        return asdict(self)


def _refuse(reason: str, offset_s: float = np.nan, corr: float = np.nan, overlap_s: float = np.nan):
    return ClockOffset(float(offset_s), float(corr), False, reason, float(overlap_s))


def _pearson(a: np.ndarray, b: np.ndarray) -> float:
    a = a - a.mean()
    b = b - b.mean()
    den = float(np.sqrt((a * a).sum() * (b * b).sum()))
    return float((a * b).sum() / den) if den > 0 else float("nan")


def estimate_clock_offset(
    can_time_s: np.ndarray,
    can_speed_kmh: np.ndarray,
    imu_time_s: np.ndarray,
    imu_speed_kmh: np.ndarray,
    max_offset_s: float = 10.0,
    grid_step_s: float = 0.02,
    min_correlation: float = 0.9,
    min_speed_std_kmh: float = 1.0,
    min_overlap_s: float = 30.0,
    can_speed_latency_s: float = 0.0,
) -> ClockOffset:
    """Estimate the IMU-minus-CAN clock offset from the two speed signals.

    Args:
        can_time_s: CAN sample times on the CAN clock, s (any origin shared with ``imu_time_s``
            up to the offset, e.g. both Unix epoch).
        can_speed_kmh: CAN vehicle speed, km/h.
        imu_time_s: IMU sample times on the IMU clock, s.
        imu_speed_kmh: GNSS speed, km/h.
        max_offset_s: search window ``±max_offset_s`` around zero, s.
        grid_step_s: lattice step of the correlation, s (the parabola refines below it).
        min_correlation: refuse below this Pearson correlation of the aligned speeds.
        min_speed_std_kmh: refuse when the CAN speed's standard deviation is below this, km/h
            (nothing to correlate, e.g. standstill).
        min_overlap_s: refuse when the recordings overlap for less than this, s.
        can_speed_latency_s: how much the CAN speed signal lags the GNSS speed for the same
            motion (wheel-speed filtering, message scheduling), s. The correlation measures the
            lag between the two *signals*, i.e. clock offset minus this latency; it is added
            back so that ``offset_s`` is the clock offset alone.
    """
    c = clean_timestamps(can_time_s, can_speed_kmh)
    i = clean_timestamps(imu_time_s, imu_speed_kmh)
    if c.time_s.size < 3 or i.time_s.size < 3:
        return _refuse("too few samples of vehicle_speed or speed_gnss to correlate")
    cs = c.values.astype(float)
    isp = i.values.astype(float)
    if float(np.std(cs)) < min_speed_std_kmh or float(np.std(isp)) < min_speed_std_kmh:
        return _refuse(
            f"the speed barely varies (CAN std {np.std(cs):.2f} km/h, GNSS std "
            f"{np.std(isp):.2f} km/h, need >= {min_speed_std_kmh} km/h): a standstill or "
            "constant-speed drive has no feature to correlate"
        )
    h = float(grid_step_s)
    c0 = c.time_s[0]
    kc = np.arange(0, int(np.floor((c.time_s[-1] - c0) / h)) + 1)
    ki0 = int(np.ceil((i.time_s[0] - c0) / h))
    ki1 = int(np.floor((i.time_s[-1] - c0) / h))
    if ki1 - ki0 < 3:
        return _refuse("the IMU recording is too short to correlate")
    ki = np.arange(ki0, ki1 + 1)
    x = np.interp(c0 + kc * h, c.time_s, cs)
    y = np.interp(c0 + ki * h, i.time_s, isp)
    x = x - x.mean()  # centring improves the FFT's numerical conditioning
    y = y - y.mean()

    def xc(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return correlate(a, b, mode="full", method="fft")

    one_x, one_y = np.ones_like(x), np.ones_like(y)
    counts = np.rint(xc(one_y, one_x))
    n = np.maximum(counts, 1.0)
    sxy, sx, sy = xc(y, x), xc(one_y, x), xc(y, one_x)
    sxx, syy = xc(one_y, x * x), xc(y * y, one_x)
    # Pearson correlation of the overlapping parts at every lag (local means and variances)
    cov = sxy - sx * sy / n
    var = np.clip(sxx - sx * sx / n, 0.0, None) * np.clip(syy - sy * sy / n, 0.0, None)
    full = np.where(var > 0, cov / np.sqrt(np.where(var > 0, var, 1.0)), -np.inf)
    lags = np.arange(full.size) - (x.size - 1)        # y[k + m] * x[k]
    offsets_k = ki0 + lags                            # offset in lattice steps
    need = max(3, int(np.ceil(min_overlap_s / h)))
    window = (np.abs(offsets_k * h) <= max_offset_s) & (counts >= need)
    if window.sum() < 3:
        return _refuse(
            f"the CAN and IMU recordings overlap for less than {min_overlap_s} s within "
            f"±{max_offset_s} s of offset"
        )
    score = np.full(full.size, -np.inf)
    score[window] = full[window]
    p = int(np.argmax(score))
    if p == 0 or p == full.size - 1 or not (window[p - 1] and window[p + 1]):
        return _refuse(
            f"the best match lies at the edge of the ±{max_offset_s} s search window "
            f"({offsets_k[p] * h:+.2f} s): widen max_offset_s or check that the IMU export "
            "belongs to this drive",
            offsets_k[p] * h,
        )
    ym, y0, yp = score[p - 1], score[p], score[p + 1]
    den = ym - 2.0 * y0 + yp
    delta = 0.5 * (ym - yp) / den if den < 0 else 0.0
    lag_s = float((offsets_k[p] + delta) * h)
    offset_s = lag_s + float(can_speed_latency_s)
    # quality on the overlap, IMU speed shifted onto the CAN speed's timeline
    t_can = c.time_s
    inside = (t_can + lag_s >= i.time_s[0]) & (t_can + lag_s <= i.time_s[-1])
    overlap_s = float(t_can[inside][-1] - t_can[inside][0]) if inside.sum() > 1 else 0.0
    if overlap_s < min_overlap_s:
        return _refuse(f"the aligned overlap is only {overlap_s:.1f} s (< {min_overlap_s} s)",
                       offset_s, overlap_s=overlap_s)
    r = _pearson(cs[inside], np.interp(t_can[inside] + lag_s, i.time_s, isp))
    if not np.isfinite(r) or r < min_correlation:
        return _refuse(
            f"the speeds correlate poorly after alignment (r = {r:.3f} < {min_correlation}): "
            "the IMU export may belong to another drive or the GNSS speed is unusable",
            offset_s, r, overlap_s,
        )
    return ClockOffset(offset_s, r, True, f"ok (r = {r:.4f} over {overlap_s:.0f} s)", overlap_s)
