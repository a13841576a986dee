"""What made a result: the project's version, the versions of the libraries a game's numbers depend
on, and the CPU features the process computed with (`soccer.portable.cpu`). Every log, recording and
JSON result stores it, so that a figure or a game can be reproduced by the versions it names."""

from __future__ import annotations

import platform
from importlib import metadata

# the distributions a game's bits or a file's format depend on
LIBRARIES = ("mujoco", "numpy", "scipy", "numba", "pyarrow", "rerun-sdk")


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def provenance() -> dict:
    """{"soccer3d": version, "python": version, <library>: version ..., "cpu": {...}}."""
    from . import __version__
    from .portable import cpu

    out = {"soccer3d": __version__, "python": platform.python_version()}
    out.update({dist: _version(dist) for dist in LIBRARIES})
    out["cpu"] = cpu()
    return out


def describe(p: dict) -> str:
    """One line for people: `soccer3d 0.1.0, mujoco 4.2.0, ..., portable` (or the dispatched targets)."""
    names = ", ".join(f"{k} {v}" for k, v in p.items() if k != "cpu")
    c = p.get("cpu") or {}
    if not c:
        return names
    mode = (
        "portable mode"
        if c.get("portable")
        else "numpy dispatching to " + (" ".join(c.get("numpy_dispatched") or []) or "its baseline")
    )
    return f"{names}; {c.get('machine', '?')}, {mode}"


def differences(recorded: dict | None, current: dict | None = None) -> list[str]:
    """How the library versions and the portable mode of `recorded` differ from this process's
    (empty when they agree, or when nothing was recorded)."""
    if not recorded:
        return []
    current = provenance() if current is None else current
    out = [
        f"{k} {recorded[k]} (installed: {current.get(k)})"
        for k in ("soccer3d", *LIBRARIES)
        if k in recorded and recorded[k] != current.get(k)
    ]
    was, now = (recorded.get("cpu") or {}).get("portable"), current["cpu"]["portable"]
    if was is not None and was != now:
        out.append(f"portable mode {'on' if was else 'off'} (now: {'on' if now else 'off'})")
    return out
