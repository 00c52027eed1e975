"""`geargen build` twice: the command line's build of the seed case (one job) writes the
bytes of the session's package (the API's build, a job per CPU)."""
import json

import pytest

from export.cli import main
from tests.helpers import SEED_CODE

#: What the check's poses and the animation make (the cheap build below has 90 poses and no
#: GIFs): the check's results and curves, the hand-over sweep over the same poses (its
#: closest poses and clearances), and the report and summary that quote them.
FROM_POSES = {"check/check.json", "check/clearance.png", "machine/handover.json", "report.md",
              "summary.json"}
GIFS = {"assembly/picker.gif", "assembly/planter.gif", "machine/handover.gif"}


def _manifest(folder):
    return {f["path"]: f["sha256"]
            for f in json.loads((folder / "manifest.json").read_text())["files"]}


def test_a_cheap_build_on_one_job_writes_the_session_package_s_parts(tmp_path, request):
    """The cheap build (--poses 90 --no-animation, one job, the command line) against the
    session's package (the default build, a job per CPU, the API): every file but what the
    poses and the GIFs make is the same, byte for byte (107 of the seed's 115), and those
    five do differ (the test sees the poses)."""
    b = tmp_path / "b"
    assert main(["build", "-o", str(b), "--quiet", "--jobs", "1", "--poses", "90",
                 "--no-animation"]) == SEED_CODE
    a, result = request.getfixturevalue("seed_package")
    full, cheap = _manifest(a), _manifest(b)
    assert set(full) - set(cheap) == GIFS and set(cheap) <= set(full)
    differ = {p for p in cheap if cheap[p] != full[p]}
    assert differ == FROM_POSES, differ ^ FROM_POSES      # each of them does quote the poses


@pytest.mark.slow          # a second default build: about a minute on one job
def test_two_runs_give_identical_manifests(tmp_path, request):
    # built before the session's package is asked for: another worker builds that meanwhile
    b = tmp_path / "b"
    assert main(["build", "-o", str(b), "--quiet", "--jobs", "1"]) == SEED_CODE
    a, result = request.getfixturevalue("seed_package")
    assert result.clean == (SEED_CODE == 0)
    assert (a / "manifest.json").read_bytes() == (b / "manifest.json").read_bytes()
