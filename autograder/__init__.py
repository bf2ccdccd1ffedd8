"""autograder: what TAs keep — reference solutions, grading cases and runners.

Never part of a student release.
"""
