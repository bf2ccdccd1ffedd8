# conda-forge environment with the same packages as pyproject.toml
# (runtime dependencies and the test extra); the repo itself goes in with pip.
# tests/test_environment_matches_pyproject.py keeps the two lists equal.
name: kinematics-workbook
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - numpy>=1.26,<3
  - matplotlib>=3.8,<4
  - ipywidgets>=8.1,<9
  - pythreejs>=2.4.2,<2.5
  - casadi>=3.8,<3.9
  - nbgrader>=0.9.6,<0.10
  - jupyterlab>=4.2,<5
  - voila>=0.5,<0.6
  - meshio>=5.3,<6
  - scipy>=1.11,<2
  # test extra
  - pytest>=8,<10
  - pytest-xdist>=3.5,<4
  - hypothesis>=6.100,<7
  - nbclient>=0.10,<0.12
  - nbformat>=5.10,<6
  - playwright>=1.50,<2
  - pyyaml>=6,<7
  - pip:
      - -e .
# bench extra (the peers `make bench` compares with; optional, not installed here):
#   pip install -e '.[bench]'   # roboticstoolbox-python>=1.5,<2, pin>=4.1,<5
