"""wri.calibrate(..., system=S) against `wri calibrate --system S`: the FRF calibration gives the same
summary.json, model.json and baseline.json on the shipped example (validation/cases/frf-masing3-*),
its numbers are the summary's to the printed digit, and bad input raises ValueError with the message
the command line prints."""
import json

import numpy as np
import pytest

import wri
from conftest import CASES, run_wri

DATA = CASES / "frf-masing3-transmissibility.csv"
SYSTEM = CASES / "frf-masing3-system.json"


@pytest.fixture(scope="module")
def cli(tmp_path_factory):
    out = tmp_path_factory.mktemp("frf") / "cli"
    p = run_wri("calibrate", "--data", DATA, "--system", SYSTEM, "--out", out)
    return {n: (out / n).read_text() for n in ("summary.json", "model.json", "baseline.json")}, p.stdout


@pytest.fixture(scope="module")
def result():
    return wri.calibrate(str(DATA), system=str(SYSTEM))


def test_frf_calibration_equals_cli(cli, result):
    files, stdout = cli
    r = result
    assert isinstance(r, wri.FrfCalibrationResult)
    assert r.summary_json() == files["summary.json"]
    assert r.model_json() == files["model.json"]
    assert r.baseline_json() == files["baseline.json"]
    s = json.loads(files["summary.json"])
    assert (r.baseline_error, r.final_error, r.noise, r.final_model_in_sample_error) == \
        (s["baseline_error"], s["final_error"], s["noise"], s["final_model_in_sample_error"])
    assert r.fit_levels.tolist() == s["fit_levels"] and r.held_out_levels.tolist() == s["held_out_levels"]
    assert r.seed == s["seed"] and r.kind == "transmissibility"
    e = r.estimates
    for i, j in enumerate(s["eq_6_5_estimates"]):
        assert (e["level"][i], e["resonance_hz"][i], e["peak"][i], e["k_storage_N_per_m"][i], e["loss_factor"][i],
                e["z_m"][i]) == (j["level"], j["resonance_hz"], j["peak"], j["k_storage_N_per_m"], j["loss_factor"],
                                 j["z_m"])
    assert [x.name for x in r.effects] == [x["name"] for x in s["effects"]]
    assert [(x.name, x.reason) for x in r.rejected] == [(x["name"], x["reason"]) for x in s["rejected"]]
    assert all(isinstance(x.kind, wri.RejectionKind) for x in r.rejected)
    h = r.hbm_check
    assert (h["harmonics"], h["rms_relative_difference"], h["unconverged_points"]) == \
        (s["hbm_check"]["harmonics"], s["hbm_check"]["rms_relative_difference"],
         s["hbm_check"]["unconverged_points"])
    assert h["note"] == "" and "note" not in s["hbm_check"]
    # the command line's printed summary, digit for digit
    pct = lambda x: "%.3g %%" % (100 * x)  # noqa: E731 (as apps/cmd_calibrate_frf.cpp prints)
    first = stdout.splitlines()[0]
    assert first == "baseline held-out error {}, final {}; effects:{}".format(
        pct(r.baseline_error), pct(r.final_error), "".join(" " + x.name for x in r.effects) or " none")
    assert "HBM (H = 5) against the iterative solver: {}".format(pct(h["rms_relative_difference"])) in stdout


def test_frf_calibration_finds_the_truth(result):
    r = result
    # clean data of the model family: no effect, held-out levels predicted to the first-harmonic
    # description's accuracy (HBM differs from it by 0.2-0.4 % on such curves, docs/frf_fit.md)
    assert r.effects == []
    assert r.final_error < 0.02 and r.hbm_check["rms_relative_difference"] < 0.01
    assert len(r.hbm_check["level_rms"]) == 4 and np.all(np.isfinite(r.hbm_check["level_rms"]))
    m = r.model
    assert m["mass_kg"] == 2.59 and m["isolators"] == 4
    assert r.system.isolators == 4  # the model file is a system every solver reads


def test_frf_bad_input_raises_the_cli_message(tmp_path):
    bad = tmp_path / "bad.csv"
    lines = DATA.read_text().splitlines()
    lines[3] = lines[3].replace(",0.01,", ",-0.01,")
    bad.write_text("\n".join(lines) + "\n")
    p = run_wri("calibrate", "--data", bad, "--system", SYSTEM, "--out", tmp_path / "out", check=False)
    assert p.returncode != 0
    prefix = "wri calibrate: error: "
    assert p.stderr.startswith(prefix), p.stderr
    message = p.stderr.splitlines()[0][len(prefix):]
    assert message.startswith("{}:4:2: the base amplitude (level) must be > 0".format(bad))
    with pytest.raises(ValueError) as e:
        wri.calibrate(str(bad), system=str(SYSTEM))
    assert str(e.value) == message
    with pytest.raises(ValueError, match=r"^max_effects: applies to material data"):
        wri.calibrate(str(DATA), system=str(SYSTEM), max_effects=2)
    with pytest.raises(ValueError, match="is an isolator"):
        wri.calibrate(str(DATA), system={"model": "bilinear", "k_inf": 5000, "k": 55000, "slip_force": 1})
    with pytest.raises(ValueError, match="^<data>: missing 'kind'"):
        wri.calibrate({"frequency": [1.0]}, system=str(SYSTEM))
    with pytest.raises(TypeError, match="frequency response files' paths or one dict of arrays"):
        wri.calibrate([str(DATA), 3], system=str(SYSTEM))


def _levels_of(path):
    """The shipped example as per-level arrays in SI (level in m)."""
    rows = np.loadtxt(path, delimiter=",", skiprows=1)
    levels = np.unique(rows[:, 1])
    return ([lv * 1e-3 for lv in levels], [rows[rows[:, 1] == lv, 0] for lv in levels],
            [rows[rows[:, 1] == lv, 2] for lv in levels])


@pytest.fixture(scope="module")
def si_file(tmp_path_factory):
    levels, freq, mag = _levels_of(DATA)
    path = tmp_path_factory.mktemp("frf_si") / "si.csv"
    with open(path, "w") as out:
        out.write("frequency_hz,level,transmissibility\n")
        for lv, f, m in zip(levels, freq, mag):
            for x, y in zip(f, m):
                out.write("{!r},{!r},{!r}\n".format(float(x), float(lv), float(y)))
    return path, levels, freq, mag


def test_frf_arrays_equal_the_file(si_file):
    path, levels, freq, mag = si_file
    from_file = wri.calibrate(str(path), system=str(SYSTEM))
    from_arrays = wri.calibrate({"kind": "transmissibility", "level": levels, "frequency": freq, "magnitude": mag,
                                 "phase_deg": [np.zeros_like(m) for m in mag]}, system=str(SYSTEM))
    assert from_arrays.summary_json() == from_file.summary_json()
    assert from_arrays.model_json() == from_file.model_json()
    assert from_arrays.baseline_json() == from_file.baseline_json()
    assert from_arrays.sources == ["<data>"]
    r = from_arrays
    assert r.fold_scheme == "leave-one-level-out" and len(r.folds) == len(levels)
    assert [f["held_out"].tolist() for f in r.folds] == [[lv] for lv in r.estimates["level"].tolist()]
    assert sum(f["extrapolated"] for f in r.folds) == 1 and r.folds[-1]["extrapolated"]
    s = json.loads(r.summary_json())
    assert s["fold_scheme"] == "leave-one-level-out" and s["explained"] == r.explained
    assert s["decision_final_error"] == r.decision_final_error
    assert "resonance band" in s["error_band"]


def test_frf_complex_response_and_errors(si_file):
    path, levels, freq, mag = si_file
    # a complex response per level: its magnitude is fitted. Phases of 0, -90 and -180 degrees keep
    # |response| exactly the magnitude, so the result is the file's to the last digit (the fit, a
    # local optimisation over 11 parameters, is not smooth in the last bits of the data).
    phase = [np.where(np.arange(m.size) < m.size // 3, 1.0, np.where(np.arange(m.size) < 2 * m.size // 3, -1j, -1.0))
             for m in mag]
    response = [m * p for m, p in zip(mag, phase)]
    r = wri.calibrate({"kind": "transmissibility", "level": levels, "frequency": freq, "response": response},
                      system=str(SYSTEM))
    ref = wri.calibrate(str(path), system=str(SYSTEM))
    assert r.summary_json() == ref.summary_json()
    bad = [f.copy() for f in freq]
    bad[0][3] = bad[0][1]
    with pytest.raises(ValueError, match=r"^frf\[level 0\]:4: frequencies must increase strictly"):
        wri.calibrate({"kind": "transmissibility", "level": levels, "frequency": bad, "magnitude": mag,
                       "name": "frf"}, system=str(SYSTEM))
    with pytest.raises(ValueError, match=r"^<data>: kind must be 'transmissibility' or 'accelerance'"):
        wri.calibrate({"kind": "mobility", "level": levels, "frequency": freq, "magnitude": mag}, system=str(SYSTEM))
    with pytest.raises(ValueError, match="either 'response'"):
        wri.calibrate({"kind": "accelerance", "level": levels, "frequency": freq}, system=str(SYSTEM))
    with pytest.raises(ValueError, match="unknown key 'force'"):
        wri.calibrate({"kind": "accelerance", "level": levels, "frequency": freq, "magnitude": mag, "force": 1},
                      system=str(SYSTEM))
