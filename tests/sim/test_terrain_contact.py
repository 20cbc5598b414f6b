"""A sole on a rough patch of wide cells stands on its whole face, not on one point.

MuJoCo collides a geom with a height field one triangular prism at a time, one contact
or a few each: the builder samples wide cells finely (on the same surface) so that a
sole over one cell still gets its contacts spread under it, and not so finely that
the pair's contacts reach MuJoCo's cap of 50."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from walker.robots import terrain_build
from walker.robots.builder import SOLE_CONTACT
from walker.terrain import Rough, Terrain

pytestmark = pytest.mark.sim

WIDE = Rough(0.3, 1.6, 0.01, width_m=1.2, cell_m=0.4, ramp_m=0.0, seed=5)  # 0.4 x 0.4 m cells
OBLONG = dataclasses.replace(WIDE, width_m=1.0)  # 0.4 x 0.5 m cells
SOLE_HALF_M = (0.12, 0.07)  # HRP-2L's sole
AT = (0.9, 0.1)  # where the sole rests
RAY_TOL_M = 1e-6  # the height field is stored in float32
MAX_CONTACTS = 50  # MuJoCo's mjMAXCONPAIR


def _sole_on(rough: Rough) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """A free sole-sized box dropped 2 cm onto the patch, after 1 s."""
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1])
    terrain_build.add_terrain(spec, Terrain((rough,)), SOLE_CONTACT, "floor")
    x, y = AT
    z = float(rough.height_m(np.array(x), np.array(y))) + 0.03
    sole = spec.worldbody.add_body(name="sole", pos=[x, y, z])
    sole.add_freejoint()
    sole.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[*SOLE_HALF_M, 0.01], mass=30.0,
                  **SOLE_CONTACT)  # fmt: skip
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=500)
    return model, data


def _contacts(model: mujoco.MjModel, data: mujoco.MjData) -> list[np.ndarray]:
    body = model.body("sole").id
    return [c.pos[:2].copy() for c in data.contact[: data.ncon]
            if body in (model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2])]  # fmt: skip


def _points(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    return np.unique(np.round(np.array(_contacts(model, data)), 4), axis=0)


def _sinking_m(rough: Rough, model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """How far the sole's centre is below the ground under it, m (box: 1 cm half-height)."""
    x, y, z = data.xpos[model.body("sole").id]
    return 0.01 - (z - float(rough.height_m(np.array(x), np.array(y))))


@pytest.mark.parametrize("rough", [WIDE, OBLONG], ids=["square", "oblong"])
def test_a_sole_on_one_wide_cell_rests_on_contacts_spread_under_it(rough: Rough) -> None:
    model, data = _sole_on(rough)
    assert len(_contacts(model, data)) < MAX_CONTACTS  # none dropped
    points = _points(model, data)
    assert len(points) >= 8
    span = points.max(axis=0) - points.min(axis=0)
    # In the sole's own frame the spread is the same to within its small tilt.
    assert span[0] >= 1.5 * SOLE_HALF_M[0] and span[1] >= 1.2 * SOLE_HALF_M[1]
    # At rest, and sunk by the contact's own softness only (under a millimetre).
    assert np.linalg.norm(data.qvel) < 0.01
    assert _sinking_m(rough, model, data) < 1e-3


def test_the_fine_sampling_rests_the_sole_at_least_as_well_as_the_raw_cells(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """What the sampling is for. How a box meets one wide prism of a height field is
    MuJoCo's, and it changed between releases: 4.1 stood the sole on one or two points,
    sunk several millimetres; 4.2 gives a few contacts at its corners. Whatever the
    release, the sampled surface holds the sole at least as well: no deeper, its
    contacts spread no narrower, and at rest."""
    sampled_model, sampled_data = _sole_on(WIDE)
    monkeypatch.setattr(terrain_build, "HFIELD_SPACING_MAX_M", 1.0)
    raw_model, raw_data = _sole_on(WIDE)
    sampled, raw = _points(sampled_model, sampled_data), _points(raw_model, raw_data)
    assert len(sampled) >= len(raw)
    span = lambda p: p.max(axis=0) - p.min(axis=0)  # noqa: E731
    assert np.all(span(sampled) >= span(raw) - 1e-9)
    assert _sinking_m(WIDE, sampled_model, sampled_data) <= _sinking_m(WIDE, raw_model, raw_data)
    assert np.linalg.norm(sampled_data.qvel) < 0.01


@pytest.mark.parametrize("rough", [WIDE, OBLONG], ids=["square", "oblong"])
def test_the_sampled_surface_is_the_terrain_query(rough: Rough) -> None:
    model, data = _sole_on(rough)
    z = rough.elevation_sampled_m(terrain_build.HFIELD_SPACING_MAX_M)
    assert model.hfield_nrow[0] == z.shape[0] and z.shape[0] > rough.shape[0]
    coarse = rough.elevation_m()
    n = (z.shape[1] - 1) // (coarse.shape[1] - 1)
    np.testing.assert_allclose(z[::n, ::n], coarse, atol=1e-15)
    rng = np.random.default_rng(1)
    geom = np.zeros(1, np.int32)
    hfield = model.geom("terrain/0/hfield").id
    half = 0.5 * rough.width_m - 0.05
    for x, y in rng.uniform([0.35, -half], [1.85, half], size=(300, 2)):
        if abs(x - AT[0]) < 0.2 and abs(y - AT[1]) < 0.15:
            continue  # under the sole
        distance = mujoco.mj_ray(model, data, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]),
                                 None, 1, -1, geom)  # fmt: skip
        assert geom[0] == hfield
        assert 1.0 - distance == pytest.approx(float(rough.height_m(x, y)), abs=RAY_TOL_M)
