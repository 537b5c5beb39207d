# conda route: conda env create -f environment.yml && conda activate tpskin && tpskin lab
# Keep in step with pyproject.toml (tests/test_packaging.py fails when the two drift).
name: tpskin
channels:
  - conda-forge
dependencies:
  - python>=3.10
  - pip
  # numerics
  - numpy>=1.24
  - scipy>=1.10
  - numba>=0.59
  - threadpoolctl>=3.1
  - pygltflib>=1.16  # glTF 2.0 files (tpskin/gltf/)
  # rendering and live views
  - pyvista>=0.44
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
  # tests
  - pytest>=8
  - pytest-xdist>=3.6
  - hypothesis>=6.100
  - trimesh>=4
  - meshio>=5.3
  - ruff>=0.6
  - pyyaml>=6
  - tomli>=2
  - setuptools>=77.0.1  # tests/test_packaging.py builds tpskin without build isolation
  - pip:
      # pyvista's Jupyter extra (trame-pyvista, jupyter-server-proxy, ...) and tpskin itself
      - pyvista[jupyter]>=0.44
      # test extras that conda-forge does not package under these names
      - libigl>=2.5
      - playwright>=1.45
      - -e .
