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


def sections(text, names):
    """The ```python blocks of the sections of docs/python.md named (## NAME), in order."""
    blocks = []
    for part in re.split(r"\n## ", text)[1:]:
        title = part.split("\n", 1)[0].strip()
        if title in names:
            blocks += re.findall(r"```python\n(.*?)```", part, re.S)
    return blocks


def test_docs_body_shock_and_structure_examples_run(capsys):
    text = (SOURCE / "docs" / "python.md").read_text()
    names = ("Rigid bodies", "Shock", "Flexible structures", "Structure sweeps and shock")
    blocks = sections(text, names)
    assert len(blocks) == len(names)
    old = os.getcwd()
    os.chdir(SOURCE)
    try:
        namespace = {}
        for code in blocks:
            exec(compile(code, "docs/python.md", "exec"), namespace)
    finally:
        os.chdir(old)
    out = capsys.readouterr().out
    # what the comments say the calls print
    for line in re.findall(r"print\(\w+\)\s+# (wri\.\w+\(.*)", "\n".join(blocks)):
        head = line.split(": ...")[0].rstrip(")")
        assert head in out, head
