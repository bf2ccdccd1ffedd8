# conda-forge gives Python and pip; pip installs requirements.txt, the exact versions the
# workbook is tested with. Then kinlib from this folder, and JupyterLab:
#   conda env create -f environment.yml
#   conda activate kinematics-workbook
#   pip install --no-deps --no-build-isolation -e .
#   jupyter lab notebooks
name: kinematics-workbook
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.txt
