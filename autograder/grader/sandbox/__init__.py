"""What runs inside the grading sandbox: the message protocol and the child.

Nothing in this folder may import the reference solutions or anything else
from ``autograder``: the sandbox mounts this folder alone (as the package
``grader_child``) beside ``kinlib``, numpy and the submission.
"""
