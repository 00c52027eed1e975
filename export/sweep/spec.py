"""The sweep file: its cases (a grid or a list), each case's config, seed and input hash.

Everything here is checked before any case runs: a bad sweep file, a grid key typo or a
value out of range is a :class:`geargen.errors.ConfigError` naming the key (exit 2).
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path

from geargen.config import load_toml
from geargen.errors import ConfigError

#: Bumped when what a case writes changes, so old results are not reused.
FORMAT = 2


@dataclass(frozen=True)
class RunOptions:
    build: bool = False
    poses: int | None = None
    animation: bool = True

    def as_dict(self) -> dict:
        return {"build": self.build, "poses": self.poses, "animation": self.animation}


@dataclass(frozen=True)
class Case:
    """One case: its index, the values it sets, its full config, seed and input hash."""
    index: int
    values: dict
    config: dict
    seed: int
    input_hash: str

    @property
    def name(self) -> str:
        return f"case-{self.input_hash[:12]}"


@dataclass(frozen=True)
class SweepSpec:
    source: Path
    base: Path
    seed: int
    keys: tuple[str, ...]
    cases: tuple[Case, ...]
    run: RunOptions


def _canonical(obj) -> str:
    # the input hash's key: compact on purpose (a hash input, not a file), so not formats/json.py
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def set_key(config: dict, dotted: str, value) -> None:
    """Set ``a.b.c`` in a nested dict, creating tables on the way."""
    parts = dotted.split(".")
    node = config
    for k, part in enumerate(parts[:-1]):
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ConfigError(f"sweep key {dotted}", value,
                              f"a key inside a table ({'.'.join(parts[:k + 1])} is a value)")
        node = child
    node[parts[-1]] = value


def _check_key(key) -> str:
    if not isinstance(key, str) or not key or any(not p for p in key.split(".")):
        raise ConfigError("sweep key", key, 'a dotted config key such as "planter.S0"')
    return key


def case_seed(sweep_seed: int, values: dict) -> int:
    """The synthesis seed of a case: from the sweep seed and the case's values only."""
    digest = hashlib.sha256(f"{sweep_seed}:{_canonical(values)}".encode()).digest()
    return int.from_bytes(digest[:4], "big")


def _case_values(data: dict) -> tuple[tuple[str, ...], list[dict]]:
    """(varied keys, one dict of values per case) from ``[grid]`` or ``[[cases]]``."""
    grid, listed = data.get("grid"), data.get("cases")
    if (grid is None) == (listed is None):
        raise ConfigError("sweep", sorted(data), "exactly one of [grid] or [[cases]]")
    if grid is not None:
        if not isinstance(grid, dict) or not grid:
            raise ConfigError("sweep.grid", grid, "a table of key = [values]")
        for k, v in grid.items():
            _check_key(k)
            if not isinstance(v, list) or not v:
                raise ConfigError(f"sweep.grid.{k}", v, "a non-empty list of values")
        keys = tuple(grid)
        return keys, [dict(zip(keys, combo)) for combo in itertools.product(*grid.values())]
    if not isinstance(listed, list) or not listed or not all(isinstance(c, dict) and c
                                                             for c in listed):
        raise ConfigError("sweep.cases", listed, "a list of [[cases]] tables, each non-empty")
    keys = tuple(dict.fromkeys(k for c in listed for k in c))
    for k in keys:
        _check_key(k)
    return keys, [dict(c) for c in listed]


def _run_options(data: dict) -> RunOptions:
    """``[run]``: build, poses, animation."""
    run_t = data.get("run", {})
    if not isinstance(run_t, dict):
        raise ConfigError("sweep.run", run_t, "a table")
    for k in run_t:
        if k not in ("build", "poses", "animation"):
            raise ConfigError(f"sweep.run.{k}", run_t[k], "one of build, poses, animation")
    for k in ("build", "animation"):
        if k in run_t and not isinstance(run_t[k], bool):
            raise ConfigError(f"sweep.run.{k}", run_t[k], "true or false")
    poses = run_t.get("poses")
    if poses is not None and (isinstance(poses, bool) or not isinstance(poses, int)
                              or not 36 <= poses <= 100000):
        raise ConfigError("sweep.run.poses", poses, "an integer in [36, 100000]")
    return RunOptions(build=run_t.get("build", False), poses=poses,
                      animation=run_t.get("animation", True))


def _cases(base_config: dict, values: list[dict], seed: int, run: RunOptions) -> tuple[Case, ...]:
    """Each case's config (the base with its keys set), seed and input hash; repeats refused."""
    seen: dict[str, int] = {}                   # input hash -> the case index that has it
    cases: list[Case] = []
    for index, v in enumerate(values, 1):
        config = copy.deepcopy(base_config)
        for k, value in v.items():
            set_key(config, k, value)
        seed_ = case_seed(seed, v)
        if "planter" in config and "planter.synthesis.seed" not in v:   # a varied seed is kept
            set_key(config, "planter.synthesis.seed", seed_)
        elif "planter.synthesis.seed" in v:
            seed_ = v["planter.synthesis.seed"]
        _check_case_config(config, index, v)
        h = hashlib.sha256(_canonical({"format": FORMAT, "config": config,
                                       "run": run.as_dict()}).encode()).hexdigest()
        if h in seen:
            raise ConfigError("sweep", v, f"distinct cases (case {index} repeats case {seen[h]})")
        seen[h] = index
        cases.append(Case(index=index, values=v, config=config, seed=seed_, input_hash=h))
    return tuple(cases)


def _check_case_config(config: dict, index: int, values: dict) -> None:
    """Each case's whole config validated before anything runs: a grid key typo
    (``planter.S00``) or a value out of range is exit 2 up front, naming the key, not a
    failure of every case."""
    from export.config import build_config, check_synthesis_reach
    try:
        check_synthesis_reach(build_config(config, need="none"))   # a planter case synthesises
    except ConfigError as exc:
        first = exc.errors[0]
        raise ConfigError(first.key, first.value, f"{first.allowed} (in sweep case {index}: "
                          + ", ".join(f"{k} = {v!r}" for k, v in values.items()) + ")") from None


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and validate a sweep file (ConfigError naming the key on bad input)."""
    path = Path(path)
    data = load_toml(path)
    allowed = {"base", "seed", "grid", "cases", "run"}
    for k in data:
        if k not in allowed:
            raise ConfigError(f"sweep.{k}", data[k], "one of " + ", ".join(sorted(allowed)))
    base = data.get("base")
    if not isinstance(base, str) or not base:
        raise ConfigError("sweep.base", base, "a config file path, relative to the sweep file")
    base_path = (path.parent / base).resolve()
    if not base_path.is_file():
        raise ConfigError("sweep.base", base, f"an existing file (looked for {base_path})")
    seed = data.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**32:
        raise ConfigError("sweep.seed", seed, "an integer in [0, 2^32)")
    keys, values = _case_values(data)
    run = _run_options(data)
    base_config = load_toml(base_path)
    if "planter" not in base_config and not run.build:
        raise ConfigError("sweep.run.build", run.build,
                          "true for a base without [planter] (there is nothing to synthesise)")
    return SweepSpec(source=path, base=base_path, seed=seed, keys=keys,
                     cases=_cases(base_config, values, seed, run), run=run)
