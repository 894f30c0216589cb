"""Packages of the wheel: brakesqueal, and python_slaves/ as brakesqueal.python_slaves, so
that an installed package builds its FMUs (brakesqueal build-fmus); the rest is pyproject.toml."""

from setuptools import find_packages, setup

setup(
    packages=[*find_packages(include=["brakesqueal", "brakesqueal.*"]), "brakesqueal.python_slaves"],
    package_dir={"brakesqueal.python_slaves": "python_slaves"},
)
