"""All validation up front (issue 28): every error found listed, integers as written, the
key that is wrong named, nothing written."""
import re

import pytest

from export.cli import main
from export.config import build_config
from export.pipeline.examples import example_text
from geargen.config import Table, parse_toml
from geargen.errors import ConfigError, ConfigErrors, MAX_ERRORS


def _seed_text(**replace) -> str:
    text = example_text("seed")
    for pattern, new in replace.items():
        text, n = re.subn(rf"^{pattern} = \S+", f"{pattern} = {new}", text, count=1, flags=re.M)
        assert n == 1, pattern
    return text


def test_every_table_s_error_is_listed_one_line_each(tmp_path, capsys):
    """Four tables with an error each: exit 2, four lines naming key, value and range, in
    the config's order, and no output folder."""
    cfg = tmp_path / "bad.toml"
    cfg.write_text(_seed_text(L1="-3", module="0", claws="6.5", forward_speed="-1"))
    out = tmp_path / "o"
    assert main(["build", str(cfg), "-o", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["geargen: error: planter.design.L1 = -3: a number in (0, 10000] mm",
                   "geargen: error: gears.module = 0: a number in [0.05, 50] mm",
                   "geargen: error: picker.claws = 6.5: an integer in [1, 100]",
                   "geargen: error: machine.forward_speed = -1: a number in (0, 5000] mm/s"]
    assert not out.exists()


def test_several_errors_are_one_config_error_for_the_api():
    data = parse_toml(_seed_text(L1="-3", module="0"), source="bad")
    with pytest.raises(ConfigError) as exc:
        build_config(data)
    assert isinstance(exc.value, ConfigErrors) and exc.value.key == "planter.design.L1"
    assert [e.key for e in exc.value.errors] == ["planter.design.L1", "gears.module"]
    # one error stays a plain ConfigError
    with pytest.raises(ConfigError) as one:
        build_config(parse_toml(_seed_text(module="0"), source="bad"))
    assert not isinstance(one.value, ConfigErrors) and one.value.key == "gears.module"


def test_at_most_max_errors_are_listed():
    assert ConfigErrors([ConfigError(f"k{i}", i, "x") for i in range(50)]).errors[-1].key == \
        f"k{MAX_ERRORS - 1}"


@pytest.mark.parametrize("value, shown", [(18446744073709551615, "18446744073709551615"),
                                          (10 ** 400, "1" + "0" * 76 + "...")])
def test_integers_are_shown_as_written(value, shown):
    with pytest.raises(ConfigError) as exc:
        Table({"claws": value}, "picker").number("claws", lo=1, hi=100, integer=True)
    assert str(exc.value) == f"picker.claws = {shown}: an integer in [1, 100]"
    with pytest.raises(ConfigError) as exc:
        Table({"x": [value]}, "t").numbers("x", lo=0, hi=1)
    assert str(exc.value).startswith(f"t.x[0] = {shown}")


def test_a_vanishing_carrier_arm_is_blamed_not_the_soil_line(tmp_path, capsys):
    """L1 = 1e-300 used to be reported as planter.soil_y; the arm is what is wrong."""
    cfg = tmp_path / "l1.toml"
    cfg.write_text(_seed_text(L1="1e-300"))
    assert main(["analyze", str(cfg)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("geargen: error: planter.design.L1 = 1e-300: a carrier arm that lifts "
                          "the beak out of the soil")


def test_ctrl_c_while_the_command_line_loads_is_one_line_exit_130():
    """The console command's start-up handler (export.startup, standard library only,
    installed before numpy or any geargen module loads): an interrupt during the imports
    prints one line and exits 128 + SIGINT, no traceback."""
    import subprocess
    import sys
    code = ("import sys; sys.argv = ['geargen']\n"
            "from export.startup import install_startup_handlers\n"
            "install_startup_handlers()\n"
            "import os, signal, time\n"
            "os.kill(os.getpid(), signal.SIGINT)\n"
            "time.sleep(30)\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 130
    assert p.stderr == "geargen: interrupted while starting; no output was written\n"


def test_a_library_s_progress_prints_get_the_one_prefix():
    """The synthesis prints its generations with print(file=stream): through PrefixedStream
    every line starts with 'geargen: synth: ' like every other progress line."""
    import io

    from export.progress import PrefixedStream
    out = io.StringIO()
    stream = PrefixedStream(out, "synth: ")
    print("gen    1/80  deviation 3.2", file=stream, flush=True)
    print("gen   10/80", "x", file=stream)
    assert out.getvalue() == "geargen: synth: gen    1/80  deviation 3.2\ngeargen: synth: gen   10/80 x\n"


#: The index the depth requirement _with_depth adds gets: after the seed's own.
DEPTH_INDEX = example_text("seed").count("[[planter.requirements]]")


def _with_depth(depth: float, tolerance: float = 5.0) -> str:
    """The seed with a depth constraint after its own requirements
    (planter.requirements[DEPTH_INDEX])."""
    text = _seed_text()
    i = text.index("[gears]")
    i = text.rindex("\n# ---", 0, i)
    return (text[:i] + f'\n[[planter.requirements]]\nkind = "depth"\ndepth = {depth}\n'
            f"tolerance = {tolerance}\n" + text[i:])


def test_a_depth_no_synthesis_can_reach_is_refused_up_front(tmp_path, capsys):
    """Issue 28: a depth of 900 mm used to be found by a failed synthesis (35 s); now
    synth, build --synth and a sweep refuse it before any GA, naming the requirement and
    the reach (seed bounds: L2 <= 240 mm, carrier 50 mm + L1 above the soil: 190 mm)."""
    from export.config import check_synthesis_reach
    cfg = tmp_path / "deep.toml"
    cfg.write_text(_with_depth(900.0))
    for argv in (["synth", str(cfg), "-o", str(tmp_path / "s")],
                 ["build", "--synth", str(cfg), "-o", str(tmp_path / "b")]):
        assert main(argv + ["--quiet"]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"geargen: error: planter.requirements[{DEPTH_INDEX}].depth = 900: "
                              "at most 190 mm + tolerance 5 mm for a synthesis"), err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["deep.toml"]
    # the design in use is analysed, not refused: its depth is a figure, the row MISSED
    assert main(["analyze", str(cfg)]) == 1
    assert "MISSED    required 900 mm" in capsys.readouterr().out
    # the limit itself: 195 - 5 is within reach, 195.1 - 5 is not
    check_synthesis_reach(build_config(parse_toml(_with_depth(195.0), source="ok")))
    with pytest.raises(ConfigError, match=rf"planter\.requirements\[{DEPTH_INDEX}\]\.depth = 195\.1"):
        check_synthesis_reach(build_config(parse_toml(_with_depth(195.1), source="deep")))


def test_no_design_within_the_bounds_plants_deeper_than_the_reach():
    """The reach's derivation against the planter's own depth: 20 000 random designs in
    the seed's synthesis bounds; those whose carrier keeps 50 mm + L1 above the soil (the
    synthesis's constraint) plant at most L2 - 50 mm deep, and the deepest come close."""
    import numpy as np
    from linkage.planter_evaluation import evaluate_planter
    from linkage.synthesis_vector import batch_from_vectors
    settings = build_config(parse_toml(_with_depth(100.0), source="seed"))
    case, b = settings.planter.case, settings.synthesis.bounds
    rng = np.random.default_rng(28)
    N, n = 20000, settings.planter.design.knots
    X = np.column_stack([rng.uniform(*b.L1, N), rng.uniform(*b.L2, N),
                         rng.uniform(-180, 180, (N, 2)),
                         np.sort(rng.uniform(1, 359, (N, n)), axis=1),
                         np.sort(rng.uniform(1, 359, (N, n)), axis=1)])
    m = evaluate_planter(case, batch_from_vectors(X, n), with_hole=False, with_radius=False)
    kept = m.housing_clearance >= settings.synthesis.min_housing_clearance
    assert kept.sum() > 1000
    margin = X[kept, 1] - settings.synthesis.min_housing_clearance - m.depth[kept]
    assert margin.min() >= -1e-9
    assert m.depth[kept].max() > 0.8 * (b.L2[1] - settings.synthesis.min_housing_clearance)
