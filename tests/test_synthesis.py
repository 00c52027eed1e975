"""Planter synthesis: the vectorised problem, the default run on the seed case, the CLI."""
import csv
import json

import numpy as np
import pytest

from export.cli import main
from linkage.planter_config import planter_config
from linkage.synthesis import NearIdentitySampling, PlanterProblem, SortedKnots, select_design
from linkage.synthesis_config import SynthesisConfig

# The seed paper's claims (SPEC §1): a synthesised design must beat all of them at once.
SEED_DEVIATION, SEED_SWING, SEED_CONVEXITY = 5.64, 45.9, 0.395


@pytest.fixture
def problem(planter_example):
    cfg = planter_config(planter_example)
    return PlanterProblem(cfg.case, cfg.design.knots, SynthesisConfig())


def population(problem, size=64, seed=3):
    rng = np.random.default_rng(seed)
    X = NearIdentitySampling(problem.n)._do(problem, size, random_state=rng)
    return SortedKnots(problem.n)._do(problem, X)


def test_population_evaluation_equals_one_individual_at_a_time(problem):
    X = population(problem)
    out = {}
    problem._evaluate(X, out)
    for k in range(len(X)):
        one = {}
        problem._evaluate(X[k:k + 1], one)
        assert np.allclose(out["F"][k], one["F"][0], rtol=1e-12, atol=1e-12)
        assert np.allclose(out["G"][k], one["G"][0], rtol=1e-12, atol=1e-12)


def test_a_design_in_a_batch_has_the_same_bits_as_alone(problem):
    """Invalid designs (ratio <= 0) in the batch must not leak into their neighbours'
    numbers: once one non-monotone Phi spoiled the half-turn search of every later
    row (a colliding design then read as 57 mm clear)."""
    X = population(problem, 600, seed=7)
    ok = problem.metrics(X).planter.min_ratio > 0
    assert 0 < ok.sum() < len(X)                     # both kinds in the batch
    out = {}
    problem._evaluate(X, out)
    for k in range(len(X)):
        one = {}
        problem._evaluate(X[k:k + 1], one)
        assert np.array_equal(out["F"][k], one["F"][0]) and np.array_equal(out["G"][k], one["G"][0]), k


@pytest.mark.parametrize("objectives", [None, ("deviation", "rho_min", "swing")])
def test_the_problem_skips_only_metrics_it_does_not_read(planter_example, objectives):
    """The synthesis leaves out the path's height and (unless an objective) the radii of
    curvature: F and G are bit for bit those of the full evaluation."""
    from dataclasses import replace
    from linkage.planter_evaluation import evaluate_planter
    from linkage.synthesis_criteria import SynthesisMetrics
    from linkage.synthesis_vector import batch_from_vectors
    cfg = planter_config(planter_example)
    problem = PlanterProblem(cfg.case, cfg.design.knots,
                             replace(SynthesisConfig(), objectives=objectives))
    X = population(problem, 200, seed=11)
    out = {}
    problem._evaluate(X, out)
    with np.errstate(all="ignore"):
        full = SynthesisMetrics(evaluate_planter(cfg.case, batch_from_vectors(X, problem.n)), None)
        F = problem.objectives_of(full)
    assert full.planter.height is not None and full.planter.rho_min_sun is not None
    assert np.array_equal(out["F"], np.where(np.isfinite(F), F, 1e9))
    assert np.array_equal(out["G"], problem.constraints_of(X, full))
    skipped = problem.metrics(X).planter
    assert skipped.height is None and skipped.hole_width is None
    assert (skipped.rho_min_sun is None) == (objectives is None)


def test_sampling_gives_sorted_mostly_valid_designs(problem):
    X = population(problem, 400)
    n = problem.n
    assert np.all(np.diff(X[:, 4:4 + n], axis=1) >= 0) and np.all(np.diff(X[:, 4 + n:], axis=1) >= 0)
    assert np.all((X >= problem.xl) & (X <= problem.xu))
    assert (problem.metrics(X).planter.min_ratio > 0).mean() > 0.5


def test_constraint_values_of_the_seed_design(problem):
    from linkage.synthesis_vector import vector_from_design
    from tests.helpers import SEED_DESIGN
    out = {}
    problem._evaluate(vector_from_design(SEED_DESIGN)[None, :], out)
    F, G = out["F"][0], out["G"][0]
    assert F[0] == pytest.approx(21.496, abs=0.02) and -F[1] == pytest.approx(0.7145, abs=0.005)
    assert F[2] == pytest.approx(45.43, abs=0.02)
    names = problem.constraint_names
    assert G[names.index("height target 3 (y >= -68 mm)")] == pytest.approx(-1.32, abs=0.02)
    # target 4 is 16.07 mm off: more than the 10 mm a target may be missed by
    assert G[names.index("position target 4 reached within 10 mm (max_deviation)")] == \
        pytest.approx(6.07, abs=0.02)


def test_repair_keeps_knots_strictly_inside_and_increasing(problem):
    X = population(problem, 8)
    X[:, 4:7] = [0.0, 0.0, 360.0]       # clipped onto the bounds by a variation operator
    X[:, 7:10] = [200.0, 200.0, 200.0]
    R = SortedKnots(problem.n)._do(problem, X)
    for block in (R[:, 4:7], R[:, 7:10]):
        assert np.all(np.diff(block, axis=1) > 0) and np.all(block > 0) and np.all(block < 360)
    out = {}
    problem._evaluate(R, out)           # evaluates; the spacing constraint flags them
    assert np.all(out["G"][:, 0] > 0) and np.all(np.isfinite(out["F"]))


def test_knee_and_weights():
    F = np.array([[0.0, 1.0], [0.2, 0.2], [1.0, 0.0], [0.6, 0.3]])
    assert select_design(F) == 1
    assert select_design(F, weights=[1.0, 0.0]) == 0
    assert select_design(F, weights=[0.0, 1.0]) == 2


def _read_csv(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("synth") / "out"
    from tests.helpers import EXAMPLES
    code = main(["synth", str(EXAMPLES / "planter.toml"), "-o", str(out), "--quiet", "--json"])
    return code, out


def test_default_run_beats_every_seed_claim(default_run, capsys):
    code, out = default_run
    assert code == 0
    rows = _read_csv(out / "pareto.csv")
    assert list(rows[0])[:10] == ["L1", "L2", "psi_a", "psi_b", "phi_1", "phi_2", "phi_3",
                                  "chi_1", "chi_2", "chi_3"]
    assert list(rows[0])[10:] == ["deviation_sum", "convexity", "swing_deg", "cv", "carrier_sense",
                                  "depth_mm", "release_above_bottom_mm",
                                  "released_pot_clearance_mm", "release_check"]
    # the synthesis plans the release: its knee passes the exact check (the planting
    # process on the planned opening), and so do most of the front
    assert sum(r["release_check"] == "pass" for r in rows) >= len(rows) // 2
    beating = [r for r in rows if float(r["deviation_sum"]) < SEED_DEVIATION
               and float(r["swing_deg"]) < SEED_SWING and float(r["convexity"]) > SEED_CONVEXITY
               and float(r["cv"]) == 0.0 and 100 <= float(r["L1"]) <= 130
               and 180 <= float(r["L2"]) <= 240]
    assert len(beating) >= 10

    code = main(["analyze", str(out / "chosen.toml"), "--json"])
    s = json.loads(capsys.readouterr().out)
    # the synthesis plans the release and the drive: the chosen design's duckbill and its
    # planting process, judged on their own by analyze, pass
    assert s["duckbill"]["ok"] and s["planting"]["ok"] and code == 0
    assert s["deviation_sum"] < SEED_DEVIATION and s["swing_deg"] < SEED_SWING
    assert min(s["convexity"].values()) > SEED_CONVEXITY
    assert s["height"] > 200 and all(r["met"] for r in s["requirements"] if r["role"] == "constraint")
    assert 100 <= s["design"]["L1"] <= 130 and 180 <= s["design"]["L2"] <= 240

    # analyze reproduces the chosen design's row of pareto.csv exactly
    d = s["design"]
    values = [d["L1"], d["L2"], d["psi_a"], d["psi_b"], *d["phi"], *d["chi"]]
    row = next(r for r in rows if [float(v) for v in list(r.values())[:10]] == values)
    assert float(row["deviation_sum"]) == s["deviation_sum"]
    assert float(row["swing_deg"]) == s["swing_deg"]
    assert float(row["convexity"]) == min(s["convexity"].values())


def test_default_run_writes_plots(default_run):
    _, out = default_run
    for name in ("pareto.png", "chosen.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"


# the smallest run that still makes a front of several designs (16 of 16, 3 generations as
# the sweep's cases): same seed, same bytes does not depend on the run's size (about 1 s
# CPU less per run than pop 40 for 8 generations)
SMALL = ["--pop", "16", "--gens", "3", "--quiet"]


def test_same_seed_same_bytes(tmp_path, planter_example_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["synth", str(planter_example_path), "-o", str(a), "--seed", "5", *SMALL]) in (0, 1)
    assert main(["synth", str(planter_example_path), "-o", str(b), "--seed", "5", *SMALL]) in (0, 1)
    for name in ("pareto.csv", "chosen.toml", "pareto.png", "chosen.png"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    c = tmp_path / "c"
    main(["synth", str(planter_example_path), "-o", str(c), "--seed", "6", *SMALL])
    assert (a / "pareto.csv").read_bytes() != (c / "pareto.csv").read_bytes()


@pytest.mark.parametrize("edit,named", [
    (("x = 65.5", "x = 2065.5"), "position target 2 reached within 10 mm"),
    (("y_min = -68.0", "y_min = 500.0"), "height target 3 (y >= 500 mm)"),
])
def test_unreachable_requirements_exit_1_and_still_write(tmp_path, capsys, planter_example_path,
                                                         edit, named):
    cfg = tmp_path / "c.toml"
    cfg.write_text(planter_example_path.read_text().replace(*edit))
    out = tmp_path / "out"
    assert main(["synth", str(cfg), "-o", str(out), "--pop", "40", "--gens", "10", "--quiet"]) == 1
    err = capsys.readouterr().err
    assert f"requirement not met: {named}" in err and "smallest violation found" in err
    assert "Traceback" not in err
    rows = _read_csv(out / "pareto.csv")
    assert rows and all(float(r["cv"]) > 0 for r in rows)
    assert (out / "chosen.toml").stat().st_size > 0


@pytest.mark.parametrize("table,key", [
    ('algorithm = "magic"', "planter.synthesis.algorithm"),
    ("pop = 3", "planter.synthesis.pop"),
    ("weights = [1.0]", "planter.synthesis.weights"),
    ("objectives = [\"speed\"]", "planter.synthesis.objectives"),
    ("bounds = { L1 = [130.0, 100.0] }", "planter.synthesis.bounds.L1"),
    ("colour = 3", "planter.synthesis.colour"),
    ('objectives = ["attitude", "deviation"]', "planter.synthesis.objectives"),
    ("weights = [0.0, 0.0, 0.0]", "planter.synthesis.weights"),
    ("min_knot_gap = 60.0\nbounds = { knots = [0.0, 200.0] }", "planter.synthesis.min_knot_gap"),
    ("bounds = { L1 = [0.0, 130.0] }", "planter.synthesis.bounds.L1"),
])
def test_bad_synthesis_settings_exit_2(tmp_path, capsys, planter_example_path, table, key):
    cfg = tmp_path / "c.toml"
    cfg.write_text(planter_example_path.read_text() + f"\n[planter.synthesis]\n{table}\n")
    assert main(["synth", str(cfg), "-o", str(tmp_path / "o"), "--gens", "2", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0]
    assert not (tmp_path / "o").exists()


def test_nsga3_is_selectable(tmp_path, planter_example_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text(planter_example_path.read_text() + '\n[planter.synthesis]\nalgorithm = "nsga3"\n')
    assert main(["synth", str(cfg), "-o", str(tmp_path / "o"), "--pop", "92", "--gens", "5",
                 "--quiet"]) in (0, 1)
    assert len(_read_csv(tmp_path / "o" / "pareto.csv")) >= 1


def test_stall_ends_the_run_before_the_generation_limit(planter_example):
    from linkage.synthesis import run_synthesis
    cfg = planter_config(planter_example)
    r = run_synthesis(cfg.case, cfg.design.knots, SynthesisConfig(pop=40, gens=3000, stall=3))
    assert 3 < r.generations < 3000
    assert r.evaluations <= 40 * r.generations
    limited = run_synthesis(cfg.case, cfg.design.knots, SynthesisConfig(pop=40, gens=7, stall=100))
    assert limited.generations == 7
