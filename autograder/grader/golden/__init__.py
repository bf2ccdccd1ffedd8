"""Golden outputs: the reference's answers on fixed cases, computed, never typed.

``python -m autograder.grader.golden write`` recomputes them into
``autograder/grader/golden/reference_outputs.npz``; ``... check`` recomputes and
compares (tests/grader/test_golden_outputs.py does the same). The cases are the
course rigs (through ``../shared/course-data``) and the project's rigs in
``data/``, each at rest, at a keyframe pose and at a seeded random pose
within its limits. Of the course meshes only every 50th vertex is kept, so
the file holds no copy of their geometry.
"""
from .cases import GOLDEN_FILE, TOLERANCES, compute_all, load, compare

__all__ = ["GOLDEN_FILE", "TOLERANCES", "compute_all", "load", "compare"]
