"""RigView: a rig in 3D (pythreejs) — mesh, bones, effectors and IK targets.

The view only draws. ``show_pose(A)`` asks your functions for the pose,
through ``kinlib.workbook.try_call``, so a function that is not written yet
(or fails) puts its message under the picture and the view falls back to
something it can draw itself:

==========================  =============================================
function not written/fails  what the view shows instead
==========================  =============================================
``forward_kinematics``      the rest pose (every bone's ``T`` is I)
``linear_blend_skinning``   each vertex moved rigidly by its strongest bone
``transformed_tips``        the effectors computed from ``T`` directly
==========================  =============================================

A RigView shows itself in a notebook (``view`` last in a cell, or ``display(view)``);
``view.widget`` is its ipywidgets VBox (picture above, message below) for your layouts.

Design notes: docs/internals.md, section kinlib/views/rig_view.py.
"""
from __future__ import annotations


import ipywidgets as widgets
import numpy as np
import pythreejs as three

from .widget_parts import MessageLabel
from ..plot_skeleton import rest_tails_and_tips
from ..workbook import try_call
from ..dual_quaternion_skinning import dual_quaternion_skinning
from .colours import EFFECTOR_COLOUR, TARGET_COLOUR, bone_colour, weight_colours
from .geometry import (PYRAMID_WIDTH, bounding_sphere, link_matrix, look_at_quaternion, pyramid,
                       reach_radius, three_matrix, vertex_normals, viewing_direction)
from .markers import LINK_ORDER, SKIN_ORDER, effector_dot, target_ring
from ..checked_array import checked_array
from .posing import rigid_skinning, set_angles, strongest_bone, tips_from_transforms

FIELD_OF_VIEW = 40.0                # degrees, vertical
FRAMING = 1.05
"""Margin round the sphere of everything the rig can reach (``reach``) in the picture."""
REST_FRAMING = 1.25 / FRAMING
"""Without ``projector``: the camera frames the rest pose's sphere grown by a quarter
(a small notebook view; a pose reaching far out may leave it)."""
# Effectors are orange solid dots, targets blue rings (markers.py): told apart by
# shape and by a pair of colours colour-blind viewers tell apart (Okabe and Ito's);
# the dot fits in the ring's hole while they coincide.
BACKGROUND = "#f6f6f6"
PROJECTOR = {"effector": 0.040, "target": 0.120, "link": 0.006, "mesh_opacity": 0.45,
             "skin_lighten": 0.55, "bone_darken": 0.65}
"""``projector=True``: marker radii (the target's to the ends of its ticks; its hole
is half of it, wider than the effector's dot) and link tube radius (fractions of the
rig's radius), skin opacity, how far the skin's colours are blended towards
white and the bones' darkened, so that bones stand out from the skin."""


SKINNING = ("lbs", "dqs")   # linear blend (the student's) or dual quaternion (kinlib's)


class RigView(MessageLabel):
    """A 3D picture of a rig that follows the poses you give it.

    Parameters
    ----------
    rig : kinlib.Rig
    show_mesh : bool, default True
        Draw the skin. Without it, ``show_pose`` does not need
        ``linear_blend_skinning``.
    colour : {"weights", "plain"}, default "weights"
        Paint the skin by its weights (each column of ``W`` its own colour,
        vertex colour ``W @ palette``) or plain grey. The bone pyramids
        always have their column's colour (grey for ``weight_index == -1``).
    width, height : int
        Size of the picture in pixels.
    mesh_opacity : float, default 0.6
        Below 1 the bones show through the skin.
    projector : bool, default False
        For a lecture room (``autograder.lab.lecture``): larger effector and
        target markers, a thick tube from each effector to its target
        (``target_links``), a paler skin and darker bones that stand out from
        it, and a floor grid and axes (``grid``, ``axes``: hidden until their
        ``visible`` is set).
    skinning : {"lbs", "dqs"}, default "lbs"
        How the skin follows the bones: the student's ``linear_blend_skinning``,
        or kinlib's dual-quaternion skinning for comparison. The attribute
        ``skinning`` may be changed later; the next ``show_pose`` uses it.

    Attributes
    ----------
    widget : ipywidgets.VBox
        The picture (``renderer``) above the message (``label``).
    renderer, scene, camera, orbit :
        The pythreejs Renderer, Scene, PerspectiveCamera and OrbitControls.
    rig_group : pythreejs.Group
        Holds everything of the rig, shifted by ``-centre`` so the rig's
        centre is the world origin, which the camera looks at. Positions
        inside the group are the rig's own; ``to_rig`` converts a world
        point (what a Picker reports) back.
    centre : (3,) float ndarray
        Centre of the rig's bounding box (rest pose).
    reach : float
        Radius of a sphere round ``centre`` holding every point the rig can
        reach within its joint limits (``geometry.reach_radius``). With
        ``projector=True`` the camera is framed to it, so no pose leaves the
        picture (until the camera turns); without, to the rest pose (bigger
        in a small notebook view).
    mesh : pythreejs.Mesh or None
        The skin (None with ``show_mesh=False`` or an empty mesh).
    bone_meshes : list of pythreejs.Mesh
        One pyramid per bone, tail to tip; its ``matrix`` is
        ``T_b @ rest_T_b``.
    effector_dots, target_dots : list of pythreejs.Mesh
        One per entry of ``rig.ik_constraints``: a solid orange dot per
        effector, a blue ring facing the camera per target (``markers``), both
        drawn over the skin; ``geometry.radius`` is each one's size.
    target_lines : pythreejs.LineSegments or None
        Thin lines from each effector to its target.
    target_links : list of pythreejs.Mesh
        With ``projector=True``: one tube per effector, effector to target
        (WebGL draws lines one pixel wide, whatever their width); else [].
    grid, axes : pythreejs.GridHelper, pythreejs.AxesHelper or None
        With ``projector=True``: a floor grid under the rig's rest pose and
        the rig's axes at its origin (x red, y green, z blue), both hidden
        at first; else None.
    scale : float
        Radius of the rig's bounding sphere (sizes of dots etc. follow it).
    """

    def __init__(self, rig, *, show_mesh=True, colour="weights", width=640, height=480,
                 mesh_opacity=None, skinning="lbs", projector=False):
        if colour not in ("weights", "plain"):
            raise ValueError(f"RigView: colour must be 'weights' or 'plain', got {colour!r}")
        if skinning not in SKINNING:
            raise ValueError(f"RigView: skinning must be one of {SKINNING}, got {skinning!r}")
        self.skinning = skinning
        self.projector = bool(projector)
        if mesh_opacity is None:
            mesh_opacity = PROJECTOR["mesh_opacity"] if projector else 0.6
        self.rig = rig
        skeleton = rig.skeleton
        self._posed = [bone.copy() for bone in skeleton]   # the bones this view poses (set_angles)
        self._m = len(skeleton)
        self._effector_bones = np.asarray(rig.ik_constraints, dtype=int).reshape(-1)
        self._k = len(self._effector_bones)
        self._columns = 0 if rig.W is None else rig.W.shape[1]
        self._V = np.asarray(rig.V, dtype=float)
        self._F = np.asarray(rig.F, dtype=np.int64).reshape(-1, 3)

        everything, centre, radius = self._bounds(skeleton)
        self._make_objects(skeleton, show_mesh, colour, mesh_opacity, everything, radius)
        self.reach = self._reach(skeleton, everything, centre)
        self._make_stage(centre, radius, width, height, everything)

        self._message = ""
        self._targets = None
        self.show_rest()

    # --- building the scene -------------------------------------------------

    def _bounds(self, skeleton):
        """``(everything, centre, radius)``: rest skin, tails, tips and their bounding sphere."""
        tails, tips = rest_tails_and_tips(skeleton) if skeleton else (np.zeros((0, 3)),) * 2
        everything = np.vstack([self._V.reshape(-1, 3), tails, tips])
        if not len(everything):            # no mesh and no bones: frame the origin
            everything = np.zeros((1, 3))
        centre, radius = bounding_sphere(everything)
        self.scale = radius
        self._rest_tips = tips[self._effector_bones] if self._k else np.zeros((0, 3))
        return everything, centre, radius

    def _reach(self, skeleton, everything, centre):
        """``geometry.reach_radius`` of the rest skin, tails and tips (``everything``'s rows)."""
        n, m = len(self._V), len(skeleton)
        weights = np.zeros((len(everything), m))
        if self.rig.W is not None and n:        # a vertex moves with each bone weighing on it
            W = np.asarray(self.rig.W, dtype=float)
            for b, bone in enumerate(skeleton):
                if 0 <= bone.weight_index < W.shape[1]:
                    weights[:n, b] = W[:, bone.weight_index]
        if m and len(everything) >= n + 2 * m:  # each bone's tail and tip move with it
            weights[n:n + m] += np.eye(m)
            weights[n + m:n + 2 * m] += np.eye(m)
        return max(reach_radius(skeleton, everything, weights != 0, centre, weights), self.scale)

    def _make_objects(self, skeleton, show_mesh, colour, mesh_opacity, everything, radius):
        """The rig's objects: ``mesh``, ``bone_meshes``, dots, lines, links, ``grid``, ``axes``."""
        projector = self.projector
        self.mesh = self._make_mesh(colour, mesh_opacity) if show_mesh and len(self._F) else None
        self._vertex_bone = strongest_bone(skeleton, self.rig.W)
        self.bone_meshes = [self._make_bone(bone) for bone in skeleton]
        effector_size, target_size = ((PROJECTOR["effector"], PROJECTOR["target"]) if projector
                                      else (0.028, 0.084))
        self.effector_dots = [effector_dot(EFFECTOR_COLOUR, effector_size * radius)
                              for _ in range(self._k)]
        self.target_dots = [target_ring(TARGET_COLOUR, target_size * radius, visible=False)
                            for _ in range(self._k)]
        self.target_lines = self._make_lines() if self._k else None
        self.target_links = [self._make_link() for _ in range(self._k)] if projector else []
        self.grid = self.axes = None
        if projector:
            floor = float(np.min(everything[:, 1]))
            self.grid = three.GridHelper(size=4 * radius, divisions=20, colorCenterLine="#888888",
                                         colorGrid="#c8c8c8", position=(0.0, floor, 0.0),
                                         visible=False)
            self.axes = three.AxesHelper(size=0.5 * radius, visible=False)

    def _make_stage(self, centre, radius, width, height, everything):
        """``rig_group``, ``camera``, ``scene``, ``orbit``, ``renderer``, ``label`` and ``widget``."""
        # Everything of the rig goes into one group, shifted so that the rig's
        # centre is the world's origin: three.js's orbit controls start by
        # looking at the origin, whatever target they are given.
        objects = ([self.mesh] if self.mesh is not None else []) + self.bone_meshes
        objects += self.effector_dots + self.target_dots
        objects += [self.target_lines] if self.target_lines is not None else []
        objects += self.target_links + ([self.grid, self.axes] if self.projector else [])
        self.centre = centre
        self.rig_group = three.Group(children=objects, position=tuple(-centre))
        framed = self.reach if self.projector else REST_FRAMING * radius
        self.camera = self._make_camera(framed, width / height, everything)
        self.scene = three.Scene(children=[self.rig_group, self.camera,
                                           three.AmbientLight(intensity=0.55)],
                                 background=BACKGROUND)
        self.orbit = three.OrbitControls(controlling=self.camera, target=(0, 0, 0))
        self.renderer = three.Renderer(camera=self.camera, scene=self.scene,
                                       controls=[self.orbit], width=width, height=height,
                                       antialias=True)
        self.label = widgets.HTML()
        self.widget = widgets.VBox([self.renderer, self.label])
        self.widget.add_class("kin-view")      # a hook for the browser tests

    def _make_mesh(self, colour, opacity):
        W = self.rig.W if colour == "weights" else None
        self._position = three.BufferAttribute(self._V.astype(np.float32), normalized=False)
        self._rest_normals = vertex_normals(self._V, self._F)
        self._normal = three.BufferAttribute(self._rest_normals, normalized=False)
        geometry = three.BufferGeometry(attributes={
            "position": self._position,
            "normal": self._normal,
            "color": three.BufferAttribute(self._skin_colours(W), normalized=False),
            "index": three.BufferAttribute(self._F.astype(np.uint32).reshape(-1), normalized=False),
        })
        material = three.MeshLambertMaterial(vertexColors="VertexColors", side="DoubleSide",
                                             transparent=opacity < 1, opacity=opacity,
                                             depthWrite=opacity >= 1)
        return three.Mesh(geometry, material, renderOrder=SKIN_ORDER)

    def _skin_colours(self, W):
        colours = weight_colours(W, len(self._V))
        if self.projector:      # paler, so the darker bones stand out (and 20 blends stay clean)
            lighten = PROJECTOR["skin_lighten"]
            colours = ((1 - lighten) * colours + lighten).astype(np.float32)
        return colours

    def _make_bone(self, bone):
        # A zero-length bone still gets a small pyramid, so it can be seen.
        length = bone.length if bone.length > 0 else 0.04 * self.scale
        positions, normals = pyramid(length, PYRAMID_WIDTH * length)
        geometry = three.BufferGeometry(attributes={
            "position": three.BufferAttribute(positions, normalized=False),
            "normal": three.BufferAttribute(normals, normalized=False)})
        colour = bone_colour(bone, self._columns)
        if self.projector:
            darken = PROJECTOR["bone_darken"]
            colour = "#" + "".join(f"{int(int(colour[i:i + 2], 16) * darken):02x}" for i in (1, 3, 5))
        material = three.MeshLambertMaterial(color=colour)
        return three.Mesh(geometry, material, matrixAutoUpdate=False,
                          matrix=three_matrix(bone.rest_T))

    def _make_link(self):
        # A unit cylinder along y (-1/2 to 1/2); _update_lines puts it on the
        # effector-to-target segment with geometry.link_matrix.
        radius = PROJECTOR["link"] * self.scale
        geometry = three.CylinderBufferGeometry(radiusTop=radius, radiusBottom=radius,
                                                height=1.0, radialSegments=8)
        material = three.MeshBasicMaterial(color="#333333", depthTest=False)
        return three.Mesh(geometry, material, matrixAutoUpdate=False, visible=False,
                          renderOrder=LINK_ORDER)

    def _make_lines(self):
        self._line_position = three.BufferAttribute(np.zeros((2 * self._k, 3), np.float32),
                                                    normalized=False)
        geometry = three.BufferGeometry(attributes={"position": self._line_position})
        return three.LineSegments(geometry, three.LineBasicMaterial(color="#555555", depthTest=False),
                                  visible=False, renderOrder=LINK_ORDER)

    def _make_camera(self, radius, aspect, points):
        # Far enough that the sphere of ``radius`` round the origin (everything the rig
        # can reach, with a margin) fits the vertical field of view, and the horizontal
        # one when the picture is narrower than it is tall; looking at the origin.
        half_angle = np.radians(FIELD_OF_VIEW) / 2
        if aspect < 1:
            half_angle = np.arctan(np.tan(half_angle) * aspect)
        distance = FRAMING * radius / np.sin(half_angle)
        eye = distance * viewing_direction(points)
        light = three.DirectionalLight(color="white", intensity=0.6,
                                       position=(radius, 2 * radius, distance))
        return three.PerspectiveCamera(fov=FIELD_OF_VIEW, aspect=aspect, near=radius / 100,
                                       far=radius * 100, position=tuple(eye),
                                       quaternion=look_at_quaternion(eye, (0, 0, 0)),
                                       up=(0, 1, 0), children=[light])

    def to_rig(self, world_point) -> np.ndarray:
        """A point of the three.js world (e.g. a Picker's ``point``) in the
        rig's coordinates: the rig is drawn shifted by ``-centre``."""
        return np.asarray(world_point, dtype=float) + self.centre

    # --- showing poses ------------------------------------------------------

    def show_rest(self):
        """Show the rest pose (every ``T_b`` the identity); calls no student function."""
        self._draw(np.tile(np.eye(4), (self._m, 1, 1)), self._V, self._rest_tips)
        self.message = ""

    def show_pose(self, A):
        """Show the rig posed at the angles ``A`` with the student's functions.

        Parameters
        ----------
        A : (3m,) array_like of float
            Angles in degrees, ``[θ11, θ12, θ13, θ21, ...]`` (kinlib.conventions).

        Never raises for a student's bug: a function that is not written or
        fails is named in ``message`` and the view shows what it can.
        """
        try:
            set_angles(self._posed, A)
            posed = self._posed
        except ValueError as error:
            self._draw(np.tile(np.eye(4), (self._m, 1, 1)), self._V, self._rest_tips)
            self.message = f"show_pose: {error} — showing the rest pose"
            return
        messages = []
        T, error = try_call("forward_kinematics", posed)
        if error is None:
            T, error = checked_array(T, (self._m, 4, 4), "the result of forward_kinematics")
        if error is not None:
            self._draw(np.tile(np.eye(4), (self._m, 1, 1)), self._V, self._rest_tips)
            self.message = f"{error} — showing the rest pose"
            return
        skin_here = self.mesh is not None and not self._browser_skins()
        U = self._skin(posed, T, messages) if skin_here else None
        tips = self._tips(posed, T, messages)
        self._draw(T, U, tips)
        self.message = "\n".join(messages)

    def _skin(self, posed, T, messages):
        if self.rig.W is None:
            messages.append("this rig has no skinning weights: the mesh stays at rest")
            return self._V
        if self.skinning == "dqs":   # kinlib's own, for comparison: needs no student function
            return dual_quaternion_skinning(self._V, posed, T, self.rig.W)
        # The student's function gets copies, so a stray in-place edit cannot spoil the rig.
        U, error = try_call("linear_blend_skinning", self._V.copy(), posed, T.copy(),
                            np.array(self.rig.W, dtype=float))
        if error is None:
            U, error = checked_array(U, self._V.shape, "the result of linear_blend_skinning")
        if error is not None:
            messages.append(f"{error} — the mesh follows each vertex's strongest bone rigidly")
            U = rigid_skinning(self._V, T, self._vertex_bone)
        return U

    def _tips(self, posed, T, messages):
        if not self._k:
            return np.zeros((0, 3))
        tips, error = try_call("transformed_tips", posed, self._effector_bones.copy())
        if error is None:
            tips, error = checked_array(tips, (3 * self._k,), "the result of transformed_tips")
        if error is not None:
            messages.append(f"{error} — effectors computed from forward_kinematics instead")
            return tips_from_transforms(self.rig.skeleton, T, self._effector_bones)
        return tips.reshape(self._k, 3)

    def _draw(self, T, U, tips):
        """Move everything: mesh to ``U`` (None: leave it), bones by ``T``, dots to ``tips``."""
        self._T = np.array(T, dtype=float)
        if self._draw_in_browser(U, tips):
            return
        if self.mesh is not None and U is not None:
            if U is self._V:
                normals = self._rest_normals
            else:
                normals = vertex_normals(U, self._F)
            # New arrays, assigned whole: in-place edits would not reach the browser.
            self._position.array = np.asarray(U, dtype=np.float32)
            self._normal.array = normals
        for bone, pyramid_mesh, T_b in zip(self.rig.skeleton, self.bone_meshes, self._T):
            pyramid_mesh.matrix = three_matrix(T_b @ bone.rest_T)
        self._effectors = np.array(tips, dtype=float).reshape(-1, 3)
        for dot, tip in zip(self.effector_dots, self._effectors):
            dot.position = tuple(float(c) for c in tip)
        self._update_lines()

    # --- drawing in the browser (kinlib.views.browser_drag) ----------------------
    # The update path only: once a BrowserDrag's JavaScript runs (``ready``), ``_draw``
    # sends the bones' transforms and the effectors (a few hundred numbers) and the
    # browser moves pyramids, dots and links and skins the mesh (``"lbs"`` only);
    # nothing else is sent. IKTargets(press_to_drag=True) sets ``pose_sink``.

    pose_sink = None
    """A ``BrowserDrag`` that draws the poses in the browser once it is ready, or None."""

    @property
    def draws_in_browser(self) -> bool:
        """Poses are drawn by the browser (``pose_sink`` is set and its JavaScript runs)."""
        return self.pose_sink is not None and bool(self.pose_sink.ready)

    def _browser_skins(self) -> bool:
        return (self.draws_in_browser and self.pose_sink.skins and self.skinning == "lbs"
                and self.rig.W is not None)

    def _draw_in_browser(self, U, tips) -> bool:
        """Send the pose to ``pose_sink`` (and the skin, unless the browser blends it)."""
        if not self.draws_in_browser:
            return False
        if self.mesh is not None and U is not None and not self._browser_skins():
            self._position.array = np.asarray(U, dtype=np.float32)   # dqs or rest: the kernel's
            self._normal.array = (self._rest_normals if U is self._V else
                                  vertex_normals(U, self._F))
        self._effectors = np.array(tips, dtype=float).reshape(-1, 3)
        self.pose_sink.send_pose(self._T, self._effectors)
        return True

    def note_targets(self, points):
        """Record targets that the browser has already drawn (nothing is sent)."""
        self._targets = np.asarray(points, dtype=float).reshape(self._k, 3).copy()

    def redraw_in_browser(self):
        """Send the pose shown now to ``pose_sink`` (when its JavaScript has just started)."""
        if self.draws_in_browser:
            self.pose_sink.send_pose(self._T, self._effectors)

    # --- targets --------------------------------------------------------------

    def set_targets(self, points):
        """Show IK targets: a blue ring per effector and a line from the effector to it.

        Parameters
        ----------
        points : (k, 3) array_like or None
            One target per entry of ``rig.ik_constraints``; None hides them.
        """
        if points is None:
            self._targets = None
        else:
            points = np.asarray(points, dtype=float)
            if points.size != 3 * self._k:
                raise ValueError(f"set_targets: this rig has {self._k} effectors, expected "
                                 f"({self._k}, 3) points, got shape {points.shape}")
            self._targets = points.reshape(self._k, 3).copy()
        for j, dot in enumerate(self.target_dots):
            dot.visible = self._targets is not None
            if self._targets is not None:
                dot.position = tuple(float(c) for c in self._targets[j])
        self._update_lines()

    def _update_lines(self):
        if self.target_lines is None:
            return
        if self._targets is None:
            self.target_lines.visible = False
            for link in self.target_links:
                link.visible = False
            return
        ends = np.empty((2 * self._k, 3), dtype=np.float32)
        ends[0::2], ends[1::2] = self._effectors, self._targets    # effector -> target
        self._line_position.array = ends
        self.target_lines.visible = True
        for link, start, end in zip(self.target_links, self._effectors, self._targets):
            link.matrix = three_matrix(link_matrix(start, end))
            link.visible = bool(np.linalg.norm(end - start) > 1e-9)

    # --- what is shown ----------------------------------------------------------

    @property
    def transforms(self) -> np.ndarray:
        """The bones' pose transforms ``T`` (m, 4, 4) now shown (a copy)."""
        return self._T.copy()

    @property
    def effectors(self) -> np.ndarray:
        """The effector positions (k, 3) now shown (a copy)."""
        return self._effectors.copy()

    @property
    def targets(self) -> np.ndarray | None:
        """The targets (k, 3) now shown, or None (a copy)."""
        return None if self._targets is None else self._targets.copy()

    # --- for other widgets that draw into this view ------------------------------

    def add_object(self, obj):
        """Put a pythreejs object into the rig's group: its ``position`` is
        then in the rig's coordinates."""
        self.rig_group.children = tuple(self.rig_group.children) + (obj,)

    def add_control(self, control):
        """Add a pythreejs control (e.g. a Picker) next to the orbit controls."""
        self.renderer.controls = list(self.renderer.controls) + [control]

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
