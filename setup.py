"""The one thing pyproject.toml cannot say stably: the optional compiled kernels.

rotations/_kernels.c (plain C and the Python C API) holds the compiled loops of
quaternion -> matrix and exp_so3. ``optional=True``: where no C compiler is found the install
goes on without them and the package runs its numpy kernels (rotations/_compiled.py).
"""

from setuptools import Extension, setup

setup(ext_modules=[Extension("rotations._kernels", ["rotations/_kernels.c"], optional=True)])
