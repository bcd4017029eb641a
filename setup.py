"""catkin_python_setup() entry: installs the pure-Python core in src/panda_sim."""
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["panda_sim"], package_dir={"": "src"}))
