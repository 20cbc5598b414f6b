"""Known terrain targets on a synthetic swing, and the virtual-plane ZMP (no MuJoCo)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from walker.control.measurement import virtual_plane_zmp
from walker.control.targets import BodyTargets
from walker.control.terrain_targets import KnownTerrainTargets
from walker.planning.support import SupportPhase
from walker.terrain import Slope, Stairs, Terrain

SIDES = ("left", "right")

SOLE_LENGTH_M = 0.24
CLEARANCE_M = 0.03
N = 161  # samples: 20 double support, 120 swing of the left foot, 21 double support
X0, X1 = 0.45, 0.95  # the left sole lifts off on the floor and lands on the second tread


def _pattern() -> SimpleNamespace:
    support = np.full(N, SupportPhase.DOUBLE, dtype=int)
    support[20:140] = SupportPhase.RIGHT
    s = np.clip((np.arange(N) - 19) / 121.0, 0.0, 1.0)
    left = np.zeros((N, 4))
    left[:, 0] = X0 + (X1 - X0) * s
    left[:, 1] = 0.08
    right = np.zeros((N, 4))
    right[:, 0], right[:, 1] = 0.7, -0.08
    sampled = SimpleNamespace(support=support, left_foot=left, right_foot=right)
    return SimpleNamespace(t=np.arange(N) * 0.005, sampled=sampled)


def _targets(pattern: SimpleNamespace, k: int) -> BodyTargets:
    soles = {"left": pattern.sampled.left_foot[k].copy(), "right": pattern.sampled.right_foot[k]}
    return BodyTargets(np.array([0.6, 0.0, 0.65]), 0.0, soles)


STAIRS = Terrain((Stairs(0.575, 0.1, 0.25, 4, known=True),))


def test_supporting_soles_stand_on_their_treads_and_the_pelvis_on_the_mean() -> None:
    pattern = _pattern()
    known = KnownTerrainTargets(STAIRS, CLEARANCE_M, SOLE_LENGTH_M)
    start, _ = known.apply(pattern, 0, _targets(pattern, 0))
    end, _ = known.apply(pattern, N - 1, _targets(pattern, N - 1))
    assert start.soles["left"][2] == 0.0 and start.soles["right"][2] == pytest.approx(0.1)
    assert end.soles["left"][2] == pytest.approx(0.2)
    assert start.p_world_pelvis[2] == pytest.approx(0.65 + 0.05)
    assert end.p_world_pelvis[2] == pytest.approx(0.65 + 0.15)


def test_the_swing_clears_every_edge_and_ends_at_rest() -> None:
    pattern = _pattern()
    known = KnownTerrainTargets(STAIRS, CLEARANCE_M, SOLE_LENGTH_M)
    path = np.array(
        [known.apply(pattern, k, _targets(pattern, k))[0].soles["left"] for k in range(N)]
    )
    crossings = 0
    for x, z in path[:, [0, 2]]:
        ground = [float(STAIRS.height_m(x + d, 0.08)) for d in np.linspace(-0.12, 0.12, 25)]
        assert z >= max(ground) - 1e-12, f"the sole at x = {x:.3f} m is in the ground"
        if max(ground) > min(ground):  # over an edge, heel to toe: well clear of it
            assert z > max(ground) + 0.01, f"the sole at x = {x:.3f} m scrapes an edge"
            crossings += 1
    assert crossings > 10
    assert path[:, 2].max() == pytest.approx(0.2 + CLEARANCE_M, abs=1e-9)
    # Zero velocity at lift-off and touchdown (the quintic's flat ends).
    dt = 0.005
    assert np.abs(np.diff(path[18:21, :3], axis=0)).max() / dt < 0.01
    assert np.abs(np.diff(path[139:142, :3], axis=0)).max() / dt < 0.01
    # The pelvis rises smoothly: z_g has no jump.
    z_g = [known.ground_reference_m(pattern, k, _targets(pattern, k)) for k in range(N)]
    assert np.abs(np.diff(z_g)).max() < 0.002


def test_a_sole_on_a_slope_is_pitched_with_it() -> None:
    theta = math.radians(10.0)
    terrain = Terrain((Slope(0.5, theta, 1.0, known=True),))
    pattern = _pattern()
    known = KnownTerrainTargets(terrain, CLEARANCE_M, SOLE_LENGTH_M)
    lifted, pitch = known.apply(pattern, 0, _targets(pattern, 0))
    assert pitch["right"] == pytest.approx(-theta, abs=1e-12)  # toe up
    assert lifted.soles["right"][2] == pytest.approx(0.2 * math.tan(theta), abs=1e-12)
    assert pitch["left"] == 0.0


def test_flat_floor_swings_keep_the_plan() -> None:
    pattern = _pattern()
    known = KnownTerrainTargets(Terrain((Stairs(5.0, 0.1, 0.25, 2, known=True),)), 0.03, 0.24)
    for k in (0, 60, 100, N - 1):
        lifted, _ = known.apply(pattern, k, _targets(pattern, k))
        np.testing.assert_array_equal(lifted.soles["left"], pattern.sampled.left_foot[k])


def test_virtual_plane_zmp_is_the_total_wrench_on_that_plane() -> None:
    """Two soles 0.1 m apart in height: the moments of the total wrench about the ZMP
    on the plane at the mean height vanish."""
    f1, p1 = np.array([20.0, 5.0, 300.0]), np.array([0.7, 0.08, 0.1])
    f2, p2 = np.array([-10.0, 0.0, 200.0]), np.array([0.95, -0.08, 0.2])
    zmp = virtual_plane_zmp([(f1, p1), (f2, p2)])
    assert zmp is not None
    z_v = (300 * 0.1 + 200 * 0.2) / 500
    moment = sum(np.cross(p - np.array([*zmp, z_v]), f) for f, p in ((f1, p1), (f2, p2)))
    np.testing.assert_allclose(moment[:2], 0.0, atol=1e-12)
    assert virtual_plane_zmp([]) is None
    # One sole: its CoP.
    one = virtual_plane_zmp([(f1, p1)])
    assert one is not None
    np.testing.assert_allclose(one, p1[:2], atol=1e-15)


def test_the_horizon_the_correction_reads_is_the_loops_targets_at_every_sample() -> None:
    """The multi-body correction moves the horizon as the loop moves the robot: the
    lifted horizon (one pass over every sample) is, sample by sample, the lift of that
    sample alone, which :meth:`apply` gives the loop for targets off the plan."""
    pattern = _pattern()
    known = KnownTerrainTargets(STAIRS, CLEARANCE_M, SOLE_LENGTH_M)
    horizon = known.horizon(pattern)
    assert known.horizon(pattern) is horizon  # kept for the correction's iterations
    for k in range(N):
        targets = _targets(pattern, k)
        one = known.lift(pattern, np.array([k]), {s: targets.soles[s][None] for s in SIDES})
        for side in SIDES:
            np.testing.assert_array_equal(horizon.soles[side][k], one.soles[side][0])
            assert horizon.pitch_rad[side][k] == one.pitch_rad[side][0]
        assert horizon.pelvis_lift_m[k] == one.pelvis_lift_m[0]
        # The loop's targets on the plan read the horizon; off it, the lift of the sample.
        moved = BodyTargets(targets.p_world_pelvis, 0.0, dict(targets.soles))
        moved.soles["right"] = targets.soles["right"] + np.array([0.0, 1e-9, 0.0, 0.0])
        for lifted, _ in (known.apply(pattern, k, targets), known.apply(pattern, k, moved)):
            assert lifted.soles["left"] == pytest.approx(one.soles["left"][0], abs=1e-8)
            lift = lifted.p_world_pelvis[2] - targets.p_world_pelvis[2]
            assert lift == pytest.approx(float(one.pelvis_lift_m[0]), abs=1e-12)
    # The swing's ground blends from the floor to the second tread; the support's is its tread.
    assert horizon.ground_m["left"][0] == 0.0 and horizon.ground_m["left"][-1] == pytest.approx(0.2)
    assert np.all(horizon.ground_m["right"] == pytest.approx(0.1))
