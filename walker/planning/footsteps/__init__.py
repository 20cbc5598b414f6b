"""Footsteps from the book's walk parameters (sx, sy, stheta).

Frames: world x forward, y left, z up; yaw about +z. A footstep is the pose of the
centre of a sole rectangle on the floor.

For step n the swing foot lands, relative to the support foot and in the frame of
the new heading :math:`\\theta_n = \\theta_{n-1} + s_{\\theta,n}`, at

.. math::

    p_n = p_{n-1} + R(\\theta_n) \\begin{bmatrix} s_{x,n} \\\\ \\pm s_{y,n} \\end{bmatrix}

with the plus sign when the left foot swings (Kajita et al., section 4.3.5). So
``sy`` is the lateral distance between consecutive feet: the stance width when
walking straight, and larger then smaller on alternate steps when side-stepping.

Feasibility (docs/method.md, "Footsteps, schedule and swing"). Every landing is clipped to what
one step can do, never refused. The rules are written in the support sole's *outward*
frame (:class:`PoseInSupport`: forward, lateral towards the landing side, yaw positive
when the landing foot turns away from the support foot), so one set serves both feet:

1. the yaw change is bounded, :math:`|\\psi| \\le` ``stheta_max_rad``;
2. the sole centre stays in the reach box: forward in [``sx_min_m``, ``sx_max_m``],
   lateral in [``stance_width_m - reach_inward_m``, ``sy_max_m``];
3. the landing sole rectangle is at least ``sole_clearance_m`` from the support sole
   (:mod:`walker.planning.sole_geometry`). If not, the step is changed as little as
   bisection finds, never in its forward part ``sx``:

   - a *closing* step (toe-in: the inner front corner swings into the support sole)
     turns less, towards parallel, then if needed widens to the stance width;
   - an *opening* step (its inner heel corner swings in) widens ``sy`` first, then
     if needed turns less.

   Parallel soles at the stance width or wider are always clear (checked when the
   limits are built), so this always ends feasible.

Turning. The foot on the side of the turn opens; the other closes, and closing is
limited by rule 3 (about 5 deg at the stance width). The turn a step could not make is
its *yaw deficit*, handed to the next step (``yaw_deficit_rad``), so that the next
opening step makes it up and a sequence reaches the commanded heading
:math:`\\sum s_\\theta`. Turning in place by 15 deg a step thus alternates an opening
step of 25 deg (widened to clear the heel) and a closing step of 5 deg. The deficit is
capped at one step's yaw bound; a stop step drops it (it closes the feet parallel to
the support).

The package, one idea a module: :mod:`.footstep` (sides, footsteps, the stance),
:mod:`.parameters` (walk parameters, reach and rate limits), :mod:`.clip_records`
(what clipping did), :mod:`.support_frame` (the outward frame, sole separation),
:mod:`.feasibility` (rules 1-3) and :mod:`.planner` (the planners).
"""

from walker.planning.footsteps.clip_records import (
    ClippedStep,
    ClipReason,
    FootstepPlan,
    StepClip,
)
from walker.planning.footsteps.feasibility import (
    PoseMaker,
)
from walker.planning.footsteps.footstep import (
    Footstep,
    Side,
    other_side,
    stance_footsteps,
)
from walker.planning.footsteps.parameters import (
    StepLimits,
    StepRateLimits,
    WalkParameters,
    check_finite,
    check_reach,
)
from walker.planning.footsteps.planner import (
    clip_footstep,
    next_footstep,
    next_footstep_clipped,
    offset_footstep,
    plan_footsteps,
    plan_footsteps_clipped,
)
from walker.planning.footsteps.support_frame import (
    PoseInSupport,
    pose_in_support,
    sole_rectangle,
    sole_separation_m,
    turn_kind,
)

__all__ = [
    "ClipReason",
    "ClippedStep",
    "Footstep",
    "FootstepPlan",
    "PoseInSupport",
    "PoseMaker",
    "Side",
    "StepClip",
    "StepLimits",
    "StepRateLimits",
    "WalkParameters",
    "check_finite",
    "check_reach",
    "clip_footstep",
    "next_footstep",
    "next_footstep_clipped",
    "offset_footstep",
    "other_side",
    "plan_footsteps",
    "plan_footsteps_clipped",
    "pose_in_support",
    "sole_rectangle",
    "sole_separation_m",
    "stance_footsteps",
    "turn_kind",
]
