"""The parts as a pipeline step: ``geargen parts`` and the build's parts stage.

The part models and writers themselves are :mod:`export.pipeline.parts`.
"""
from __future__ import annotations

from export.config import build_config
from export.formats.folders import atomic_output_dir, check_output_dir
from export.pipeline.parts import load_mechanisms, write_parts


def parts_package(data: dict, out, force: bool = False) -> dict:
    """Every part as STL and plates as DXF into ``out`` (atomically); returns the manifest."""
    build_config(data)                              # every table, before any solid is built
    check_output_dir(out, force)
    mech = load_mechanisms(data)
    with atomic_output_dir(out, force) as tmp:
        return write_parts(mech, tmp)
