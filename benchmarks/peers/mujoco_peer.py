"""A MuJoCo peer of bottlegym's Peg-in-Hole and Pick-Up scenes, for comparison only.

The same scenes as ``env/src`` (rapier3d-f64 0.36), rebuilt in MuJoCo (PyPI ``mujoco``, Python
API) from the same configuration TOML (``bottlegym.PegInHoleEnv().config_toml`` /
``PickUpEnv``): the same geometry, masses, friction, time step and substeps, the same scripted
motions and the same outcome rules. Every number comes from the TOML; nothing is fitted to
bottlegym's results.

What is replicated, and from where:

* ``bottle.rs``: the four convex hulls of the revolved profile (body with heel and shoulder,
  neck, bead, cap), ``segments`` sides on the equal-area radius, the square bottom ring; MuJoCo
  takes the convex hull of each vertex cloud, as parry does. Mass, centre of mass and the
  thin-shell inertia are set explicitly on the body (the hulls carry no mass), as in rapier.
* ``deposit_crate.rs``: floor, outer walls and crossing dividers as boxes on one free body with
  uniform density (crossings counted twice, as in rapier); the hole frame of the target cell.
* ``scene.rs``: the fixed table slab with its top at z = 0; the kinematic gripper; the fork's
  palm and prongs; the compliant grasp (see deviations).
* ``trajectory.rs``: min-jerk segments ``s = 10τ³ − 15τ⁴ + 6τ⁵``, straight-line + slerp
  interpolation, the pivot segment, ``move_at``/``pivot_at`` durations (slower of the average
  linear and angular speeds, at least ``min_phase_s``), holds.
* ``peg_in_hole.rs`` / ``pick_up.rs``: each action's phases and parameters, planned in the
  perceived frames and executed in the true world; the template worlds settled for 0.25 s; the
  success rules, the peak bottle-crate force (mean over each 1/240 s step, capped at 150 N), the
  crate displacement, the grasp score and the failure causes; divergence (non-finite state or
  a body faster than 10 m/s, the angular speed judged at 0.1 m).
* ``sim_world.rs``: kinematic bodies are given the pose at the end of each 1/240 s step and move
  towards it at constant velocity over its substeps, as rapier's position-based kinematic bodies
  do.

Where it deviates, and why (MuJoCo has no exact equivalent, or a different native model):

1. **Kinematic bodies.** MuJoCo has none, and mocap bodies have zero velocity in the contact
   solver (friction and restitution would see a moving fork as still). The gripper and the fork
   are free bodies of 10 t with gravity compensation whose position and velocity are overwritten
   at every 1/240 s step with the planned pose and the velocity that reaches the next one; in
   between they coast, so they follow the same piecewise-linear/constant-angular-rate path as
   rapier's kinematic bodies, and contact forces move them by < 1e-8 m per step.
2. **Grasp.** rapier: force-based joint motors on six axes between the TCP and the neck (spring
   k, damper c, each axis clamped at 80 N or 4 N·m), solved implicitly. MuJoCo: the bottle is a
   child body of the gripper on three slide and three hinge joints through the TCP, each driven
   by a position actuator with the same kp, kv and ``forcerange`` (so the grasp saturates and
   "slips" at the same limits). The springs are explicit in MuJoCo (stable here: ω·h ≤ 1.4 at the
   960 Hz substeps), the dampers implicit (``implicitfast``). The three hinges are an Euler chain
   where rapier uses its own angular decomposition: identical for the small angles of a grasp.
3. **Contact softness.** rapier's soft contacts (240 Hz, ζ = 2; 480 Hz against fixed bodies)
   have no MuJoCo counterpart: MuJoCo's ``solref`` time constant below two substeps is clamped
   (``refsafe``), so contacts use the stiffest safe setting, ``solref = (2·h, 1)`` with
   h = dt/substeps, and ``solimp = (0.95, 0.99, 0.001)``. Contacts are hard-ish penalty-free
   constraints solved by Newton to convergence, not 4 TGS substeps of one iteration.
4. **Friction.** rapier averages the two colliders' coefficients; MuJoCo takes the maximum. Every
   colliding pair is therefore an explicit ``<pair>`` with rapier's average (glass-plastic 0.45,
   glass-table 0.45, plastic-table 0.4, glass-fork 0.4). MuJoCo's cone is elliptic Coulomb
   (``cone="elliptic"``, ``condim=3``); rapier uses its "simplified" friction (one friction and
   one twist row per manifold). No torsional/rolling friction on either side.
5. **Collision detection.** MuJoCo's native convex collider (GJK/EPA with multi-contact) replaces
   parry's manifolds; no speculative margin (rapier predicts contacts 5 mm ahead; MuJoCo's
   velocities here move < 0.2 mm per substep, far below every wall thickness), no contact
   recycling.
6. **Force read-out.** A MuJoCo ``contact`` sensor gives the normal force of every bottle-crate
   contact of a substep; their sum, averaged over the substeps of a step, is that step's force
   (rapier: the step's solver-contact impulses over dt).
7. **Perception.** The peer plans from exact perception by default; a perception error can be
   passed in (the same error frames as bottlegym's ``info``), but bottlegym's noise draws are
   not replicated.
8. **Divergence.** MuJoCo's auto-reset on bad accelerations is disabled, so a blow-up shows as a
   non-finite state or a runaway speed, caught by the same rule as bottlegym's.
9. **Rounding.** The paths are computed with nalgebra's formulas (quaternion exponential,
   ``angle_to`` as ``2·atan2``), so Peg-in-Hole episodes have exactly bottlegym's step count; a
   Pick-Up episode can have one more final hold step, because its planned duration lands on a
   whole number of steps and its last bit depends on the settled bottle pose, which differs
   between the engines by micrometres.

Use::

    peer = PegInHolePeer.from_toml(bottlegym.PegInHoleEnv(preset="v0", noise_model="none").config_toml)
    out = peer.run(0.0035, math.radians(5))          # dict like bottlegym's info
    peer = PickUpPeer.from_toml(bottlegym.PickUpEnv(preset="v0", noise_model="none").config_toml)
    out = peer.run(0.0025, -0.0275, math.radians(-7.5))
"""

from __future__ import annotations

# The code lives in modules beside this one, one concern each (issue #32): ``peer_transforms``
# (rigid transforms), ``peer_paths`` (planned motions), ``peer_scene`` (geometry and MJCF),
# ``peer_episode`` (model, template, kinematic driving, divergence) and ``peer_tasks`` (the two
# peers and their outcome rules). This module keeps the names importers have always used.
from peer_episode import PeerBase
from peer_paths import Path, Pivot, Segment, min_jerk, slerp
from peer_scene import CONTACT_SLOTS, bottle_sections, crate_parts, lathe, peg_in_hole_mjcf, pick_up_mjcf
from peer_tasks import PegInHolePeer, PickUpPeer
from peer_transforms import Iso, q_angle_between, q_from_rotvec, q_to_rotvec, qconj, qmul, qrot, tilt_between

# ``__all__`` names every re-export, so that linters see them as used and ``import *`` gets what
# importers reach for (``slerp`` in control_peer.py and the tests).
__all__ = [
    "CONTACT_SLOTS", "Iso", "Path", "PeerBase", "PegInHolePeer", "PickUpPeer", "Pivot", "Segment",
    "bottle_sections", "crate_parts", "lathe", "min_jerk", "peg_in_hole_mjcf", "pick_up_mjcf",
    "q_angle_between", "q_from_rotvec", "q_to_rotvec", "qconj", "qmul", "qrot", "slerp", "tilt_between",
]
