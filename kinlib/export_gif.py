"""export_gif: write an animation of a rig as a GIF (matplotlib, no browser).

::

    from kinlib.export_gif import export_gif
    export_gif(rig, poses, "wave.gif", fps=20)      # poses: (n, 3m) angles

``poses`` gives one pose per frame: a sampled keyframe animation, or an IK
session's ``ik_demo(rig).history``. Each frame is posed with the student's
functions, as in the 3D views (``kinlib.workbook.try_call``), or with
dual-quaternion skinning (``skinning="dqs"``). The camera and bounds are the
same for every frame. Pillow merges identical consecutive frames, so a GIF
may have fewer frames than ``poses`` (it plays the same).
Design notes (in the course repository, not the release): docs/internals.md, section kinlib/export_gif.py.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .views.colours import weight_colours
from .checked_array import checked_array
from .views.posing import set_angles, tips_from_transforms
from .workbook import try_call

BONE_COLOUR = "#1f3b73"
BACKGROUND = "#f6f6f6"
LIGHT = np.array([-0.4, -0.6, 0.7]) / np.linalg.norm([-0.4, -0.6, 0.7])
"""Direction towards the light, in the picture's coordinates (z up)."""
AMBIENT = 0.35          # brightness of a triangle edge-on to the light


def export_gif(rig, poses, path, fps=20, *, size=(480, 360), skinning="lbs", show_mesh=True,
               colour="weights", mesh_opacity=0.75, elevation=15.0, azimuth=-60.0, zoom=1.0,
               title=None):
    """Render ``poses`` of ``rig`` with matplotlib 3D and write them as a GIF.

    Parameters
    ----------
    rig : kinlib.Rig
        The rig; its mesh is skinned only with ``show_mesh`` and weights.
    poses : (n, 3m) array_like of float, n >= 1
        Angles in degrees, one pose per frame, stacked as in
        ``kinlib.conventions`` (``[θ11, θ12, θ13, θ21, ...]``). A list of
        (3m,) arrays (e.g. ``ik_demo(rig).history``) works too.
    path : str or pathlib.Path
        Where to write; must end in ``.gif``, in a folder that exists.
    fps : float, default 20
        Frames per second of the GIF (> 0).
    size : (int, int), default (480, 360)
        Width and height of each frame in pixels.
    skinning : {"lbs", "dqs"}, default "lbs"
        The student's ``linear_blend_skinning`` or kinlib's dual quaternions.
    show_mesh : bool, default True
        Draw the skin (needs ``linear_blend_skinning`` for "lbs").
    colour : {"weights", "plain"}, default "weights"
        Skin coloured by its weights (as in RigView) or plain grey.
    mesh_opacity : float in (0, 1], default 0.75
        Below 1 the bones show through the skin.
    elevation, azimuth : float, degrees
        The fixed camera (matplotlib's ``view_init``); the rig's y axis is up.
    zoom : float, default 1
        How large the box round the rig is drawn (matplotlib's
        ``set_box_aspect`` zoom). It is drawn in a square as wide as the
        longer side of the frame: in a wide frame, a tall rig may need less.
    title : str, optional
        Written at the top of every frame.

    Returns
    -------
    pathlib.Path
        The GIF written.

    Raises
    ------
    ValueError
        For bad arguments, naming the argument (``poses``, ``path``, ...).
    RuntimeError
        If a student function the frames need is not written yet or fails
        (the message is the one the views show).
    """
    poses = _checked_poses(rig, poses)
    path = _checked_path(path)
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"export_gif: fps must be a positive number, got {fps!r}")
    width, height = _checked_size(size)
    if skinning not in ("lbs", "dqs"):
        raise ValueError(f"export_gif: skinning must be 'lbs' or 'dqs', got {skinning!r}")
    if colour not in ("weights", "plain"):
        raise ValueError(f"export_gif: colour must be 'weights' or 'plain', got {colour!r}")
    if not np.isfinite(zoom) or zoom <= 0:
        raise ValueError(f"export_gif: zoom must be a positive number, got {zoom!r}")
    if not 0 < mesh_opacity <= 1:
        raise ValueError(f"export_gif: mesh_opacity must be in (0, 1], got {mesh_opacity!r}")

    draw_mesh = show_mesh and len(rig.F) > 0 and rig.W is not None
    frames = [pose_frame(rig, A, skinning if draw_mesh else None) for A in poses]
    _write_frames(rig, frames, path, fps, width, height, draw_mesh, colour, mesh_opacity,
                  elevation, azimuth, zoom, title)
    return path


def pose_frame(rig, A, skinning=None):
    """One frame's geometry: ``(U, tails, tips)`` in the rig's coordinates.

    ``U`` is the skinned mesh (n, 3) (None when ``skinning`` is None); tails
    and tips (m, 3) are where each bone starts and ends in the pose ``A``.
    Raises RuntimeError with the views' message if a student function fails.
    """
    posed = [bone.copy() for bone in rig.skeleton]
    set_angles(posed, A)
    m = len(posed)
    T, error = try_call("forward_kinematics", posed)
    if error is None:
        T, error = checked_array(T, (m, 4, 4), "the result of forward_kinematics")
    if error is not None:
        raise RuntimeError(f"export_gif: {error}")
    tails = (T @ np.array([bone.rest_T for bone in posed]).reshape(m, 4, 4))[:, :3, 3]
    tips = tips_from_transforms(posed, T, range(m))
    U = None
    if skinning == "dqs":
        from .dual_quaternion_skinning import dual_quaternion_skinning
        U = dual_quaternion_skinning(rig.V, posed, T, rig.W)
    elif skinning == "lbs":
        V = np.asarray(rig.V, dtype=float)
        U, error = try_call("linear_blend_skinning", V.copy(), posed, T.copy(),
                            np.array(rig.W, dtype=float))
        if error is None:
            U, error = checked_array(U, V.shape, "the result of linear_blend_skinning")
        if error is not None:
            raise RuntimeError(f"export_gif: {error} (or pass show_mesh=False)")
    return U, tails, tips


# --- checking the arguments ---------------------------------------------------------

def _checked_poses(rig, poses) -> np.ndarray:
    angles = 3 * len(rig.skeleton)
    try:
        array = np.asarray(poses, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"export_gif: poses must be an (n, {angles}) array of angles "
                         f"(rows of the same length), got {type(poses).__name__}") from None
    if array.size == 0:
        raise ValueError("export_gif: poses is empty: give at least one pose")
    if array.ndim == 1 and array.size == angles:
        array = array[None]
    if array.ndim != 2 or array.shape[1] != angles:
        raise ValueError(f"export_gif: poses must have shape (n, {angles}) (3 angles for each "
                         f"of the {len(rig.skeleton)} bones), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError("export_gif: poses has NaN or infinite angles")
    return array


def _checked_path(path) -> Path:
    try:
        path = Path(path)
    except TypeError:
        raise ValueError(f"export_gif: path must be a file name ending in .gif, "
                         f"got {type(path).__name__}") from None
    if path.suffix.lower() != ".gif":
        raise ValueError(f"export_gif: path must end in .gif, got {str(path)!r}")
    if not path.parent.is_dir():
        raise ValueError(f"export_gif: path: the folder {str(path.parent)!r} does not exist")
    if path.is_dir():
        raise ValueError(f"export_gif: path {str(path)!r} is a folder")
    return path


def _checked_size(size) -> tuple[int, int]:
    try:
        width, height = (int(s) for s in size)
    except (TypeError, ValueError):
        raise ValueError(f"export_gif: size must be (width, height) in pixels, got {size!r}") from None
    if width < 16 or height < 16 or (width, height) != tuple(size):
        raise ValueError(f"export_gif: size must be two whole numbers of pixels >= 16, got {size!r}")
    return width, height


# --- drawing ---------------------------------------------------------------------------

def _up(points):
    """Rig coordinates (y up) to matplotlib's (z up): (x, y, z) -> (x, -z, y), a rotation."""
    points = np.asarray(points, dtype=float)
    return np.stack([points[..., 0], -points[..., 2], points[..., 1]], axis=-1)


def _shaded(triangles, base, opacity):
    """Face colours (f, 4): ``base`` (f, 3) times the light on each triangle (both sides lit)."""
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = normals / np.where(lengths > 0, lengths, 1)
    light = AMBIENT + (1 - AMBIENT) * np.abs(normals @ LIGHT)
    rgb = np.clip(base * light[:, None], 0, 1)
    return np.concatenate([rgb, np.full((len(rgb), 1), opacity)], axis=1)


def _write_frames(rig, frames, path, fps, width, height, draw_mesh, colour, opacity,
                  elevation, azimuth, zoom, title):
    from matplotlib.animation import PillowWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    dpi = 100
    figure = Figure(figsize=(width / dpi, height / dpi), dpi=dpi, facecolor=BACKGROUND)
    FigureCanvasAgg(figure)
    # matplotlib draws 3D into a square: make it as wide as the frame (or as
    # high), centred, so a wide frame is used to its edges.
    side = max(width, height)
    square = ((width - side) / 2 / width, (height - side) / 2 / height, side / width, side / height)
    ax = figure.add_axes(square, projection="3d", facecolor=BACKGROUND)
    ax.computed_zorder = False                 # the skin first, then the bones over it
    ax.set_axis_off()
    ax.view_init(elev=elevation, azim=azimuth)

    # One box round everything any frame shows, so the camera never moves;
    # equal units on the three axes (a thin rig gets a thin box, not a cube).
    points = [np.vstack([tails, tips] + ([U] if U is not None else [])) for U, tails, tips in frames]
    everything = _up(np.vstack(points))
    low, high = everything.min(axis=0), everything.max(axis=0)
    sides = np.maximum(high - low, max(0.05 * (high - low).max(), 1e-9))
    centre = (low + high) / 2
    ax.set(xlim=(centre[0] - sides[0] / 2, centre[0] + sides[0] / 2),
           ylim=(centre[1] - sides[1] / 2, centre[1] + sides[1] / 2),
           zlim=(centre[2] - sides[2] / 2, centre[2] + sides[2] / 2))
    ax.set_box_aspect(tuple(sides), zoom=zoom)

    F = np.asarray(rig.F, dtype=int).reshape(-1, 3)
    if draw_mesh:
        vertex_colours = weight_colours(rig.W if colour == "weights" else None, len(rig.V))
        face_base = vertex_colours[F].mean(axis=1).astype(float)
        skin = Poly3DCollection(_up(frames[0][0])[F], edgecolors="none", zorder=1)
        ax.add_collection3d(skin, autolim=False)
    first_bones = np.stack([_up(frames[0][1]), _up(frames[0][2])], axis=1)
    bones = Line3DCollection(first_bones, colors=BONE_COLOUR, linewidths=2.5, zorder=2)
    ax.add_collection3d(bones, autolim=False)
    joints = ax.plot([], [], [], "o", color=BONE_COLOUR, markersize=3, zorder=3)[0]
    if title:
        figure.text(0.5, 0.96, title, ha="center", va="top", fontsize=11)

    writer = PillowWriter(fps=fps)
    with writer.saving(figure, str(path), dpi):
        for U, tails, tips in frames:
            if draw_mesh:
                triangles = _up(U)[F]
                skin.set_verts(triangles)
                skin.set_facecolor(_shaded(triangles, face_base, opacity))
            tails_up, tips_up = _up(tails), _up(tips)
            bones.set_segments(np.stack([tails_up, tips_up], axis=1))
            joints.set_data_3d(*tails_up.T)
            writer.grab_frame(facecolor=BACKGROUND)
