"""Shared paths and tolerances of the Python test suite."""

import json
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "tests" / "data" / "reference"
URDF = REPO / "tests" / "data" / "urdf"
ROBOTS = REPO / "robots"

#: |ours - reference| <= TOLERANCE * (1 + |reference|), as in the Rust conformance tests.
TOLERANCE = 1e-9


def references(base):
    """Every reference file (computed by Pinocchio, see tests/data/PROVENANCE.md) with the given base."""
    out = []
    for path in sorted(REFERENCE.glob("*.json")):
        data = json.loads(path.read_text())  # Python's reader takes the NaN of an undefined result
        if data["base"] == base:
            out.append(pytest.param(path, data, id=path.stem))
    return out


def assert_close(what, ours, reference):
    import numpy as np

    ours = np.asarray(ours, dtype=float)
    reference = np.asarray(reference, dtype=float)
    assert ours.shape == reference.shape, f"{what}: shape {ours.shape} != {reference.shape}"
    error = np.abs(ours - reference)
    bound = TOLERANCE * (1.0 + np.abs(reference))
    worst = int(np.argmax(error - bound))
    assert np.all(error <= bound), (
        f"{what}: worst entry {worst}: ours {ours.flat[worst]!r}, "
        f"reference {reference.flat[worst]!r}, error {error.flat[worst]:.3e}"
    )
