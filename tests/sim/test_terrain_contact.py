"""A sole on a rough patch of wide cells stands on its whole face, not on one point.

MuJoCo collides a geom with a height field one triangular prism at a time, one contact
each: the builder samples wide cells finely (on the same surface) so that a sole over
one cell still gets its contacts spread under it."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from walker.robots.builder import SOLE_CONTACT
from walker.terrain import Rough, Terrain
from walker.terrain import build as terrain_build

pytestmark = pytest.mark.sim

WIDE = Rough(0.3, 1.6, 0.01, width_m=1.2, cell_m=0.4, ramp_m=0.0, seed=5)
SOLE_HALF_M = (0.12, 0.07)  # HRP-2L's sole
RAY_TOL_M = 1e-6  # the height field is stored in float32


def _sole_on(rough: Rough) -> tuple[mujoco.MjModel, mujoco.MjData]:
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1])
    terrain_build.add_terrain(spec, Terrain((rough,)), SOLE_CONTACT, "floor")
    x, y = 0.9, 0.1
    z = float(rough.height_m(np.array(x), np.array(y))) + 0.03
    sole = spec.worldbody.add_body(name="sole", pos=[x, y, z])
    sole.add_freejoint()
    sole.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[*SOLE_HALF_M, 0.01], mass=30.0,
                  **SOLE_CONTACT)  # fmt: skip
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=500)  # 1 s: dropped 2 cm, settled
    return model, data


def _contact_points(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    body = model.body("sole").id
    points = [c.pos[:2] for c in data.contact[: data.ncon]
              if body in (model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2])]  # fmt: skip
    return np.unique(np.round(np.array(points), 4), axis=0)


def _sinking_m(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """How far the sole's centre is below the ground under it, m (box: 1 cm half-height)."""
    x, y, z = data.xpos[model.body("sole").id]
    return 0.01 - (z - float(WIDE.height_m(np.array(x), np.array(y))))


def test_a_sole_on_one_wide_cell_rests_on_contacts_spread_under_it() -> None:
    model, data = _sole_on(WIDE)
    points = _contact_points(model, data)
    assert len(points) >= 8
    span = points.max(axis=0) - points.min(axis=0)
    # In the sole's own frame the spread is the same to within its small tilt.
    assert span[0] >= 1.2 * SOLE_HALF_M[0] and span[1] >= 1.2 * SOLE_HALF_M[1]
    # At rest, and sunk by the contact's own softness only (under a millimetre).
    assert np.linalg.norm(data.qvel) < 0.01
    assert _sinking_m(model, data) < 1.5e-3


def test_without_the_fine_sampling_it_would_stand_on_a_point(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """What the sampling is for: one prism under the sole, one contact."""
    monkeypatch.setattr(terrain_build, "HFIELD_SPACING_MAX_M", 1.0)
    model, data = _sole_on(WIDE)
    assert len(_contact_points(model, data)) <= 2
    assert np.linalg.norm(data.qvel) > 0.1 and _sinking_m(model, data) > 3e-3  # still rocking


def test_the_sampled_surface_is_the_terrain_query() -> None:
    model, data = _sole_on(WIDE)
    z = WIDE.elevation_sampled_m(terrain_build.HFIELD_SPACING_MAX_M)
    assert model.hfield_nrow[0] == z.shape[0] and z.shape[0] > WIDE.shape[0]
    coarse = WIDE.elevation_m()
    n = (z.shape[1] - 1) // (coarse.shape[1] - 1)
    np.testing.assert_allclose(z[::n, ::n], coarse, atol=1e-15)
    rng = np.random.default_rng(1)
    geom = np.zeros(1, np.int32)
    hfield = model.geom("terrain/0/hfield").id
    for x, y in rng.uniform([0.35, -0.55], [1.85, 0.55], size=(300, 2)):
        if abs(x - 0.9) < 0.2 and abs(y - 0.1) < 0.15:
            continue  # under the sole
        distance = mujoco.mj_ray(model, data, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]),
                                 None, 1, -1, geom)  # fmt: skip
        assert geom[0] == hfield
        assert 1.0 - distance == pytest.approx(float(WIDE.height_m(x, y)), abs=RAY_TOL_M)
