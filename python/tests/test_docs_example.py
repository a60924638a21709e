"""The example of docs/python.md runs as printed (from the top of the source tree)."""
import os
import re

from conftest import SOURCE


def test_docs_python_example_runs(capsys):
    text = (SOURCE / "docs" / "python.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    old = os.getcwd()
    os.chdir(SOURCE)
    try:
        exec(compile(code, "docs/python.md", "exec"), {})
    finally:
        os.chdir(old)
    out = capsys.readouterr().out
    assert "design 7: at mass_kg: must be > 0, got -2" in out
    assert "400 of 400 points converged" in out
