"""The lecturer's lab: IK beyond the assignment, fast paths and the lecture page.

Gauss-Newton and Levenberg-Marquardt (``solvers.py``), the exact optimum
with IPOPT (``exact_ik.py``), the four solvers raced (``race.py``), the
Jacobian four ways (``jacobians.py``, ``symbolic_fk.py``), compiled and
batched versions (``compiled_ik.py``, ``native/``, ``batched.py``), TCB and
slerp keyframes (``interpolation.py``), the Voila page (``lecture/``) and
what ``make optima`` and ``make gifs`` write (``ik_optima.py``,
``readme_gifs.py``). It uses ``autograder.reference``; the grader never
imports it. Imports run one way (a ← b: b imports a):
symbolic_fk ← jacobians; symbolic_fk, solvers ← exact_ik, compiled_ik;
solvers ← native; exact_ik, native, solvers ← race ← lecture.
"""
