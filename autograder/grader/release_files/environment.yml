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
  - jupyterlab>=4.2,<5
  - meshio>=5.3,<6
  - scipy>=1.11,<2
  - pip:
      - -e .
