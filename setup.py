"""Package layout: the top-level folders install under the ``tracer_bt`` namespace.

The repository keeps ``skills/``, ``robots/``, ``perception/`` and ``trees/`` at the top, where
users look for them, but installs them as ``tracer_bt.skills`` and so on, so that a user's own
``skills/`` or ``trees/`` folder never shadows them. Everything else is in pyproject.toml.
"""

from setuptools import find_packages, setup

MAPPED = ("skills", "robots", "perception", "trees")

packages = find_packages(include=["tracer_bt", "tracer_bt.*"])
package_dir = {}
for folder in MAPPED:
    package_dir[f"tracer_bt.{folder}"] = folder
    packages += [f"tracer_bt.{name}" for name in find_packages(include=[folder, f"{folder}.*"])]

setup(packages=packages, package_dir=package_dir)
