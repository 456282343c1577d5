"""A minimal valid sidecar for tests that write their own recordings."""

from __future__ import annotations


def tcp_sidecar(**overrides) -> dict:
    """A pendant TCP sidecar of a real (not simulated) UR5e session; keys in ``overrides`` win."""
    meta = {
        "labkit_sidecar": 1,
        "procedure": "tcp",
        "format": "pendant",
        "robot": "ur5e",
        "date": "2024-05-14",
        "recorded_how": "test",
        "frames": {"pose": "base->flange"},
        "units": {},
        "simulated": False,
    }
    meta.update(overrides)
    return meta
