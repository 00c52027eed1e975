"""``geargen build``: the whole fabrication package, and the Python API behind it.

    from export.build import build
    result = build("seed.toml", "out")        # or a parsed config dict, or None for the seed case
    result.clean, result.files                 # verdict and manifest entries

Stages (:mod:`export.pipeline`, one module each) run in order and each writes into
its own sub-folder of a temporary folder that replaces the target only when every
stage has finished, so an interrupted run leaves the target untouched.  Each returns
a typed result; report.md is rendered from them (:mod:`export.report.build`).
Nothing written depends on the clock or the machine: the same inputs give the same bytes.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import importlib
from typing import Callable

from export import workers
from export.config import check_config, check_synthesis_reach, design_config
from export.formats.folders import atomic_output_dir, check_output_dir
from export.formats.json import write_json
from export.pipeline.context import (BuildContext, FileEntry, failed_checks,  # noqa: F401
                                     is_geargen_package, manifest_entries, replaceable_package,
                                     verdict_records)
from export.pipeline.examples import example_text
from export.pipeline.records import StageResult
from export.progress import StageClock
from export.versions import software_versions
from geargen.config import load_toml, parse_toml
from geargen.errors import ConfigError
from geargen.verdict import Verdict, all_passed, duplicate_ids

#: Where the main job writes when no -o is given.
DEFAULT_OUTPUT = "geargen-out"


@dataclass(frozen=True)
class BuildResult:
    """What a build produced: where, the file list, the checks and the verdict."""
    out: Path
    files: tuple[FileEntry, ...]
    summary: dict
    clean: bool

    @property
    def exit_code(self) -> int:
        return 0 if self.clean else 1


def default_config() -> dict:
    """The seed case: both mechanisms, gears and parts (``geargen example seed``)."""
    return parse_toml(example_text("seed"), source="example seed")


def resolve_config(config) -> dict:
    if config is None:
        return default_config()
    if isinstance(config, dict):
        return config
    return load_toml(config)


def _stage(name: str, takes: tuple[str, ...] = ()) -> Callable:
    """``export.pipeline.<name>.stage_<name>``, imported when the stage runs (a user error,
    the config being validated first, does not wait for the solid kernel, ezdxf and
    scipy), called with the records of the earlier stages it ``takes`` (by stage name,
    None for a stage that did not run) as keyword arguments."""
    def run(ctx: BuildContext, done: dict):
        stage = getattr(importlib.import_module(f"export.pipeline.{name}"), f"stage_{name}")
        return stage(ctx, **{k: done.get(k) for k in takes})
    run.__name__ = run.__qualname__ = f"stage_{name}"
    return run


#: The stages of a build, in order: ``stage(ctx, done) -> StageResult | None``, ``done``
#: the earlier stages' records by name; each stage's ``takes`` are the records it reads.
#: (The planter's and the duckbill's records also hand over the design in use, which every
#: later stage reads through the context: BuildContext.adopt.)
STAGES: list[tuple[str, Callable]] = [
    ("planter", _stage("planter")),
    ("duckbill", _stage("duckbill")),
    ("picker", _stage("picker")),
    ("machine", _stage("machine")),
    ("parts", _stage("parts", takes=("machine",))),      # the distributor's parts
    # after the parts: verified on the shipped gear DXFs (the parts' reads reused)
    ("gears", _stage("gears", takes=("parts",))),
    ("assembly", _stage("assembly")),
    # the parts' early sweeps, the gears' mesh verification, the distributor and the
    # machine's combined sweep
    ("interference check", _stage("check", takes=("parts", "gears", "machine"))),
]

#: The config tables a stage needs (any one of them); a stage not listed always runs. A
#: build numbers only the stages that run ("[1/6]" for a picker-only config, not "[1/8]
#: planter done in 0.0 s").
STAGE_NEEDS = {"planter": ("planter",), "duckbill": ("planter",), "picker": ("picker",),
               "machine": ("machine",), "gears": ("planter", "gears")}


def stages_to_run(config: dict, stages=None) -> list[tuple[str, Callable]]:
    """The stages (of ``stages``, default :data:`STAGES`) that have something to do for
    ``config``, in order."""
    return [(name, stage) for name, stage in (STAGES if stages is None else stages)
            if name not in STAGE_NEEDS or any(key in config for key in STAGE_NEEDS[name])]

#: Each stage's usual share of a seed build's time, for the estimate of the time left
#: (the seed build of 08feb9a, manifold3d 4.0, 2 cores at load 9: 1.7, 18.4, 4.3, 67.0,
#: 120.2, 41.9, 33.8 and 9.9 s; the check's sweeps run during the parts stage, so the
#: check itself is short).
STAGE_WEIGHTS = {"planter": 0.01, "duckbill": 0.06, "picker": 0.01, "machine": 0.23,
                 "parts": 0.40, "gears": 0.14, "assembly": 0.11, "interference check": 0.03}


def stage_weights(settings, synth: bool) -> dict[str, float]:
    """Shares of the time left: a synthesis is about as long as the rest of a build, and
    stages with nothing to do (a picker-only config) take none."""
    weights = dict(STAGE_WEIGHTS)
    if synth:
        weights["planter"] = 0.45
    if settings.planter is None:
        weights.update(planter=0.0, gears=0.0 if settings.gears is None else weights["gears"],
                       picker=0.1)                  # the picker's own share of its package
    if settings.picker is None:
        weights["picker"] = 0.0
    return weights


def run_stages(ctx: BuildContext, say) -> tuple[tuple[Verdict, ...], dict,
                                                list[tuple[str, StageResult]]]:
    """Every stage in order: (verdicts in order, summary sections, (name, result) pairs)."""
    weights = stage_weights(ctx.settings, ctx.synth)
    stages = stages_to_run(ctx.config)
    clock = StageClock([(name, weights.get(name, 0.1)) for name, _ in stages], say)
    verdicts: list[Verdict] = []
    sections: dict = {}
    results: list[tuple[str, StageResult]] = []
    done: dict[str, StageResult] = {}       # the stages' records by stage name
    for k, (name, stage) in enumerate(stages):
        clock.begin(k)
        result = stage(ctx, done)
        clock.end(k)
        if result is not None:
            done[name] = result
            ctx.adopt(result)
            verdicts += result.verdicts
            sections.update(result.sections)
            results.append((name, result))
    twice = duplicate_ids(verdicts)
    if twice:                              # a script reads a verdict by its id: one each
        raise AssertionError(f"verdict ids given twice: {', '.join(twice)}")
    return tuple(verdicts), sections, results


def build(config=None, out: str | Path = DEFAULT_OUTPUT, *, synth: bool = False,
          seed: int | None = None, force: bool = False,
          progress: Callable[[str], None] | None = None, poses: int | None = None,
          animation: bool = True, jobs: int | None = None) -> BuildResult:
    """Build the fabrication package into ``out``.

    ``config``: a parsed config, a TOML file, or None for the built-in seed case;
    ``out``: target folder, replaced only when the build completes; ``synth``:
    synthesise the planter design first (``[planter.synthesis]``); ``seed``: overrides
    ``planter.synthesis.seed``; ``force``: replace a non-empty ``out``; ``progress``:
    called with one line per stage; ``poses``: coarse poses per cycle of the
    interference check (default ``[check].poses``); ``animation``: write the assembly's
    side-view GIFs (the costliest part of the assembly stage); ``jobs``: processes for the
    independent work (:mod:`export.workers`; None: the CPU count); the same bytes whatever it is.

    Raises ConfigError for any user error (nothing is written then);
    export.errors.DesignFailure with ``synth`` when no design meets every requirement
    (exit 1, nothing written); export.errors.EnvironmentProblem when the output cannot be
    written or another run holds its lock (exit 3).
    """
    data = resolve_config(config)
    checked = check_config(data)           # the whole config, before any computation ...
    if synth:
        check_synthesis_reach(checked)
    out = check_output_dir(out, force=force, replaceable=replaceable_package)
    settings = design_config(checked)      # ... and the picker's design (scipy) after -o
    from export.report.build import build_report    # (the report's engines: after both)
    say = progress or (lambda message: None)
    if synth and settings.planter is None:
        raise ConfigError("planter", None, "a [planter] table (--synth synthesises the planter)")
    with atomic_output_dir(out, force=force, replaceable=replaceable_package) as tmp, \
            workers.using(jobs):
        ctx = BuildContext(config=data, folder=tmp, synth=synth, seed=seed, poses=poses,
                           animation=animation, settings=settings)
        verdicts, sections, results = run_stages(ctx, say)
        clean = all_passed(verdicts)
        failed = failed_checks(verdicts)
        # what failed, with figure and limit (no key when clean: the seed's bytes stay)
        summary = {"clean": clean, "verdicts": verdict_records(verdicts),
                   **({"failed": failed} if failed else {}), **sections}
        write_json(ctx.register("summary.json"), summary)
        ctx.register("report.md").write_text(build_report(verdicts, results),
                                             encoding="utf-8")
        workers.finish()                   # the plots and GIFs drawn in the background
        entries = manifest_entries(ctx)
        write_json(tmp / "manifest.json", {"generator": "geargen", "clean": clean,
                                           "versions": software_versions(),
                                           "files": [e.as_dict() for e in entries]})
    return BuildResult(out=out, files=entries, summary=summary, clean=clean)
