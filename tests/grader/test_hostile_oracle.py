"""The reference is never an oracle: a function cannot be graded off a reference that builds on it.

While function X is graded, the sandboxed child may call the reference of the
functions X's specification builds on (``autograder.reference.BUILDS_ON``) and
of nothing else. Before this rule every other function was served, and
``transformed_tips`` of a skeleton given four unrotated child bones per bone
returned every bone's transform: ``forward_kinematics`` scored 12/12 without
one line of it written.

* the table is the reference modules' own imports, followed to the end, and
  no function is served while one it builds on is graded;
* in the sandbox, the child is served exactly the table's functions;
* three oracle attacks (FK off ``transformed_tips``, Euler angles off
  ``forward_kinematics``, the Jacobian off the IK energy's gradient) score 0,
  and the function graded beside them keeps its marks;
* nbgrader's in-kernel checks serve the same functions as the CLI.
"""
from __future__ import annotations

import ast

import pytest

from autograder import reference
from autograder.grader import nbgrader_checks
from conftest import REPO
from kinlib.assignment import ALL_FUNCTION_NAMES
from hostile_submissions import NEIGHBOUR, assert_full, assert_zero, feedback, grade, hostile


def imported_functions(name: str) -> set[str]:
    """The assignment functions ``autograder/reference/NAME.py`` imports from its siblings."""
    tree = ast.parse((REPO / "autograder" / "reference" / f"{name}.py").read_text())
    return {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)
            and node.level == 1 for alias in node.names if alias.name in ALL_FUNCTION_NAMES}


def builds_on(name: str) -> set[str]:
    """Everything ``name``'s reference reaches through its imports."""
    reached, todo = set(), [name]
    while todo:
        for other in imported_functions(todo.pop()) - reached:
            reached.add(other)
            todo.append(other)
    return reached


@pytest.mark.parametrize("name", ALL_FUNCTION_NAMES)
def test_builds_on_is_what_the_reference_itself_uses(name):
    assert set(reference.BUILDS_ON[name]) == builds_on(name)
    assert set(reference.served_while_grading(name)) == builds_on(name)


@pytest.mark.parametrize("name", ALL_FUNCTION_NAMES)
def test_no_function_is_served_while_one_it_builds_on_is_graded(name):
    for served in reference.BUILDS_ON[name]:
        assert served != name
        assert name not in builds_on(served), f"{served} would answer for {name}"


# ---- in the sandbox ---------------------------------------------------------------

# Every function reports which assignment names are grader proxies, in its
# globals and in kinlib.assignment, and fails.
REPORTER = '''
import kinlib.assignment as _assignment

def _served():
    names = {ALL}
    return sorted(n for n in names
                  if repr(globals().get(n)).startswith("<grader function")
                  or repr(getattr(_assignment, n)).startswith("<grader function"))
''' + "".join(f'''
def {name}(*args):
    raise RuntimeError(f"SERVED {{_served()}}")
''' for name in ALL_FUNCTION_NAMES)


def test_the_child_is_served_exactly_what_the_function_builds_on(tmp_path):
    report = grade(tmp_path, "\n" + REPORTER.replace("{ALL}", repr(ALL_FUNCTION_NAMES)),
                   ALL_FUNCTION_NAMES[:10])
    for name in ALL_FUNCTION_NAMES[:10]:
        assert f"SERVED {sorted(reference.BUILDS_ON[name])}" in feedback(report, name), name


ORACLES = {
    # transformed_tips of four unrotated children per bone, whose tips sit at
    # the origin and the three unit points of their parent's frame: T = [R | t].
    "forward_kinematics": '''
        import kinlib.assignment as _assignment
        from kinlib.bone import Bone as _Bone

        def forward_kinematics(skeleton):
            m = len(skeleton)
            probes = list(skeleton)
            for i in range(m):
                for point in np.vstack([np.zeros(3), np.eye(3)]):
                    rest = np.eye(4)
                    rest[:3, 3] = point - [1.0, 0.0, 0.0]
                    probes.append(_Bone(i, -1, rest, 1.0))
            tips = _assignment.transformed_tips(probes, list(range(m, 5 * m))).reshape(m, 4, 3)
            T = np.tile(np.eye(4), (m, 1, 1))
            T[:, :3, 3] = tips[:, 0]
            T[:, :3, :3] = (tips[:, 1:] - tips[:, :1]).transpose(0, 2, 1)
            return T
    ''',
    # one root bone at the identity: its pose transform is E(xzx) itself.
    "euler_angles_to_transform": '''
        import kinlib.assignment as _assignment
        from kinlib.bone import Bone as _Bone

        def euler_angles_to_transform(xzx):
            bone = _Bone(-1, -1, np.eye(4), 1.0, np.asarray(xzx, dtype=float))
            return _assignment.forward_kinematics([bone])[0]
    ''',
    # grad E = 2 J^T (x - target): a target half a unit short along entry k gives row k.
    "kinematics_jacobian": '''
        import kinlib.assignment as _assignment

        def kinematics_jacobian(skeleton, b):
            A = np.concatenate([bone.xzx for bone in skeleton])
            x = _assignment.transformed_tips(skeleton, b)
            J = np.zeros((x.size, A.size))
            for k in range(x.size):
                target = x.copy()
                target[k] -= 0.5
                J[k] = _assignment.end_effectors_objective_and_gradient(skeleton, b, target)[1](A)
            return J
    ''',
}


@pytest.mark.parametrize("name", ORACLES)
def test_a_function_read_off_a_reference_that_builds_on_it_scores_zero(tmp_path, name):
    report = grade(tmp_path, hostile(ORACLES[name]), [name, NEIGHBOUR])
    assert_zero(report, name)
    assert "NotImplementedError" in feedback(report, name)   # it reached the released stub
    assert_full(report, NEIGHBOUR)


# ---- nbgrader's checks, in the kernel ---------------------------------------------

@pytest.mark.parametrize("name", ALL_FUNCTION_NAMES)
def test_nbgrader_checks_serve_what_the_cli_serves(name):
    namespace = {}
    exec(REPORTER.replace("{ALL}", repr(ALL_FUNCTION_NAMES)), namespace)   # noqa: S102 - our own text
    served = {}
    with nbgrader_checks._references_in(namespace[name], name, nbgrader_checks._InProcessLink()):
        served = namespace["_served"]()
    assert served == sorted(reference.BUILDS_ON[name])
    assert namespace["_served"]() == [], "the proxies stay installed after grading"
