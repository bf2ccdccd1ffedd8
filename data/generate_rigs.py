"""Generate the project's own rigs: robot-arm, desk-lamp, hand and tentacle.

Run it from the repository's root::

    python -m data.generate_rigs            # writes into data/
    python -m data.generate_rigs --out DIR  # writes into DIR

``generate(out_dir)`` builds each rig of ``kinlib.BUNDLED_RIGS`` with the function
of its name (``desk-lamp``: ``desk_lamp()``) and writes it with ``kinlib.write_rig``:
``NAME.json`` (skeleton, animation, IK effectors, each bone's ``name`` from
``BONE_NAMES``), ``NAME.ply`` (binary mesh) and ``NAME.dmat`` (skinning weights).
It is deterministic (no randomness, no clock): two runs write byte-identical files,
so ``data/`` can always be rebuilt from this script alone. Conventions are those
of ``kinlib.conventions``.
Design notes: docs/internals.md, section data/generate_rigs.py.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from kinlib import BUNDLED_RIGS, Bone, Rig, children, write_rig
from kinlib.write_rig import _one_item_per_line   # write_rig's layout, kept for the names

from .rig_meshes import Part, assemble, capsule, disc, ellipsoid, shade

DATA_DIR = Path(__file__).resolve().parent

UP = np.array([0.0, 1.0, 0.0])  # the rigs stand on the plane y = 0, like the course's
Z_AXIS = np.array([0.0, 0.0, 1.0])


# ---- bones -------------------------------------------------------------------

def unit(vector):
    """``vector`` scaled to length 1."""
    vector = np.asarray(vector, dtype=float)
    return vector / np.sqrt(np.sum(vector * vector))


def rest_frame(tail, direction, hinge_axis):
    """The rest transform of a bone.

    Parameters
    ----------
    tail : (3,) array
        Rest position of the bone's tail.
    direction : (3,) array
        Direction from tail to tip; becomes the canonical x-axis.
    hinge_axis : (3,) array
        Axis of the bone's bend; its part perpendicular to ``direction``
        becomes the canonical z-axis. A positive bend turns the tip toward
        ``cross(hinge_axis, direction)``.

    Returns
    -------
    rest_T : (4, 4) array
        Rigid: columns x, y = z × x, z, and the tail.
    """
    x = unit(direction)
    hinge_axis = np.asarray(hinge_axis, dtype=float)
    z = unit(hinge_axis - np.sum(hinge_axis * x) * x)
    y = np.cross(z, x)
    rest_T = np.eye(4)
    rest_T[:3, 0], rest_T[:3, 1], rest_T[:3, 2], rest_T[:3, 3] = x, y, z, tail
    return rest_T


def tip_of(bone):
    """Rest position of a bone's tip, ``rest_T @ [length, 0, 0, 1]``."""
    return bone.rest_T[:3, 3] + bone.length * bone.rest_T[:3, 0]


def limits(twist=(0, 0), bend=(0, 0), twist2=(0, 0)):
    """Joint limits in degrees as ``(xzx_min, xzx_max)``.

    Each argument is a ``(low, high)`` range of one Euler angle; the default
    ``(0, 0)`` locks that angle. ``math.inf`` means no limit.
    """
    return ((twist[0], bend[0], twist2[0]), (twist[1], bend[1], twist2[1]))


def add_bone(skeleton, parent, direction, length, hinge_axis, joint_limits, tail=None):
    """Append a bone to ``skeleton`` and return its index.

    The bone's tail is its parent's rest tip, or ``tail`` for a root
    (``parent == -1``). Every bone gets its own column of the weights: its
    ``weight_index`` is its index. See ``rest_frame`` for ``direction`` and
    ``hinge_axis`` and ``limits`` for ``joint_limits``.
    """
    if parent >= 0:
        tail = tip_of(skeleton[parent])
    xzx_min, xzx_max = joint_limits
    skeleton.append(Bone(parent_index=parent, weight_index=len(skeleton),
                         rest_T=rest_frame(tail, direction, hinge_axis), length=length,
                         xzx_min=xzx_min, xzx_max=xzx_max))
    return len(skeleton) - 1


def add_chain(skeleton, parent, direction, lengths, hinge_axis, joint_limits, tail=None):
    """Append straight bones of ``lengths``, each the child of the one before.

    Returns the list of their indices. ``joint_limits`` applies to every bone
    of the chain, or is a list with one entry per bone.
    """
    if not isinstance(joint_limits, list):
        joint_limits = [joint_limits] * len(lengths)
    chain = []
    for length, joint in zip(lengths, joint_limits):
        bone = add_bone(skeleton, parent, direction, length, hinge_axis, joint, tail)
        chain.append(bone)
        parent = bone
    return chain


# ---- keyframe animations ----------------------------------------------------------

def bend_keys(*keys):
    """Keyframes ``(t, [0, bend, 0])`` from pairs ``(t in s, bend in degrees)``."""
    return [(float(t), np.array([0.0, bend, 0.0])) for t, bend in keys]


def twist_keys(*keys):
    """Keyframes ``(t, [twist, 0, 0])`` from pairs ``(t in s, twist in degrees)``."""
    return [(float(t), np.array([twist, 0.0, 0.0])) for t, twist in keys]


# ---- the four rigs ------------------------------------------------------------------

def robot_arm():
    """An industrial robot arm standing straight up at rest: 7 bones.

    Bones: a fixed pedestal, a turntable (twist about the vertical), the
    shoulder and the elbow (hinges), a wrist roll (twist), a wrist pitch
    (hinge) and a tool flange that rolls without limit. All hinges bend about
    the world z-axis at rest, so the arm swings in one plane, which the
    turntable turns. A six-second animation moves every joint but the pedestal.

    The pedestal disc stands on the floor y = 0; the root's tail is 1 cm
    above it, inside the disc rather than on its surface.
    """
    skeleton = []
    pedestal = add_bone(skeleton, -1, UP, 0.04, Z_AXIS, limits(), tail=0.01 * UP)
    turntable = add_bone(skeleton, pedestal, UP, 0.07, Z_AXIS, limits(twist=(-170, 170)))
    shoulder = add_bone(skeleton, turntable, UP, 0.30, Z_AXIS, limits(bend=(-90, 90)))
    elbow = add_bone(skeleton, shoulder, UP, 0.26, Z_AXIS, limits(bend=(-135, 135)))
    wrist_roll = add_bone(skeleton, elbow, UP, 0.06, Z_AXIS, limits(twist=(-180, 180)))
    wrist_pitch = add_bone(skeleton, wrist_roll, UP, 0.07, Z_AXIS, limits(bend=(-110, 110)))
    tool = add_bone(skeleton, wrist_pitch, UP, 0.04, Z_AXIS,
                    limits(twist=(-math.inf, math.inf)))

    parts = [
        Part(*disc(skeleton[pedestal], -0.01, 0.03, 0.11, spacing=0.02), bones=(pedestal,)),
        Part(*disc(skeleton[turntable], -0.01, 0.06, 0.075, spacing=0.02), bones=(turntable,)),
        robot_link(skeleton, shoulder, 0.045, 0.038),
        robot_link(skeleton, elbow, 0.038, 0.032),
        robot_link(skeleton, wrist_roll, 0.030, 0.030),
        robot_link(skeleton, wrist_pitch, 0.028, 0.026),
        Part(*disc(skeleton[tool], -0.005, 0.045, 0.03, spacing=0.01), bones=(tool,)),
        gripper_finger(skeleton, tool, side=-1),
        gripper_finger(skeleton, tool, side=+1),
    ]
    V, F, W = assemble(parts, skeleton)

    fk_anim = [[] for _ in skeleton]
    fk_anim[turntable] = twist_keys((0, 0), (1.5, 60), (3, 90), (4.5, -45), (6, 0))
    fk_anim[shoulder] = bend_keys((0, 0), (1, 30), (3, 45), (5, 10), (6, 0))
    fk_anim[elbow] = bend_keys((0, 0), (1, 60), (2.5, 90), (4, 45), (6, 0))
    fk_anim[wrist_roll] = twist_keys((0, 0), (2, 90), (4, -90), (6, 0))
    fk_anim[wrist_pitch] = bend_keys((0, 0), (1.5, -45), (3, 30), (4.5, -30), (6, 0))
    fk_anim[tool] = twist_keys((0, 0), (6, 720))  # two full turns
    return Rig(V=V, F=F, skeleton=skeleton, W=W, fk_anim=fk_anim, name="robot-arm")


def robot_link(skeleton, j, start_radius, end_radius):
    """A capsule around bone ``j`` that blends with its parent and child at the joints."""
    neighbours = (skeleton[j].parent_index, j) + tuple(children(skeleton)[j])
    return Part(*capsule(skeleton[j], 0.0, skeleton[j].length, start_radius, end_radius,
                         spacing=0.01, cap_rings=10), bones=neighbours, blend_width=0.05)


def gripper_finger(skeleton, tool, side):
    """A small capsule beside the tool's axis, moved ``side * 2 cm`` along
    the tool's canonical y-axis; it shows the tool's roll."""
    V, F = capsule(skeleton[tool], 0.03, 0.09, 0.008, 0.006, spacing=0.01, segments=16,
                   cap_rings=4)
    return Part(V + side * 0.02 * skeleton[tool].rest_T[:3, 1], F, bones=(tool,))


def desk_lamp():
    """A desk lamp: swivelling base, lower arm, upper arm and head, 4 bones.

    The arms are bent at rest (up and forward, then forward and down); their
    hinges bend about the world z-axis. The head carries the shade; the IK
    effector is the head bone's tip, inside the mouth of the shade. No
    animation. As for the robot arm, the base disc stands on the floor and
    the root's tail is 1 cm above it.
    """
    skeleton = []
    base = add_bone(skeleton, -1, UP, 0.04, Z_AXIS, limits(twist=(-150, 150)), tail=0.01 * UP)
    lower_arm = add_bone(skeleton, base, (1, 3, 0), 0.32, Z_AXIS, limits(bend=(-60, 45)))
    upper_arm = add_bone(skeleton, lower_arm, (3, -1, 0), 0.30, Z_AXIS, limits(bend=(-80, 100)))
    head = add_bone(skeleton, upper_arm, (1, -3, 0), 0.07, Z_AXIS,
                    limits(twist=(-60, 60), bend=(-90, 60)))

    def arm(j, bones):
        return Part(*capsule(skeleton[j], 0.0, skeleton[j].length, 0.014, 0.014,
                             spacing=0.006, cap_rings=10), bones=bones, blend_width=0.03)

    parts = [
        Part(*disc(skeleton[base], -0.01, 0.02, 0.10, spacing=0.01), bones=(base,)),
        Part(*capsule(skeleton[base], 0.0, skeleton[base].length, 0.02, 0.02, spacing=0.01),
             bones=(base,)),
        arm(lower_arm, bones=(base, lower_arm, upper_arm)),
        arm(upper_arm, bones=(lower_arm, upper_arm, head)),
        Part(*shade(skeleton[head], -0.02, 0.09, 0.02, 0.07, spacing=0.01, segments=40),
             bones=(head,)),
    ]
    V, F, W = assemble(parts, skeleton)
    return Rig(V=V, F=F, skeleton=skeleton, W=W, ik_constraints=[head], name="desk-lamp")


# The hand is a right hand, palm down (back of the hand up, +y), fingers
# along +x, thumb toward -z, its wrist joint at the origin. Per finger: the
# knuckle (rest tip of the metacarpal), the direction of the straight finger
# at rest, the lengths of its three phalanges, its radius at the knuckle and
# at the fingertip.
FINGERS = {
    "index": ((0.082, 0.0, -0.024), (1.0, 0.0, -0.10), (0.040, 0.024, 0.019), 0.0085, 0.0068),
    "middle": ((0.086, 0.0, -0.006), (1.0, 0.0, -0.02), (0.045, 0.028, 0.021), 0.0088, 0.0070),
    "ring": ((0.082, 0.0, 0.012), (1.0, 0.0, 0.06), (0.042, 0.026, 0.020), 0.0082, 0.0066),
    "little": ((0.074, 0.0, 0.028), (1.0, 0.0, 0.15), (0.032, 0.020, 0.018), 0.0072, 0.0058),
}
# The thumb starts at the wrist joint: its direction, the lengths of its
# metacarpal and two phalanges, its radius at the wrist and at the tip, and
# the way it curls (toward the palm and across it).
THUMB = ((4.0, -1.0, -4.0), (0.045, 0.032, 0.027), 0.011, 0.0075, (0.0, -1.0, 1.0))
PALM_SIDE = -UP  # the fingers curl toward the palm, i.e. down


def curl_axis(direction, toward):
    """Hinge axis such that a positive bend of a bone along ``direction``
    turns its tip toward ``toward`` (see ``rest_frame``)."""
    return np.cross(unit(direction), np.asarray(toward, dtype=float))


def hand():
    """A right hand: a tree of 20 bones.

    The root is the wrist, a short bone ending at the wrist joint (the
    origin). Five bones branch from its tip: the thumb's metacarpal and the
    four metacarpals of the fingers, inside the palm. The thumb continues
    with two phalanges, each finger with three. Every bend curls toward the
    palm. The five fingertip bones are the IK effectors. The animation makes
    a fist, little finger first, and opens the hand again.
    """
    skeleton = []
    wrist = add_bone(skeleton, -1, (1, 0, 0), 0.04, curl_axis((1, 0, 0), PALM_SIDE),
                     limits(twist=(-80, 80), bend=(-60, 70)), tail=(-0.04, 0.0, 0.0))
    wrist_joint = tip_of(skeleton[wrist])

    thumb_direction, thumb_lengths, thumb_radius, thumb_tip_radius, thumb_curl = THUMB
    thumb = add_chain(skeleton, wrist, thumb_direction, thumb_lengths,
                      curl_axis(thumb_direction, thumb_curl),
                      [limits(twist=(-30, 30), bend=(-15, 45)),
                       limits(bend=(-10, 60)), limits(bend=(-10, 80))])
    fingers = {}  # name: [metacarpal, three phalanges]
    for name, (knuckle, direction, lengths, _, _) in FINGERS.items():
        palm_direction = np.array(knuckle) - wrist_joint
        metacarpal = add_bone(skeleton, wrist, palm_direction,
                              np.sqrt(np.sum(palm_direction**2)),
                              curl_axis(palm_direction, PALM_SIDE), limits(bend=(-5, 10)))
        phalanges = add_chain(skeleton, metacarpal, direction, lengths,
                              curl_axis(direction, PALM_SIDE),
                              [limits(bend=(-15, 90)), limits(bend=(-5, 100)),
                               limits(bend=(-5, 80))])
        fingers[name] = [metacarpal] + phalanges

    metacarpals = (thumb[0],) + tuple(chain[0] for chain in fingers.values())
    parts = [
        Part(*capsule(skeleton[wrist], -0.01, skeleton[wrist].length, 0.02, 0.02,
                      spacing=0.005, segments=24, cap_rings=6, flatten=0.75), bones=(wrist,)),
        Part(*ellipsoid(wrist_joint + (0.045, 0.0, 0.0), np.array([0.058, 0.017, 0.042]),
                        rings=42, segments=48),
             bones=(wrist,) + metacarpals, blend_width=0.03),
        Part(*capsule(skeleton[thumb[0]], 0.0, sum(thumb_lengths), thumb_radius,
                      thumb_tip_radius, spacing=0.003, segments=20, cap_rings=6),
             bones=(wrist,) + tuple(thumb), blend_width=0.014),
    ]
    for name, chain in fingers.items():  # one tube over the three phalanges
        _, _, lengths, radius, tip_radius = FINGERS[name]
        parts.append(Part(*capsule(skeleton[chain[1]], 0.0, sum(lengths), radius, tip_radius,
                                   spacing=0.003, segments=16, cap_rings=6),
                          bones=tuple(chain), blend_width=0.01))
    V, F, W = assemble(parts, skeleton)

    fk_anim = [[] for _ in skeleton]
    fist = (75, 90, 60)  # bends of the three phalanges in a fist, degrees
    for order, name in enumerate(("little", "ring", "middle", "index")):
        closed = 1.2 + 0.15 * order  # the time the finger is closed
        for j, bend in zip(fingers[name][1:], fist):
            fk_anim[j] = bend_keys((0, 0), (closed, bend), (3.5, 0))
    for j, bend in zip(thumb, (25, 40, 50)):
        fk_anim[j] = bend_keys((0, 0), (1.8, bend), (3.5, 0))
    fingertips = [thumb[-1]] + [chain[-1] for chain in fingers.values()]
    return Rig(V=V, F=F, skeleton=skeleton, W=W, fk_anim=fk_anim,
               ik_constraints=fingertips, name="hand")


TENTACLE_BONES = 24


def tentacle():
    """A tentacle rising from the ground: a chain of 24 bones.

    The bones get shorter toward the tip (each 0.92 times the one before)
    and the single tube around them tapers linearly. Every joint may bend
    (about the world z-axis at rest) and twist a little. The animation is a
    wave of bends travelling up the tentacle, already under way at t = 0;
    the IK effector is the tip of the last bone.
    """
    bone_count, first_length, ratio = TENTACLE_BONES, 0.075, 0.92
    lengths = [first_length * ratio**j for j in range(bone_count)]
    skeleton = []
    chain = add_chain(skeleton, -1, UP, lengths, Z_AXIS,
                      limits(twist=(-30, 30), bend=(-40, 40)), tail=np.zeros(3))
    tube = capsule(skeleton[0], 0.0, sum(lengths), 0.045, 0.004, spacing=0.005,
                   segments=28, cap_rings=8)
    V, F, W = assemble([Part(*tube, bones=tuple(chain), blend_width=0.015)], skeleton)

    # Bend of bone j at time t: a sine wave travelling up the tentacle, its
    # amplitude growing toward the tip; keys every quarter of a second,
    # rounded to a hundredth of a degree.
    period, bones_per_wave = 2.0, 12.0
    times = np.arange(17) * 0.25
    fk_anim = []
    for j in chain:
        amplitude = 10.0 + 12.0 * j / (bone_count - 1)
        bends = np.round(amplitude * np.sin(2 * np.pi * (times / period - j / bones_per_wave)), 2)
        fk_anim.append(bend_keys(*zip(times.tolist(), bends.tolist())))
    return Rig(V=V, F=F, skeleton=skeleton, W=W, fk_anim=fk_anim,
               ik_constraints=[chain[-1]], name="tentacle")


# File name of each rig (kinlib.BUNDLED_RIGS, the one list) and the function that builds it,
# named after it.
RIGS = {name: globals()[name.replace("-", "_")] for name in BUNDLED_RIGS}

# Each rig's bone names, in the order its function adds the bones.
BONE_NAMES = {
    "robot-arm": ("pedestal", "turntable", "shoulder", "elbow", "wrist roll", "wrist pitch", "tool"),
    "desk-lamp": ("base", "lower arm", "upper arm", "head"),
    # the wrist, the thumb's three bones, then per finger its metacarpal (0, in the palm)
    # and its three phalanges (3 is the fingertip)
    "hand": (("wrist", "thumb 1", "thumb 2", "thumb 3")
             + tuple(f"{finger} {j}" for finger in FINGERS for j in range(4))),
    "tentacle": tuple(f"segment {i + 1}" for i in range(TENTACLE_BONES)),
}


def write_names(path: Path, names) -> None:
    """Add ``name`` to every bone of the rig file ``path`` (as write_rig lays it out)."""
    doc = json.loads(path.read_text(encoding="utf-8"))
    if len(names) != len(doc["bones"]):
        raise ValueError(f"{path.name}: BONE_NAMES has {len(names)} names for {len(doc['bones'])} bones")
    doc["bones"] = [{"name": label, **bone} for label, bone in zip(names, doc["bones"])]
    path.write_text(_one_item_per_line(doc) + "\n", encoding="utf-8")


def generate(out_dir=DATA_DIR):
    """Write every rig into ``out_dir``; return the list of files written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, build in RIGS.items():
        files = write_rig(out_dir / f"{name}.json", build())
        write_names(files[0], BONE_NAMES[name])
        written += files
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m data.generate_rigs",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=DATA_DIR,
                        help="folder to write the rigs into (default: %(default)s)")
    args = parser.parse_args(argv)
    for path in generate(args.out):
        print(path)


if __name__ == "__main__":
    main()
