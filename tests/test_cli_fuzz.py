"""Fuzzing the seed config through `geargen analyze` and the build's validation (issue 14).

Hypothesis mutates the seed config: any key or table replaced by an extreme
magnitude, NaN/inf, a wrong type, a deep nesting, an unknown key or table, or
removed.  Every case must end in exit 0, 1 or 2 with at most one line on
stderr and never a traceback; the build's validation (``build_config``) either
accepts the config or raises ConfigError.  In-process (fast); a few cases also
run as real processes.
"""
import copy
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from geargen.errors import MAX_ERRORS
from hypothesis import HealthCheck, given, settings, strategies as st

from export.cli import main
from export.pipeline.examples import example_text
from export.config import build_config
from geargen.config import parse_toml
from geargen.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent
SEED_TEXT = example_text("seed")
SEED = parse_toml(SEED_TEXT)


# ------------------------------------------------------------------ a TOML writer for any value
def _key(k: str) -> str:
    return json.dumps(k)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def dumps(data: dict) -> str:
    """Top-level tables as headers, everything inside as inline values."""
    lines = []
    for k, v in data.items():
        if isinstance(v, dict):
            lines.append(f"[{_key(k)}]")
            lines += [f"{_key(kk)} = {_value(vv)}" for kk, vv in v.items()]
        else:
            lines.insert(0, f"{_key(k)} = {_value(v)}")
    return "\n".join(lines) + "\n"


def paths(value, prefix=()):
    """Every key path into the config (dict keys and list indices)."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield prefix + (k,)
            yield from paths(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield prefix + (i,)
            yield from paths(v, prefix + (i,))


PATHS = list(paths(SEED))

extreme = st.sampled_from([1e300, -1e300, 1e308, -1e308, 1e12, -1e12, 5e-324, -0.0, 0.0,
                           float("nan"), float("inf"), float("-inf"), 2**63 - 1, -2**63, 0, -1,
                           1e-12, 2**31])
scalars = st.one_of(extreme, st.floats(allow_nan=True, allow_infinity=True), st.integers(),
                    st.booleans(), st.text(max_size=20))


def nested(depth: int):
    return st.sampled_from(["list", "table"]).map(lambda kind: _nest(kind, depth))


def _nest(kind, depth):
    v = 1
    for _ in range(depth):
        v = [v] if kind == "list" else {"a": v}
    return v


values = st.one_of(scalars, st.lists(scalars, max_size=5),
                   st.dictionaries(st.text(min_size=1, max_size=8), scalars, max_size=3),
                   st.integers(1, 40).flatmap(nested))


@st.composite
def mutated(draw):
    data = copy.deepcopy(SEED)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(PATHS))
        parent = data
        try:
            for p in path[:-1]:
                parent = parent[p]
            action = draw(st.sampled_from(["replace", "replace", "replace", "delete", "unknown"]))
            if action == "delete":
                del parent[path[-1]]
            elif action == "unknown" and isinstance(parent, dict):
                parent[draw(st.sampled_from(["chek", "L3", "tolerence", "x"]))] = draw(values)
            else:
                parent[path[-1]] = draw(values)
        except (KeyError, IndexError, TypeError):
            pass                                   # an earlier mutation removed the path
    if draw(st.booleans()) and draw(st.integers(0, 9)) == 0:
        data[draw(st.sampled_from(["chek", "planter2", "gear"]))] = {"a": 1}
    return data


def _check_outcome(code, err):
    assert code in (0, 1, 2), err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    # one line, or one line per error found (each table's, at most MAX_ERRORS)
    assert len(lines) <= 1 or (len(lines) <= MAX_ERRORS and
                               all(line.startswith("geargen: error: ") for line in lines)), err


#: Cases in the default suite and in the slow tier (issue 21: 600 in-process analyses are
#: about a minute of one worker; the default suite's 150 draw every mutation kind).
FUZZ_QUICK, FUZZ_SLOW = 150, 600
FUZZ_SETTINGS = dict(deadline=None, derandomize=True,
                     suppress_health_check=[HealthCheck.too_slow,
                                            HealthCheck.function_scoped_fixture,
                                            HealthCheck.data_too_large])


@settings(max_examples=FUZZ_QUICK, **FUZZ_SETTINGS)
@given(data=mutated())
def test_fuzzed_seed_config_never_tracebacks(data, tmp_path_factory, capsys):
    _fuzz_one(data, tmp_path_factory, capsys)


@pytest.mark.slow
@settings(max_examples=FUZZ_SLOW, **FUZZ_SETTINGS)
@given(data=mutated())
def test_fuzzed_seed_config_never_tracebacks_many(data, tmp_path_factory, capsys):
    _fuzz_one(data, tmp_path_factory, capsys)


def _fuzz_one(data, tmp_path_factory, capsys):
    text = dumps(data)
    folder = tmp_path_factory.mktemp("fz", numbered=True)
    path = folder / "c.toml"
    path.write_text(text, encoding="utf-8")
    code = main(["analyze", str(path)])
    out, err = capsys.readouterr()
    _check_outcome(code, err)
    try:
        parsed = parse_toml(text)
    except ConfigError:
        assert code == 2
        return
    try:
        build_config(parsed)                   # anything but a ConfigError fails the test
    except ConfigError:
        assert code == 2                       # analyze validates the same config first


@pytest.mark.parametrize("text", [
    "a = " + "[" * 5000 + "]" * 5000,
    SEED_TEXT.replace("S0 = 180.0", "S0 = 1e300"),
    SEED_TEXT.replace("L1 = 114.0", "L1 = 1e12"),
    SEED_TEXT.replace("width = 45.0", "width = nan"),
    SEED_TEXT.replace("[check]", "[chek]"),
], ids=["deep-list", "S0-1e300", "L1-1e12", "beak-width-nan", "unknown-table"])
def test_fuzz_cases_as_real_processes(tmp_path, text):
    p = tmp_path / "c.toml"
    p.write_text(text)
    for argv in (["analyze", str(p)], ["build", str(p), "-o", str(tmp_path / "out")]):
        proc = subprocess.run([sys.executable, "-m", "export.cli", *argv], capture_output=True,
                              text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)), timeout=120)
        assert proc.returncode == 2, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
        assert not (tmp_path / "out").exists()
