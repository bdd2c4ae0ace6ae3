"""pytest fixtures for the Python package's tests (docs/python.md): the `areq` binary and the
build folder of the build under test, passed in by ctest (tests/python/CMakeLists.txt)."""

import os

import pytest


def _required_path(var: str) -> str:
    path = os.environ.get(var)
    if not path or not os.path.exists(path):
        pytest.fail(f"${var} = {path!r}: set it to this build's path (ctest does; see docs/python.md)")
    return path


@pytest.fixture(scope="session")
def areq_bin() -> str:
    """The `areq` binary of the same build as the imported module."""
    return _required_path("AREQ_BIN")


@pytest.fixture(scope="session")
def build_dir() -> str:
    return _required_path("AREQ_BUILD_DIR")
