# Conda / Binder environment for the course. The versions are the ones pinned in constraints.txt
# (which `make lab` and `make test` install with pip); tests/test_environment.py fails when they drift.
name: rotation-course
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  # the course
  - numpy=2.4.6
  - sympy=1.14.0
  - matplotlib=3.11.2
  - jupyterlab=4.6.7
  - notebook=7.6.6
  - nbgrader=0.9.6
  - ipywidgets=8.1.9
  - ipympl=0.10.0
  - nbclient=0.11.0
  - tqdm=4.70.1
  - psycopg2-binary=2.9.13
  - sqlalchemy=2.1.10
  - alembic=1.20.1
  - nbformat=5.11.1
  - nbconvert=7.18.0
  - traitlets=5.16.1
  - ipython=9.19.1
  - ipykernel=7.4.0
  - matplotlib-inline=0.2.2
  - jupyter-client=8.10.0
  - psutil=7.2.2
  # the website (make site)
  - sphinx=9.0.4
  - myst-nb=1.4.0
  - sphinx-book-theme=1.4.0
  - jupyterhub=6.1.1
  # the tests
  - pytest=9.2.0
  - pytest-xdist=3.9.0
  - hypothesis=6.173.2
  - scipy=1.17.1
  - ruff=0.17.7
  - playwright=1.66.0
  - pytransform3d=3.18.0
  - pip:
      - -e .
