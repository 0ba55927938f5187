# Shared fixtures of the Python tests (registered in CTest as python.*):
# PSHIELD_SOURCE_DIR is the repository, PSHIELD_CLI the pshield binary, and
# PYTHONPATH holds the build tree's python/ folder.
import os
import pathlib
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))

SOURCE = pathlib.Path(os.environ.get("PSHIELD_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture
def source():
    return SOURCE


@pytest.fixture
def cli():
    path = os.environ.get("PSHIELD_CLI")
    if not path:
        pytest.fail("PSHIELD_CLI is not set (run the tests through ctest)")
    return path


def example(name):
    return str(SOURCE / name)
