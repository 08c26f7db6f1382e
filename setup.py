"""Only the package list is computed here (the rest of the build is in pyproject.toml): every
package under yaw_drake/, found at build time so that a new one cannot be left out, plus
yaw_drake.sdf, which pyproject.toml's package-dir maps onto the top-level sdf/."""
from setuptools import find_namespace_packages, setup

setup(packages=find_namespace_packages(include=["yaw_drake", "yaw_drake.*"],
                                       exclude=["*.__pycache__"]) + ["yaw_drake.sdf"])
