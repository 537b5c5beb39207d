# Binder / repo2docker: the students' environment (no test tools). repo2docker reads this folder
# instead of the files at the top of the repository. The packages and floors are pyproject.toml's
# dependencies (tests/test_packaging.py fails when they drift); they come from PyPI so that VTK is the
# PyPI wheel, which renders off-screen through EGL with the system libraries of apt.txt.
# tpskin itself is installed by postBuild.
name: tpskin-binder
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      # numerics
      - numpy>=1.24
      - scipy>=1.10
      - numba>=0.59
      - threadpoolctl>=3.1
      - pygltflib>=1.16
      # rendering and live views
      - pyvista[jupyter]>=0.44
      - trame>=3.6
      - trame-vtk>=2.8
      - trame-vuetify>=2.7
      - ipywidgets>=8.1
      - matplotlib>=3.7
      # the workbook
      - jupyterlab>=4.2
      - ipykernel>=6.29
      - nbformat>=5.9
      - nbclient>=0.10
      - nbval>=0.11
