"""What the stages of one build share: the inputs, the temporary folder, the file registry,
the design in use, and the manifest of what was written.

Every stage is ``stage(ctx, **earlier records) -> StageResult | None`` (None: nothing to
do for this config; :data:`export.build.STAGES` names the earlier records each takes).
A stage returns one frozen record: its summary sections, its verdicts and what later
stages read (the parts' read-backs, the gears' mesh verification, the distributor's
plan); it never renders markdown (that is :mod:`export.report.build`) and never changes
the config or the context.  The runner adopts the design in use from the planter's and
the duckbill's records (:meth:`BuildContext.adopt`).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from export.config import BuildConfig, build_config
from export.formats.json import json_number
from export.pipeline.records import DuckbillResult, PlanterResult, StageResult

if TYPE_CHECKING:
    from linkage.duckbill import DuckbillDesign
    from export.pipeline.mechanisms import Mechanisms


def failed_checks(verdicts) -> list[dict]:
    """The failed verdicts in order: ``{"id", "check": text, "why": figure and limit}``
    (summary.json's ``failed``; the command line and report.md say the ``why``)."""
    return [{"id": v.id, "check": v.text, "why": v.failure} for v in verdicts if not v.passed]


def verdict_records(verdicts) -> list[dict]:
    """summary.json's ``verdicts``: ``{id, passed, figure, limit, unit, text}`` each, the
    figures as JSON numbers (NaN: null)."""
    def one(x):
        r = json_number(x, 9)
        return None if r is None else r + 0.0              # no "-0.0"

    def num(x):
        if x is None:
            return None
        return [one(y) for y in x] if isinstance(x, tuple) else one(x)
    return [{"id": v.id, "passed": v.passed, "figure": num(v.figure), "limit": num(v.limit),
             "unit": v.unit, "text": v.text} for v in verdicts]


@dataclass
class BuildContext:
    """Shared state of one build: the inputs, the temp folder, the file registry, the
    typed hand-overs between stages."""
    config: dict                                    # the parsed input config (never changed)
    folder: Path
    synth: bool = False
    seed: int | None = None
    poses: int | None = None                        # check poses; None: [check].poses
    animation: bool = True                          # the assembly's side-view GIFs
    settings: BuildConfig | None = None             # the whole config, validated first
    meta: dict = field(default_factory=dict)        # relative path -> manifest metadata
    # the design in use, adopted from the planter's and the duckbill's records (:meth:`adopt`);
    # everything else a stage hands on is a field of its record, an argument of the next
    chosen: dict | None = None                      # --synth: the config with the chosen design
    duckbill: DuckbillDesign | None = None          # the parts are cut to it
    _mechanisms: Mechanisms | None = None
    _design_settings: BuildConfig | None = None

    def adopt(self, result: StageResult) -> None:
        """Take the design in use from the record that made it: the chosen config (a
        ``--synth`` planter stage) and the duckbill design, which every later stage reads
        through :attr:`design_settings` and :attr:`mechanisms`."""
        if isinstance(result, PlanterResult) and result.chosen is not None:
            self.chosen, self._design_settings = result.chosen, result.settings
        elif isinstance(result, DuckbillResult):
            self.duckbill = result.design

    @property
    def design_config(self) -> dict:
        """The config the design stages use: the synthesised one with ``--synth``."""
        return self.chosen if self.chosen is not None else self.config

    @property
    def design_settings(self) -> BuildConfig:
        """:attr:`design_config` validated and read, once: ``settings`` itself, or with
        ``--synth`` the chosen config's."""
        if self.chosen is None and self.settings is not None:
            return self.settings
        if self._design_settings is None or self._design_settings.data is not self.design_config:
            self._design_settings = build_config(self.design_config)
        return self._design_settings

    @property
    def mechanisms(self) -> Mechanisms:
        """The part models, built once (after the duckbill stage: the parts use its design)."""
        if self._mechanisms is None:
            from export.pipeline.mechanisms import load_mechanisms   # the parts: on first use
            self._mechanisms = load_mechanisms(self.design_settings, duckbill=self.duckbill)
        return self._mechanisms

    def path(self, relative: str) -> Path:
        p = self.folder / relative
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def register(self, relative: str, **meta) -> Path:
        """Record manifest metadata (part, kind, material, thickness, count) for a file."""
        self.meta[relative] = meta
        return self.path(relative)


@dataclass(frozen=True)
class FileEntry:
    """One file of the package, as listed in manifest.json."""
    path: str
    sha256: str
    kind: str
    part: str | None = None
    material: str | None = None
    thickness: float | None = None
    count: int = 1

    def as_dict(self) -> dict:
        d = {"path": self.path, "sha256": self.sha256, "kind": self.kind, "count": self.count}
        for k, v in (("part", self.part), ("material", self.material),
                     ("thickness", self.thickness)):
            if v is not None:
                d[k] = v
        return d


KINDS = {".dxf": "dxf", ".stl": "stl", ".glb": "glb", ".3mf": "3mf", ".png": "plot",
         ".gif": "animation", ".json": "data", ".csv": "data", ".toml": "config", ".md": "report",
         ".txt": "report"}


def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def manifest_entries(ctx: BuildContext) -> tuple[FileEntry, ...]:
    """Every file under the build folder (but the manifest), with its hash and metadata."""
    entries = []
    for p in sorted(ctx.folder.rglob("*")):
        if not p.is_file():
            continue
        rel = p.relative_to(ctx.folder).as_posix()
        if rel == "manifest.json":
            continue
        meta = dict(ctx.meta.get(rel, {}))
        kind = meta.pop("kind", KINDS.get(p.suffix.lower(), "file"))
        entries.append(FileEntry(path=rel, sha256=sha256_of(p), kind=kind, **meta))
    return tuple(entries)


def package_problem(folder: Path) -> str | None:
    """None for a folder an earlier build wrote and nobody changed since (every file listed
    in its manifest.json with the sha256 it has, nothing else inside); else why it is not
    one, naming the first foreign or edited file (the --force rule then applies)."""
    try:
        manifest = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return "it holds no readable geargen manifest.json"
    if not isinstance(manifest, dict) or manifest.get("generator") != "geargen":
        return "its manifest.json is not a geargen package's"
    listed = {e.get("path"): e.get("sha256") for e in manifest.get("files", []) if isinstance(e, dict)}
    for p in sorted(folder.rglob("*")):
        if p.is_symlink() or not p.is_file():
            if p.is_symlink():
                return f"{p.relative_to(folder).as_posix()} is a symbolic link (not of a package)"
            continue
        rel = p.relative_to(folder).as_posix()
        if rel == "manifest.json":
            continue
        if rel not in listed:
            return f"{rel} is not one of its files"
        try:
            edited = sha256_of(p) != listed[rel]
        except OSError:
            return f"{rel} cannot be read"
        if edited:
            return f"{rel} was edited (its sha256 differs from the manifest's)"
    return None


def is_geargen_package(folder: Path) -> bool:
    """True for a folder an earlier build wrote, unchanged (so re-running replaces it)."""
    return package_problem(folder) is None


def replaceable_package(folder: Path) -> bool | str:
    """The build's ``replaceable`` rule (:func:`export.formats.folders.check_output_dir`):
    True for an unchanged earlier package, else why not."""
    problem = package_problem(folder)
    return True if problem is None else problem
