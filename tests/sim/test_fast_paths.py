"""The fast paths through mink's and numpy's private names are all taken.

An upgrade of mink or numpy that moves one of them makes walker fall back to the public
call: the same numbers, a slower loop. This test fails loudly when that happens, naming
what moved (``walker/control/fast_paths.py`` is the one place to mend).
"""

from __future__ import annotations

import numpy as np
import pytest

from walker.control import fast_paths

pytestmark = pytest.mark.sim


def test_every_fast_path_is_available() -> None:
    missing = fast_paths.missing()
    assert not missing, f"these fast paths fell back to the public calls: {missing}"


def test_the_loop_ik_takes_the_direct_qp(robot) -> None:
    from walker.control.ik import LoopIk

    assert LoopIk(robot)._direct, "LoopIk fell back to mink.solve_ik (fast_paths.mink_direct_qp)"


# The gufunc warns on a singular matrix before the fallback raises (the loop never
# meets one: a sole Jacobian's base block is a rigid transform).
@pytest.mark.filterwarnings("ignore:invalid value encountered in solve1")
def test_solve_vector_is_numpys_solve_to_the_bit() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        A, b = rng.normal(size=(6, 6)), rng.normal(size=6)
        assert fast_paths.solve_vector(A, b).tobytes() == np.linalg.solve(A, b).tobytes()
    with pytest.raises(np.linalg.LinAlgError):
        fast_paths.solve_vector(np.zeros((3, 3)), np.ones(3))
