"""The GIFs the README shows, made with ``kinlib.export_gif`` and the reference.

::

    python -m autograder.lab.readme_gifs            # writes docs/gifs/*.gif (make gifs)
    python -m autograder.lab.readme_gifs some/dir   # elsewhere

``GIFS`` names each GIF and the function that makes its frames; each returns
``(rig, poses, options)``, the arguments of ``export_gif``. Everything is
deterministic, so regenerating gives the same frame count and size
(tests/kinlib/test_export_gif.py). The GIFs: hand-keyframes.gif (the hand's
Catmull-Rom keyframes), tentacle-twist-lbs.gif and tentacle-twist-dqs.gif
(one joint twisted to 180°: linear blend skinning collapses, dual quaternions
keep the volume), lamp-ik.gif (the lamp's target moved round a circle, 5 steps
of projected gradient descent per move).
Design notes: docs/internals.md, section autograder/lab/readme_gifs.py.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import kinlib
from kinlib import workbook
from kinlib.export_gif import export_gif

from .. import reference

FOLDER = Path(__file__).resolve().parents[2] / "docs" / "gifs"
FPS = 12
SIZE = (400, 300)
TWIST_JOINT = 8           # the tentacle's bone twisted in the candy-wrapper GIFs


def hand_keyframes():
    """The hand's own animation, sampled at FPS with the (reference) Catmull-Rom."""
    from kinlib.views import KeyframePlayer

    hand = kinlib.bundled_rig("hand")
    player = KeyframePlayer(hand)
    times = np.linspace(0.0, hand.duration, int(round(hand.duration * FPS)) + 1)
    poses = np.array([player.angles_at(t) for t in times])
    return hand, poses, dict(title="hand: keyframes, Catmull-Rom", elevation=20, azimuth=-110)


def tentacle_twist(skinning):
    """The tentacle laid flat (its root bent -90°), joint TWIST_JOINT twisted 0 -> 180°."""
    tentacle = kinlib.bundled_rig("tentacle")
    twist = np.concatenate([np.linspace(0.0, 180.0, 19), np.full(6, 180.0)])
    poses = np.zeros((len(twist), 3 * len(tentacle.skeleton)))
    poses[:, 1] = -90.0                                # lie down along x
    poses[:, 3 * TWIST_JOINT] = twist
    name = {"lbs": "linear blend", "dqs": "dual quaternion"}[skinning]
    return tentacle, poses, dict(skinning=skinning, size=(480, 200), elevation=12, azimuth=-80, zoom=0.7,
                                 title=f"tentacle twisted 180°: {name} skinning")


def lamp_ik_session(moves=36, iterations=5):
    """ik_demo on the desk lamp, its target moved round a circle; the demo's history."""
    from kinlib.views import ik_demo

    lamp = kinlib.bundled_rig("desk-lamp")
    demo = ik_demo(lamp, iterations=iterations)
    start = demo.targets.targets                       # (1, 3): the effector at rest
    radius = 0.25 * demo.view.scale
    for angle in np.linspace(0.0, 2 * np.pi, moves):
        offset = radius * np.array([np.sin(angle), np.cos(angle) - 1.0, 0.5 * np.sin(angle)])
        demo.targets.set_targets(start + offset)
    return lamp, np.array(demo.history), dict(title=f"desk lamp: IK, {iterations} descent steps per move",
                                               elevation=20, azimuth=-50)


GIFS = {
    "hand-keyframes.gif": hand_keyframes,
    "tentacle-twist-lbs.gif": lambda: tentacle_twist("lbs"),
    "tentacle-twist-dqs.gif": lambda: tentacle_twist("dqs"),
    "lamp-ik.gif": lamp_ik_session,
}


def write_gif(name: str, folder=FOLDER) -> Path:
    """Make GIF ``name`` (a key of GIFS) in ``folder`` with the reference plugged in."""
    if name not in GIFS:
        raise ValueError(f"write_gif: name must be one of {sorted(GIFS)}, got {name!r}")
    workbook.use(reference)
    rig, poses, options = GIFS[name]()
    options = {"fps": FPS, "size": SIZE, **options}
    return export_gif(rig, poses, Path(folder) / name, **options)


def main(argv=None) -> int:
    import argparse
    parser = argparse.ArgumentParser(prog="python -m autograder.lab.readme_gifs",
                                     description="Make the README's GIFs with the reference "
                                                 f"plugged in: {', '.join(GIFS)}.")
    parser.add_argument("folder", nargs="?", type=Path, default=FOLDER,
                        help=f"where they go (default {FOLDER})")
    folder = parser.parse_args(argv).folder
    folder.mkdir(parents=True, exist_ok=True)
    for name in GIFS:
        path = write_gif(name, folder)
        print(f"{path}: {path.stat().st_size / 1e3:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
