"""`geargen build` twice: the command line's build of the seed case (one job) writes the
bytes of the session's package (the API's build, a job per CPU)."""
from export.cli import main
from tests.helpers import SEED_CODE


def test_two_runs_give_identical_manifests(tmp_path, request):
    # built before the session's package is asked for: another worker builds that meanwhile
    b = tmp_path / "b"
    assert main(["build", "-o", str(b), "--quiet", "--jobs", "1"]) == SEED_CODE
    a, result = request.getfixturevalue("seed_package")
    assert result.clean == (SEED_CODE == 0)
    assert (a / "manifest.json").read_bytes() == (b / "manifest.json").read_bytes()
