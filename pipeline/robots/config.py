"""Robot configuration (``conf/robot/<name>.yaml``): everything retargeting needs to know about a
robot besides its model file. Adding a robot is one such file, no code; see the README.

* ``points``: named points on links, each a link (an MJCF body) and an optional offset in that
  link's frame (metres). Keypoints, bone ends and sole points all refer to these names, so a
  stock MJCF without keypoint bodies works.
* ``keypoints``: SMPL joint -> robot point matched in position (global match).
* ``bones``: ``[human parent, human child, robot parent point, robot child point]`` matched in
  vector and direction (local match).
* ``feet``: the four sole points [left_heel, left_toe, right_heel, right_toe] -> robot point;
  grounded and kept from skating on the human's contact frames.
* ``velocity_limits``: rad/s per joint name, ``default`` for the others.
* ``default_pose`` / ``t_pose``: joint angles (rad) of the rest pose and of the arms-out pose used
  to fit the human body's proportions; unlisted joints are 0.
* ``actuation``: how simulation drives the joints (reflected rotor inertias and the PD design
  rule), see :class:`ActuationConfig`.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class LinkPoint:
    link: str
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class ActuationConfig:
    """Position-controlled joints with armature-based PD gains.

    ``armature`` maps joint-name patterns (``fnmatch``; the first match wins) to the reflected
    rotor inertia of the joint's motor (kg m^2). Each joint gets stiffness ``kp = I w^2`` and
    damping ``kd = 2 zeta I w`` with ``w = 2 pi natural_frequency_hz``: every joint responds like
    a critically (zeta = 1) or over- (zeta > 1) damped second-order system of that bandwidth. A
    policy action of 1 moves a joint's target by ``action_scale * effort_limit / kp`` rad.
    """

    armature: dict[str, float]
    natural_frequency_hz: float = 10.0
    damping_ratio: float = 2.0
    action_scale: float = 0.25


@dataclass(frozen=True)
class RobotConfig:
    name: str
    points: dict[str, LinkPoint]
    keypoints: dict[str, str]
    bones: tuple[tuple[str, str, str, str], ...]
    feet: dict[str, str]
    mjcf: str | None = None
    robot_description: str | None = None
    # the folder holding the MJCF and every file it loads (includes, meshes, textures): the DVC
    # dependency of robot_model@<robot>, so that an edit to any of them reruns it
    model_dir: str | None = None
    limit_factor: float = 0.98
    velocity_limits: dict[str, float] = field(default_factory=dict)
    default_pose: dict[str, float] = field(default_factory=dict)
    default_root_height: float = 0.8
    t_pose: dict[str, float] = field(default_factory=dict)
    orientations: dict[str, str] = field(default_factory=dict)  # SMPL joint: the link its rotation is compared with
    actuation: ActuationConfig | None = None
    # the solver pins joints at their bounds instead of clipping them, in every method with the
    # joint box (retarget.solver.pin_bounds decides for every robot when it is not null): for
    # robots whose narrow joint ranges the steps often cross
    pin_bounds: bool = False
