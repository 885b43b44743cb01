# For --use-conda users: the runtime of the rules (the project itself installed from the
# checkout, so the rules run the code of this repository).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - numpy
  - numba
  - scipy
  - pandas
  - xarray
  - netcdf4
  - matplotlib
  - pyyaml
  - jsonschema
  - pip
  - pip:
      - -e ../..
