"""Run metrics computed from the state records.

``walker run`` computes them from the loop's records and ``walker report`` recomputes
them from the log, through the same columns (:class:`StateSeries`) and the same
function, so both print the same numbers (see ``logs/README.md`` for the fields).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from walker.control.records import ControlPeriod
from walker.planning.footsteps import Side
from walker.planning.geometry import signed_distance_inside, support_polygon

_FEET: tuple[Side, Side] = ("left", "right")
_MIN_PLANNED_DISTANCE_M = 0.1  # below this the ratio would blow up on a stand-still run


def state_array(states: Sequence[Mapping[str, Any]], key: str, dim: int) -> np.ndarray:
    """Stack one vector field of the state records.

    Args:
        states: ``/walker/state`` records.
        key: The field (``"com"``, ``"zmp_measured"``, ...).
        dim: Its length; only the first ``dim`` components are kept.

    Returns:
        Array of shape (N, dim), with NaN rows where the field is null or missing.
    """
    out = np.full((len(states), dim), np.nan)
    for i, state in enumerate(states):
        value = state.get(key)
        if value is not None:
            out[i] = np.asarray(value, dtype=float)[:dim]
    return out


def log_support_polygon(
    feet: Mapping[str, Mapping[str, Any]], contact: Mapping[str, bool], sole_size_m: Sequence[float]
) -> np.ndarray:
    """The support polygon of one ``/walker/state`` message: the soles in contact.

    Args:
        feet: ``{"left": {"pos": [x, y, z], "yaw": rad}, "right": {...}}``, world frame.
        contact: ``{"left": bool, "right": bool}``.
        sole_size_m: Sole (length, width), m.
    """
    return support_polygon(
        [
            (feet[side]["pos"][0], feet[side]["pos"][1], feet[side]["yaw"])
            for side in _FEET
            if contact.get(side, False)
        ],
        sole_size_m,
    )


@dataclass(frozen=True)
class StateSeries:
    """The state records of a run as columns, from the loop's records or from a log.

    Attributes:
        t_s: Times, shape (N,), s.
        zmp_measured_xy: Contact-sensor ZMP, (N, 2), m; NaN rows without contact.
        zmp_planned_xy: Planned ZMP, (N, 2), m.
        zmp_ft_xy: F/T ZMP, (N, 2), m; NaN rows without a loaded foot.
        com_xy: Measured CoM, (N, 2), m.
        com_planned_xy: Planned CoM, (N, 2), m.
        contact: Whether each foot (left, right) is in contact, (N, 2).
        soles: Measured sole x, y (m) and yaw (rad) per foot (left, right), (N, 2, 3).
        feet_touching: Whether the two soles touch each other, (N,).
        touchdown_dt_s: Measured minus planned touchdown time of a touchdown off the
            plan (negative: early), (N,), s; NaN in the other periods.
    """

    t_s: np.ndarray
    zmp_measured_xy: np.ndarray
    zmp_planned_xy: np.ndarray
    zmp_ft_xy: np.ndarray
    com_xy: np.ndarray
    com_planned_xy: np.ndarray
    contact: np.ndarray
    soles: np.ndarray
    feet_touching: np.ndarray | None = None
    touchdown_dt_s: np.ndarray | None = None

    @classmethod
    def from_records(cls, records: Sequence[ControlPeriod]) -> StateSeries:
        """Columns of the loop's :class:`~walker.control.records.ControlPeriod` records."""
        n = len(records)
        nan2 = np.full(2, np.nan)

        def xy(value: np.ndarray | None) -> np.ndarray:
            return nan2 if value is None else value[:2]

        soles = np.zeros((n, 2, 3))
        for i, r in enumerate(records):
            for j, side in enumerate(_FEET):
                sole = r.soles[side]
                soles[i, j] = (sole.p_world_sole[0], sole.p_world_sole[1], sole.yaw_rad)
        return cls(
            t_s=np.array([r.t_s for r in records], dtype=float),
            zmp_measured_xy=np.array([xy(r.zmp_measured_xy) for r in records]).reshape(n, 2),
            zmp_planned_xy=np.array([r.zmp_planned_xy for r in records]).reshape(n, 2),
            zmp_ft_xy=np.array([xy(r.zmp_ft_xy) for r in records]).reshape(n, 2),
            com_xy=np.array([r.p_world_com[:2] for r in records]).reshape(n, 2),
            com_planned_xy=np.array([r.p_world_com_planned[:2] for r in records]).reshape(n, 2),
            contact=np.array([[r.in_contact(s) for s in _FEET] for r in records]).reshape(n, 2),
            soles=soles,
            feet_touching=np.array([r.feet_touching for r in records], dtype=bool),
            touchdown_dt_s=np.array(
                [math.nan if r.touchdown is None else r.touchdown.dt_s for r in records],
                dtype=float,
            ),
        )

    @classmethod
    def from_log(cls, states: Sequence[Mapping[str, Any]]) -> StateSeries:
        """Columns of ``/walker/state`` messages read back from a log."""
        n = len(states)
        contact = np.zeros((n, 2), dtype=bool)
        soles = np.full((n, 2, 3), np.nan)
        for i, state in enumerate(states):
            feet, touching = state.get("feet") or {}, state.get("contact") or {}
            for j, side in enumerate(_FEET):
                contact[i, j] = bool(touching.get(side, False))
                foot = feet.get(side)
                if foot:
                    soles[i, j] = (foot["pos"][0], foot["pos"][1], foot["yaw"])
        return cls(
            t_s=np.array([s.get("t", math.nan) for s in states], dtype=float),
            zmp_measured_xy=state_array(states, "zmp_measured", 2),
            zmp_planned_xy=state_array(states, "zmp_planned", 2),
            zmp_ft_xy=state_array(states, "zmp_ft", 2),
            com_xy=state_array(states, "com", 2),
            com_planned_xy=state_array(states, "com_planned", 2),
            contact=contact,
            soles=soles,
            # Logs from before the soles could touch have no such field: never.
            feet_touching=np.array([bool(s.get("feet_touching", False)) for s in states]),
            touchdown_dt_s=np.array(
                [float((s.get("touchdown") or {}).get("dt_s", math.nan)) for s in states],
                dtype=float,
            ),
        )


@dataclass(frozen=True)
class RunMetrics:
    """Metrics of one run. NaN where the run gives nothing to measure.

    Attributes:
        zmp_error_rms_mm: RMS of |measured ZMP - planned ZMP|, mm.
        zmp_error_max_mm: Max of |measured ZMP - planned ZMP|, mm.
        zmp_margin_min_mm: Min signed distance of the measured ZMP inside the measured
            support polygon, mm (negative: it left the polygon).
        ft_zmp_rms_mm: RMS of |F/T ZMP - measured ZMP| where both exist, mm.
        distance_m: Horizontal distance from the first to the last measured CoM, m.
        distance_planned_m: The same for the planned CoM, m.
        distance_error_ratio: |distance_m - distance_planned_m| / max(distance_planned_m,
            0.1 m).
        sim_time_s: Time of the last state, s.
        samples: Number of states.
        contact_samples: Number of states with a measured ZMP (a foot on the ground).
        foot_contacts: Times the soles came into contact with each other.
        touchdowns_early: Touchdowns before the plan by more than the detector's
            tolerance (:mod:`walker.control.touchdown`).
        touchdowns_late: Touchdowns after the plan by more than it.
    """

    zmp_error_rms_mm: float
    zmp_error_max_mm: float
    zmp_margin_min_mm: float
    ft_zmp_rms_mm: float
    distance_m: float
    distance_planned_m: float
    distance_error_ratio: float
    sim_time_s: float
    samples: int
    contact_samples: int
    foot_contacts: int = 0
    touchdowns_early: int = 0
    touchdowns_late: int = 0

    def as_dict(self) -> dict[str, float | int | None]:
        """The fields as plain Python numbers, with NaN as ``None`` so it dumps as JSON."""
        return {
            k: (None if isinstance(v, float) and math.isnan(v) else v)
            for k, v in asdict(self).items()
        }


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2))) if values.size else math.nan


def _max(values: np.ndarray) -> float:
    return float(np.max(values)) if values.size else math.nan


def _xy_distance(xy: np.ndarray) -> float:
    if len(xy) == 0:
        return math.nan
    return float(np.linalg.norm(xy[-1] - xy[0]))


def compute_metrics(series: StateSeries, sole_size_m: Sequence[float]) -> RunMetrics:
    """Compute the run metrics from the state records.

    The ZMP metrics use the samples with a measured ZMP (a foot on the ground):

    .. math::

        e_k = \\lVert z^{meas}_k - z^{plan}_k \\rVert, \\quad
        \\mathrm{rms} = \\sqrt{\\tfrac{1}{K} \\textstyle\\sum_k e_k^2}

    The margin is the signed distance of the measured ZMP inside the support polygon of
    the measured soles in contact.

    Args:
        series: The run's states (:meth:`StateSeries.from_records` or ``from_log``).
        sole_size_m: Sole (length, width), m.

    Returns:
        The metrics; fields without data are NaN. Never raises on empty input.
    """
    n = len(series.t_s)
    zmp_measured, zmp_planned, zmp_ft = (
        series.zmp_measured_xy, series.zmp_planned_xy, series.zmp_ft_xy
    )  # fmt: skip
    has_zmp = ~np.isnan(zmp_measured).any(axis=1)

    error_m = np.linalg.norm(zmp_measured - zmp_planned, axis=1)[has_zmp]
    error_m = error_m[~np.isnan(error_m)]

    both = has_zmp & ~np.isnan(zmp_ft).any(axis=1)
    ft_error_m = np.linalg.norm(zmp_ft[both] - zmp_measured[both], axis=1)

    margins_m = []
    for i in np.flatnonzero(has_zmp):
        touching = [j for j in range(2) if series.contact[i, j]]
        if not touching or np.isnan(series.soles[i, touching]).any():
            continue
        polygon = support_polygon([tuple(series.soles[i, j]) for j in touching], sole_size_m)
        margin = signed_distance_inside(zmp_measured[i], polygon)
        if not math.isnan(margin):
            margins_m.append(margin)

    dt = series.touchdown_dt_s if series.touchdown_dt_s is not None else np.zeros(0)
    dt = dt[~np.isnan(dt)]
    distance_m = _xy_distance(series.com_xy)
    distance_planned_m = _xy_distance(series.com_planned_xy)
    ratio = abs(distance_m - distance_planned_m) / max(distance_planned_m, _MIN_PLANNED_DISTANCE_M)

    return RunMetrics(
        zmp_error_rms_mm=1e3 * _rms(error_m),
        zmp_error_max_mm=1e3 * _max(error_m),
        zmp_margin_min_mm=1e3 * float(np.min(margins_m)) if margins_m else math.nan,
        ft_zmp_rms_mm=1e3 * _rms(ft_error_m),
        distance_m=distance_m,
        distance_planned_m=distance_planned_m,
        distance_error_ratio=float(ratio),
        sim_time_s=float(series.t_s[-1]) if n else math.nan,
        samples=n,
        contact_samples=int(np.count_nonzero(has_zmp)),
        foot_contacts=foot_contact_onsets(series.feet_touching),
        touchdowns_early=int(np.count_nonzero(dt < 0)),
        touchdowns_late=int(np.count_nonzero(dt > 0)),
    )


def foot_contact_onsets(touching: np.ndarray | None) -> int:
    """How many times the soles came into contact (a period touching after one not)."""
    if touching is None or len(touching) == 0:
        return 0
    t = np.asarray(touching, dtype=bool)
    return int(t[0]) + int(np.count_nonzero(t[1:] & ~t[:-1]))
