"""docs/config.md is what the validator says (issue 26: a README that cannot drift)."""
from __future__ import annotations

import re
from dataclasses import fields
from importlib import resources
from pathlib import Path

from export.pipeline.config_docs import config_reference, recorded_keys
from export.pipeline.examples import example_names, key_lines
from linkage.duckbill_config import DriveSpec

ROOT = Path(__file__).resolve().parent.parent


def test_docs_config_md_is_not_stale():
    """Regenerate with `geargen example --reference > docs/config.md`."""
    assert (ROOT / "docs" / "config.md").read_text(encoding="utf-8") == config_reference()


def test_every_key_written_in_an_example_is_documented():
    """Each key line of each shipped example template (read as text, not by the validator;
    commented-out keys too, but not the prose after a '#') has its row."""
    keys = recorded_keys()
    written = set()
    for name in example_names():
        text = (resources.files("export") / "examples" / f"{name}.toml").read_text(encoding="utf-8")
        lines = text.splitlines()
        written |= {re.sub(r"\[\d+\]", "[]", k) for n, k, commented in key_lines(text)
                    if not commented or "=" in lines[n].split("#")[1]}
    assert len(written) > 100
    missing = sorted(k for k in written if k not in keys)
    assert not missing, missing


def test_a_section_s_defaults_are_its_readers_dataclass_defaults():
    """[planter.duckbill.drive]: the documented defaults are DriveSpec's field defaults,
    the allowed texts the validator's ranges."""
    keys = recorded_keys()
    for f in fields(DriveSpec):
        allowed, default = keys[f"planter.duckbill.drive.{f.name}"]
        assert float(default) == f.default, f.name
        assert allowed.startswith("a number in ["), allowed
    assert keys["planter.duckbill.drive.jaw_horn"] == ("a number in [2, 50] mm", "7")
    assert keys["planter.design.L1"][1] == "*required*"
