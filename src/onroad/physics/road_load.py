"""The quadratic road-load model F(v) = f0 + f1*v + f2*v^2, v in km/h, F in N."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from onroad.physics.units import G_MPS2


@dataclass(frozen=True)
class RoadLoad:
    """Road-load coefficients: ``f0_n`` [N], ``f1_n_per_kmh`` [N/(km/h)], ``f2_n_per_kmh2``
    [N/(km/h)^2], valid from ``v_min_kmh`` to ``v_max_kmh``."""

    f0_n: float
    f1_n_per_kmh: float
    f2_n_per_kmh2: float
    v_min_kmh: float = 0.0
    v_max_kmh: float = 250.0

    def force_n(self, speed_kmh):
        """Resistive force in N at ``speed_kmh`` (km/h)."""
        v = np.asarray(speed_kmh, dtype=float)
        return self.f0_n + self.f1_n_per_kmh * v + self.f2_n_per_kmh2 * v * v

    @classmethod
    def from_mapping(cls, m: dict) -> "RoadLoad":
        """From a ``reference/road_load.yml`` entry (``f0, f1, f2, v_min_kmh, v_max_kmh``) or a
        results JSON (``f0_n, f1_n_per_kmh, f2_n_per_kmh2``)."""
        f0 = m.get("f0_n", m.get("f0"))
        f1 = m.get("f1_n_per_kmh", m.get("f1"))
        f2 = m.get("f2_n_per_kmh2", m.get("f2"))
        if f0 is None or f1 is None or f2 is None:
            raise ValueError(f"road-load model needs f0, f1, f2; got keys {sorted(m)}")
        return cls(
            float(f0),
            float(f1),
            float(f2),
            float(m.get("v_min_kmh", 0.0)),
            float(m.get("v_max_kmh", 250.0)),
        )


def rmse_between_n(a: RoadLoad, b: RoadLoad, step_kmh: float = 0.5) -> float:
    """RMSE in N between two road-load curves over the overlap of their speed ranges.

    Raises ``ValueError`` when the ranges do not overlap.
    """
    lo = max(a.v_min_kmh, b.v_min_kmh)
    hi = min(a.v_max_kmh, b.v_max_kmh)
    if hi <= lo:
        raise ValueError(
            f"speed ranges [{a.v_min_kmh}, {a.v_max_kmh}] and [{b.v_min_kmh}, {b.v_max_kmh}] km/h "
            "do not overlap: no RMSE can be computed"
        )
    v = np.arange(lo, hi + 1e-9, step_kmh)
    d = a.force_n(v) - b.force_n(v)
    return float(np.sqrt(np.mean(d * d)))


def climbing_force_n(mass_kg, grade_rad):
    """Climbing resistance m*g*sin(alpha) in N (positive uphill), equation 2.7 / 3.2."""
    return np.asarray(mass_kg, dtype=float) * G_MPS2 * np.sin(np.asarray(grade_rad, dtype=float))


def wltp_rotating_mass_kg(mass_in_running_order_kg: float) -> float:
    """WLTP (GTR 15, Annex 4) allowance for the equivalent mass of the rotating parts when it is
    not measured: 3 % of (mass in running order + 25 kg)."""
    return 0.03 * (float(mass_in_running_order_kg) + 25.0)
