"""Bad input raises ValueError with the message `wri` prints (after "wri COMMAND: error: ")."""
import json
import re

import pytest

import wri
from conftest import CASES, run_wri


def cli_message(*args):
    p = run_wri(*args, check=False)
    assert p.returncode != 0
    m = re.match(r"wri \w+: error: (.*)", p.stderr.splitlines()[0])
    assert m, p.stderr
    return m.group(1)


def test_json_syntax_error_names_file_line_column(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"mass_kg": 2,\n "isolators": 4\n "isolator": {}}\n')
    want = cli_message("sweep", bad, "--base-amplitude", "1e-4", "--freq", "5:100:10")
    assert want.startswith(str(bad) + ":3:")
    with pytest.raises(ValueError) as e:
        wri.load(bad)
    assert str(e.value) == want


def test_bad_value_names_the_json_path(tmp_path):
    d = json.loads((CASES / "typeB-masing23.json").read_text())
    d["mass_kg"] = -2.0
    f = tmp_path / "neg.json"
    f.write_text(json.dumps(d))
    want = cli_message("sweep", f, "--base-amplitude", "1e-4", "--freq", "5:100:10")
    with pytest.raises(ValueError) as e:
        wri.load(f)
    assert str(e.value) == want
    # from a dict: the same message, naming where the dict came from instead of the file
    with pytest.raises(ValueError) as e:
        wri.system(d, name="design 7")
    assert str(e.value) == want.replace(str(f), "design 7")


def test_missing_file():
    want = cli_message("describe", "/nonexistent/x.json")
    with pytest.raises(ValueError) as e:
        wri.load("/nonexistent/x.json")
    assert str(e.value) == want


def test_bad_setting_names_the_setting():
    s = wri.load(CASES / "thesis-bilinear.json")
    want = cli_message("sweep", CASES / "thesis-bilinear.json", "--solver", "hbm", "--harmonics", "200",
                       "--base-amplitude", "1e-4", "--freq", "5:100:10")
    assert want.startswith("--harmonics: ")
    with pytest.raises(ValueError) as e:
        wri.sweep(s, [1e-4], wri.grid(5, 100, 10), solver="hbm", harmonics=200)
    assert str(e.value) == want[2:]  # "harmonics: ..." (the keyword argument, not the option)


def test_ruzicka_refuses_a_non_bilinear_system():
    want = cli_message("sweep", CASES / "typeB-masing23.json", "--solver", "ruzicka", "--base-amplitude", "1e-4",
                       "--freq", "5:100:10")
    with pytest.raises(ValueError) as e:
        wri.sweep(CASES / "typeB-masing23.json", [1e-4], wri.grid(5, 100, 10), solver="ruzicka")
    assert str(e.value) == want


def test_table_definition_mismatch():
    want = cli_message("describe", CASES / "typeB-table.json", "--definition", "first-harmonic")
    with pytest.raises(ValueError) as e:
        wri.describe(CASES / "typeB-table.json", [1e-4], definition="first-harmonic")
    assert str(e.value).split(";")[0] == want.split(";")[0]


@pytest.mark.parametrize("kw, word", [
    (dict(solver="newton"), "solver"), (dict(kind="velocity"), "kind"), (dict(threads=0), "threads"),
    (dict(freq=[10, 5]), "freq"), (dict(levels=[-1]), "levels"), (dict(harmonics=5), "harmonics"),
    (dict(method="euler"), "method"), (dict(nodes_per_decade=0), "options"),
])
def test_bad_arguments_raise_value_error(kw, word):
    args = dict(levels=[1e-4], freq=[5.0, 10.0])
    args.update(kw)
    s = wri.load(CASES / "typeB-masing23.json")
    with pytest.raises(ValueError, match="^" + word + ": "):
        wri.sweep(s, **args)


def test_isolator_file_is_not_a_system():
    iso = wri.system({"model": "masing", "k_inf": 5000, "elements": [{"k": 55000, "slip_force": 0.75}]},
                     name="iso")
    assert iso.is_isolator
    with pytest.raises(ValueError, match="^iso: is an isolator"):
        wri.sweep(iso, [1e-4], [5.0, 10.0])


def test_json_text_syntax_error_names_line_and_column(tmp_path):
    text = '{"mass_kg": 2,\n "isolators": 4\n "isolator": {}}\n'
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    want = cli_message("sweep", bad, "--base-amplitude", "1e-4", "--freq", "5:100:10")
    with pytest.raises(ValueError) as e:
        wri.system(text, name="design 7")
    assert str(e.value) == want.replace(str(bad), "design 7")
    assert str(e.value).startswith("design 7:3:")
