"""The README's Python API example runs as written."""
import os
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


# a whole cheap build, about 23 s CPU: the default tier builds the same config (90 poses,
# no GIFs) from the command line in test_build_twice and the API's default in the session's
# seed package (tests/conftest.py); CI runs this one in the slow tier
@pytest.mark.slow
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


def test_readme_python_example_names_what_exists():
    """The default tier's share of the example above: it compiles, and every name it imports
    is there, with build()'s keywords."""
    import ast
    import importlib
    import inspect
    (block, *_) = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    tree = ast.parse(compile(block, "README.md", "exec", ast.PyCF_ONLY_AST))
    imports = [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert imports
    for node in imports:
        module = importlib.import_module(node.module)
        for alias in node.names:
            assert hasattr(module, alias.name), (node.module, alias.name)
    from export.build import build
    params = inspect.signature(build).parameters
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
             and isinstance(n.func, ast.Name) and n.func.id == "build"]
    assert calls and all(k.arg in params for c in calls for k in c.keywords)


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
