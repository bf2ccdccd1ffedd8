"""RigError: the one error type for malformed rigs, skeletons and rig files."""


class RigError(ValueError):
    """A rig, skeleton or rig file is malformed.

    The message names where: the file (when there is one), the field, and
    what was wrong, e.g.
    ``lamp.json: bones[3].rest_T: expected 4 rows of 4 numbers, got 3``.
    It is a ``ValueError``, so ``except ValueError`` catches it too.
    """
