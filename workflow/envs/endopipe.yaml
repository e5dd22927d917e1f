# Software environment of every rule (for --software-deployment-method conda): Python with
# endopipe installed from this repository.
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
