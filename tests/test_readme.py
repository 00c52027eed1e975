"""The README's Python API example runs as written."""
import os
import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_python_example_runs(tmp_path, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README has no python example"
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        namespace = {}
        exec(compile(blocks[0], "README.md", "exec"), namespace)
    finally:
        os.chdir(cwd)
    result = namespace["result"]
    # the seed case is not clean on its planting rows alone (README: what the built-in case shows)
    assert not result.clean and (tmp_path / "pipeline-out" / "manifest.json").exists()
    printed = capsys.readouterr().out.splitlines()
    assert printed[0] == f"False {len(result.files)}"
    assert printed[1].startswith("parts/") and ".dxf" in printed[1]


def test_readme_gives_the_two_setup_commands():
    text = README.read_text()
    assert 'pip install -e ".[test,sweep]" && geargen build' in text
    assert "python -m pytest -q" in text


def test_readme_is_a_five_minute_read_that_points_to_every_docs_page():
    """At most 250 lines (issue 26; it was 1193 with the reference in it); every page of
    docs/ is linked from it, and every relative link of the README and the docs pages
    reaches a file of the repository."""
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    docs = README.parent / "docs"
    pages = sorted(p.name for p in docs.glob("*.md"))
    assert len(pages) >= 8
    linked = set(re.findall(r"\]\(docs/([\w.-]+\.md)\)", text))
    assert linked == set(pages), set(pages) ^ linked
    for page in [README, *sorted(docs.glob("*.md"))]:
        for target in re.findall(r"\]\(([^)#:\s]+)(?:#[^)]*)?\)", page.read_text(encoding="utf-8")):
            assert (page.parent / target).exists(), (page.name, target)
