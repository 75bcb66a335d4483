"""Fixtures shared by the Python tests: the repository root and the mlrobot executable."""
import os
import pathlib

import pytest


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    """The repository root (tests/python/../..)."""
    return pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def mlrobot(repo) -> pathlib.Path:
    """The mlrobot executable: $MLROBOT, else build/mlrobot. Fails (no skip) if it is missing."""
    path = pathlib.Path(os.environ.get("MLROBOT") or repo / "build" / "mlrobot")
    if not (path.is_file() and os.access(path, os.X_OK)):
        pytest.fail(f"mlrobot executable not found at {path}: build it (cmake --build build) "
                    "or set MLROBOT to its path", pytrace=False)
    return path
