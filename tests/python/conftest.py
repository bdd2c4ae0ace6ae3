"""pytest fixtures for the Python package's tests (docs/python.md): the `areq` binary and the
build folder of the build under test, passed in by ctest (tests/python/CMakeLists.txt), and
`require`, which skips a suite whose third-party packages are not importable.

With AREQ_TEST_HIDE_GYMNASIUM=1 (a ctest entry sets it), gymnasium, pettingzoo and supersuit are
made unimportable before `areq` is imported, so a suite runs against the plain spaces and classes
that areq falls back to without them, whatever the interpreter has installed."""

import importlib
import os
import sys

import pytest

HIDDEN = ("gymnasium", "pettingzoo", "supersuit")
if os.environ.get("AREQ_TEST_HIDE_GYMNASIUM") == "1":
    for _name in HIDDEN:
        sys.modules[_name] = None  # `import gymnasium` now raises ImportError


def require(module: str):
    """The module, or a skip of the calling suite whose reason ctest recognises
    (SKIP_REGULAR_EXPRESSION "areq-skip:"), so a missing package shows as a skipped test."""
    try:
        return importlib.import_module(module)
    except ImportError:
        pytest.skip(
            f"areq-skip: {module} is not importable by {sys.executable} "
            "(scripts/setup.sh installs it into .venv)",
            allow_module_level=True,
        )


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
