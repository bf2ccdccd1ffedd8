"""Give a reference function the docstring of the student stub it solves.

The specification is written once, in ``kinlib.assignment``; the reference
shows the same text in ``help()``.
"""


def specified_by(stub):
    def attach(function):
        function.__doc__ = stub.__doc__
        return function
    return attach
