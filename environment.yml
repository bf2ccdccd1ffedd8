# conda-forge environment with exactly the locked set (docs/dependencies.md): conda gives
# Python and pip, and pip installs requirements/test.txt, which `make lock` exports from
# uv.lock (every version pinned, every file hashed). Then the repo itself, once:
#   conda env create -f environment.yml
#   conda run -n kinematics-workbook pip install --no-deps --no-build-isolation -e .
# tests/workbook/test_lock.py keeps this file, pyproject.toml and the lock in agreement.
name: kinematics-workbook
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements/test.txt
# bench extra (the peers `make bench` compares with; optional, not installed here):
#   pip install --require-hashes --no-deps -r requirements/bench.txt
