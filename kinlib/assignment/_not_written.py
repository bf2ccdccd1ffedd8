"""The error every assignment stub raises until a student writes it."""
from .functions import BY_NAME, FUNCTIONS

# {function name: its notebook, relative to notebooks/}, from functions.FUNCTIONS
NOTEBOOKS = {function.name: function.notebook for function in FUNCTIONS if not function.bonus}
BONUS_NOTEBOOKS = {   # released into notebooks/bonus/, nbgrader's second assignment
    function.name: function.notebook for function in FUNCTIONS if function.bonus}


def message(name: str) -> str:
    """What an unwritten ``name`` says: which notebook it is filled in in."""
    return f"{name} is not written yet: fill it in in notebooks/{BY_NAME[name].notebook}"


def not_written(name: str):
    """Raise NotImplementedError saying which notebook implements ``name``."""
    raise NotImplementedError(message(name))
