"""`geargen check` reports progress through a long sweep (pairs swept of all, ETA) on stderr."""
import json
import re
from pathlib import Path

from export.cli import main

SEED = Path(__file__).resolve().parent.parent / "export" / "examples" / "seed.toml"


def test_check_prints_pairs_swept_of_all(capsys):
    code = main(["check", str(SEED), "--poses", "72", "--mechanism", "planter", "--json"])
    captured = capsys.readouterr()
    pairs = json.loads(captured.out)["pairs"]
    lines = re.findall(r"planter: (\d+)/(\d+) pairs swept over 72 poses, ETA (\d+) s", captured.err)
    assert code in (0, 1) and lines
    done, total, eta = lines[-1]
    assert int(done) == int(total) == len(pairs) and int(eta) == 0
    assert [int(d) for d, _, _ in lines] == sorted(int(d) for d, _, _ in lines)
