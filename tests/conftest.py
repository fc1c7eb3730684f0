"""Shared fixtures: off-screen rendering, the shared test data folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

# Off-screen rendering with OSMesa: chosen before VTK creates any window.
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkOSOpenGLRenderWindow")

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = Path(os.environ.get("BLOOMFRONT_SHARED_DATA", ROOT.parent / "shared" / "data"))


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """The folder of real test data (../shared/data), skipping when it is not there."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared test data not found at {SHARED_DATA}")
    return SHARED_DATA
