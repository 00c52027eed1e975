"""User errors never escape as tracebacks: malformed files and a fuzzed config loader.

Every command's config reading goes through the validators exercised here; a
wrong value of any kind must end as a ConfigError (one line, exit code 2).
"""
import copy
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from export.cli import main
from export.pipeline.examples import example_text
from geargen.config import Table, parse_toml
from geargen.errors import ConfigError

MALFORMED = Path(__file__).resolve().parent / "data" / "malformed"
SEED = parse_toml(example_text("seed"))


def validate_everything(config: dict) -> None:
    """Run every table's validator, as the commands do, without building anything heavy."""
    from linkage.synthesis_config import synthesis_config as settings_from
    from export.parts.config import parts_and_check
    from geargen.gear_config import gear_config_from_table
    from linkage.picker import design_picker
    from linkage.picker_config import picker_config_from_table
    from linkage.machine import machine_config_from_table
    from linkage.soil_config import soil_from_table
    from linkage.planter_config import planter_config

    planter_config(config)
    machine_config_from_table(Table(config.get("machine", {}), "machine"))
    soil_from_table(Table(config.get("soil", {}), "soil"))
    settings_from(config)
    gear_config_from_table(Table(config.get("gears", {}), "gears"))
    design_picker(picker_config_from_table(Table(config.get("picker", {}), "picker")))
    parts_and_check(config)


def test_the_seed_config_validates():
    validate_everything(copy.deepcopy(SEED))


@pytest.mark.parametrize("name", sorted(p.name for p in MALFORMED.glob("*.toml")))
def test_malformed_toml_one_line_exit_2(name, capsys):
    path = MALFORMED / name
    for command in (["analyze", str(path)], ["picker", str(path)], ["check", str(path)]):
        code = main(command)
        err = capsys.readouterr().err
        assert code == 2, (command, err)
        assert len(err.strip().splitlines()) == 1 and err.startswith("geargen: error: ")
        assert "Traceback" not in err


@pytest.mark.parametrize("name", sorted(p.name for p in MALFORMED.glob("*.csv")))
def test_malformed_csv_table_one_line_exit_2(name, tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    csv_path = (MALFORMED / name).as_posix()
    cfg.write_text(f'[gears]\nlaw = "table"\ntable = "{csv_path}"\ncenter_distance = 40.0\n')
    code = main(["gears", str(cfg), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and ("table" in err or name in err)
    assert not (tmp_path / "out").exists()


def test_a_good_csv_table_is_read(tmp_path):
    from geargen.gear_config import gear_config_from_table
    table = tmp_path / "law.csv"
    table.write_text("chi,phi\n# an ellipse-like law\n0,0\n90,70\n180,180\n270,290\n")
    cfg = gear_config_from_table(Table({"law": "table", "table": str(table),
                                        "center_distance": 40.0}, "gears"))
    assert cfg.table_chi == (0.0, 90.0, 180.0, 270.0) and cfg.table_phi[1] == 70.0


# ----------------------------------------------------------------------------- fuzzing
def _leaves(d, path=()):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, path + (k,))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, item in enumerate(v):
                yield from _leaves(item, path + (k, i))
        else:
            yield path + (k,)


LEAVES = sorted(_leaves(SEED), key=str)
TABLES = sorted({p[:-1] for p in LEAVES if p[:-1]}, key=str)

WEIRD = st.one_of(
    st.none(), st.booleans(), st.integers(-10**12, 10**12),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=6),
    st.lists(st.integers(-1000, 1000), max_size=6), st.dictionaries(st.text(max_size=4),
                                                                     st.integers(), max_size=3))


def _get(d, path):
    for k in path:
        d = d[k]
    return d


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(LEAVES), WEIRD), min_size=1, max_size=3),
       st.lists(st.tuples(st.sampled_from(TABLES), st.text(min_size=1, max_size=8), WEIRD),
                max_size=1),
       st.lists(st.sampled_from(LEAVES), max_size=2))
def test_fuzzed_configs_give_config_errors_only(changes, additions, removals):
    config = copy.deepcopy(SEED)
    for path, value in changes:
        parent = _get(config, path[:-1])
        if value is None:
            parent.pop(path[-1], None)
        else:
            parent[path[-1]] = value
    for path, key, value in additions:
        if value is not None:
            _get(config, path)[key] = value
    for path in removals:
        try:
            _get(config, path[:-1]).pop(path[-1], None)
        except (KeyError, IndexError, TypeError):
            pass
    try:
        validate_everything(config)
    except ConfigError as exc:
        text = str(exc)
        assert text and "\n" not in text
        # no NaN leaks into the message unless the user wrote it (as the value or a key name)
        assert "nan" not in text.lower() or "nan" in (repr(exc.value) + exc.key).lower()
