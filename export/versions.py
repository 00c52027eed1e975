"""Which software made a package: geargen's release and the libraries whose output is in it.

A leaf (standard library only): the manifest records these so a workshop can tell why two
packages of one config differ, and ``geargen --version`` prints the first.
"""
from __future__ import annotations

#: The libraries whose numbers or bytes end up in a package's files.
LIBRARIES = ("numpy", "scipy", "manifold3d", "trimesh", "ezdxf", "pymoo", "matplotlib")


def geargen_version() -> str:
    from importlib import metadata          # ~30 ms: only when a version is asked for
    try:
        return metadata.version("geargen")
    except metadata.PackageNotFoundError:  # not installed (a bare checkout on PYTHONPATH)
        return "0.1.0"


def software_versions() -> dict[str, str]:
    """``{"geargen": "0.1.0", "numpy": "2.4.6", ...}``; a library not installed maps to
    ``"not installed"`` (matplotlib, for a package drawn without plots)."""
    from importlib import metadata
    out = {"geargen": geargen_version()}
    for name in LIBRARIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out
