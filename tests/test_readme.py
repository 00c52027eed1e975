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
