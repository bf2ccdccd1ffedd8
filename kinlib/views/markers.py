"""The IK markers of a RigView: a solid dot per effector, a ring per target.

Told apart by shape, not only by colour: the effector is a solid (unlit) dot,
its target a ring with a hole in the middle and four short ticks outside it
(a reticle), which always faces the camera. While an effector has reached
its target the dot sits in the ring's hole. Colours: Okabe and Ito's orange
and blue (``colours.EFFECTOR_COLOUR``, ``TARGET_COLOUR``).

Both are drawn above the skin: without depth test (no bone or skin hides
them) and after the see-through skin. three.js draws the opaque objects
first, then the transparent ones, each list by ``renderOrder``; the skin is
transparent, so the markers are marked transparent too (at full opacity) and
get a later ``renderOrder``: the skin is never blended over them, and their
colours stay exact over it (an opaque marker would be drawn first and tinted
by the skin drawn over it).
"""
from __future__ import annotations

import pythreejs as three

SKIN_ORDER = 0
"""``renderOrder`` of the skin (and of the bones, which are opaque: drawn before it)."""
LINK_ORDER = 1
"""The lines and tubes from each effector to its target."""
EFFECTOR_ORDER = 3
TARGET_ORDER = 4
RING_INNER, RING_OUTER = 0.50, 0.72
"""The ring's radii, as fractions of the marker's radius (inside RING_INNER: the hole)."""
TICK_HALF_WIDTH = 0.07
"""The ticks run from the ring out to the marker's radius, this wide (a fraction of it)."""


def _hex_to_glsl(colour: str) -> str:
    r, g, b = (int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5))
    return f"vec3({r:.4f}, {g:.4f}, {b:.4f})"


# A billboard: the disc's corners are laid out in the camera's plane round the
# marker's centre, so the ring faces the camera from every side.
_RING_VERTEX = """
varying vec2 offset;
void main() {
    offset = position.xy;
    vec4 centre = modelViewMatrix * vec4(0.0, 0.0, 0.0, 1.0);
    gl_Position = projectionMatrix * (centre + vec4(position.xy, 0.0, 0.0));
}
"""

_RING_FRAGMENT = """
uniform float radius;
varying vec2 offset;
void main() {
    float r = length(offset) / radius;
    vec2 a = abs(offset) / radius;
    bool ring = r >= RING_INNER && r <= RING_OUTER;
    bool tick = r > RING_OUTER && r <= 1.0 && min(a.x, a.y) <= TICK_HALF_WIDTH;
    if (!(ring || tick)) discard;
    gl_FragColor = vec4(COLOUR, 1.0);
}
"""


def effector_dot(colour: str, radius: float, visible: bool = True) -> three.Mesh:
    """A solid, unlit sphere of ``radius``: the same colour from every side."""
    geometry = three.SphereBufferGeometry(radius=radius, widthSegments=16, heightSegments=12)
    material = three.MeshBasicMaterial(color=colour, depthTest=False, depthWrite=False,
                                       transparent=True, opacity=1.0)
    return three.Mesh(geometry, material, visible=visible, renderOrder=EFFECTOR_ORDER)


def target_ring(colour: str, radius: float, visible: bool = True) -> three.Mesh:
    """A ring with an empty centre and four ticks out to ``radius``, facing the camera.

    The mesh's geometry is a disc (``CircleBufferGeometry``, so ``geometry.radius``
    is the marker's size, as for a sphere); its shader keeps only the ring and the
    ticks and draws them in ``colour``.
    """
    fragment = (_RING_FRAGMENT.replace("RING_INNER", f"{RING_INNER:.3f}")
                .replace("RING_OUTER", f"{RING_OUTER:.3f}")
                .replace("TICK_HALF_WIDTH", f"{TICK_HALF_WIDTH:.3f}")
                .replace("COLOUR", _hex_to_glsl(colour)))
    material = three.ShaderMaterial(vertexShader=_RING_VERTEX, fragmentShader=fragment,
                                    uniforms={"radius": {"value": float(radius)}},
                                    depthTest=False, depthWrite=False, transparent=True,
                                    side="DoubleSide")
    geometry = three.CircleBufferGeometry(radius=radius, segments=32)
    return three.Mesh(geometry, material, visible=visible, renderOrder=TARGET_ORDER)
