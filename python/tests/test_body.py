"""A rigid body on many isolators from Python equals the command line on it: wri.sweep_body is
`wri sweep BODY.json` (the CSV byte for byte, every array to the CSV's last printed digit, the
--summary text), from the file or from a dict; wri.random_body is `wri random BODY.json`
(summary.json and psd.csv byte for byte, the numbers equal to what summary.json prints)."""
import csv
import io
import json
import math

import numpy as np
import pytest

import wri
from conftest import CASES, run_wri

CANISTER = CASES / "canister.json"
LEVELS = [2.0, 6.0]  # base acceleration [m/s^2]
FREQ = "12:40:9:log"
F = wri.grid(12, 40, 9, log=True)


def cell(v):
    """A number as the sweep CSV prints it (empty when not finite)."""
    return "" if not math.isfinite(v) else "{:.10g}".format(0.0 if v == 0 else v)


def cli_rows(text):
    return list(csv.DictReader(io.StringIO(text)))


def check_arrays_equal_csv(r, text):
    rows = cli_rows(text)
    assert len(rows) == len(r)
    for i, row in enumerate(rows):
        assert row["output"] == r.output[i]
        assert row["status"] == r.status[i]
        assert int(row["branch"]) == r.branch[i]
        assert row["converged"] == ("true" if r.converged[i] else "false")
        assert int(row["iterations"]) == r.iterations[i] and row["stable"] == ("true" if r.stable[i] else "false")
        for col, arr in (("frequency_hz", r.frequency), ("z_amplitude_m", r.z),
                         ("transmissibility", r.transmissibility), ("phase_deg", r.phase),
                         ("storage_N_per_m", r.storage), ("loss_factor", r.loss_factor), ("level", r.level)):
            assert row[col] == cell(float(arr[i])), (i, col)
        if "peak_accel_m_per_s2" in row:
            assert row["peak_accel_m_per_s2"] == cell(float(r.peak_accel_m_per_s2[i])), i


def test_sweep_body_equals_the_cli_csv_and_summary(tmp_path):
    out = tmp_path / "body.csv"
    p = run_wri("sweep", CANISTER, "--base-accel", ",".join(map(str, LEVELS)), "--freq", FREQ, "--out", out,
                "--summary", "--quiet")
    text = out.read_text()
    r = wri.sweep_body(CANISTER, LEVELS, F, kind="base_acceleration", csv=True)
    assert isinstance(r, wri.BodySweepResult)
    assert r.csv == text
    check_arrays_equal_csv(r, text)
    assert r.summary == p.stdout
    labels = wri.body(CANISTER).outputs
    assert sorted(set(r.output)) == sorted(labels)
    assert r.of("cg.z").sum() >= len(F) * len(LEVELS)


def test_sweep_body_from_a_dict_equals_the_file():
    spec = json.loads(CANISTER.read_text())
    b = wri.body(spec, name="canister dict", base_dir=CASES)
    assert b.source == "canister dict" and len(b.mounts) == 10
    a = wri.sweep_body(CANISTER, [4.0], F[::2], kind="base_acceleration", outputs=["cg.z", "mount:B1.tc"], csv=True)
    d = wri.sweep_body(b, [4.0], F[::2], kind="base_acceleration", outputs=["cg.z", "mount:B1.tc"], csv=True)
    assert a.csv == d.csv and set(a.output) == {"cg.z", "mount:B1.tc"}


def test_sweep_body_direction_and_outputs_equal_the_cli():
    p = run_wri("sweep", CANISTER, "--base-amplitude", "0.1e-3", "--freq", "15:35:5", "--base-direction", "1,0,1",
                "--output", "cg.x", "--output", "cg.ry", "--output", "mount:C1.shear", "--quiet")
    r = wri.sweep_body(CANISTER, [0.1e-3], wri.grid(15, 35, 5), base_direction=[1, 0, 1],
                       outputs=["cg.x", "cg.ry", "mount:C1.shear"], csv=True)
    assert r.csv == p.stdout
    check_arrays_equal_csv(r, p.stdout)


def test_sweep_body_hbm_equals_the_cli():
    p = run_wri("sweep", CANISTER, "--solver", "hbm", "--harmonics", "3", "--base-accel", "3", "--freq",
                "14:30:5", "--output", "cg.z", "--output", "mount:B1.tc", "--quiet")
    r = wri.sweep_body(CANISTER, [3.0], wri.grid(14, 30, 5), kind="base_acceleration", solver="hbm", harmonics=3,
                       outputs=["cg.z", "mount:B1.tc"], csv=True)
    assert r.csv == p.stdout
    check_arrays_equal_csv(r, p.stdout)
    assert set(r.harmonics.tolist()) <= {0, 3}


def test_sweep_body_reports_progress_and_releases_the_gil():
    from conftest import ran_during
    calls = []
    wri.sweep_body(CANISTER, [4.0], F, kind="base_acceleration", progress=lambda d, t: calls.append((d, t)),
                   progress_interval=0.0)
    assert calls and calls[-1][0] == calls[-1][1]
    b = wri.body(CANISTER)
    fine = wri.grid(10, 60, 200, log=True)
    assert len(ran_during(lambda: wri.sweep_body(b, LEVELS, fine, kind="base_acceleration"))) > 0


def test_random_body_equals_the_cli(tmp_path):
    out = tmp_path / "rnd"
    run_wri("random", CANISTER, "--psd", "10:0.002,100:0.002", "--base-direction", "0,1,1", "--out", out)
    r = wri.random_body(CANISTER, "10:0.002,100:0.002", base_direction=(0, 1, 1))
    assert r.ok and r.status in (wri.LinearisationStatus.CONVERGED, wri.LinearisationStatus.MULTIPLE_SOLUTIONS)
    assert r.summary_json(str(CANISTER)) == (out / "summary.json").read_text()
    assert r.psd_csv() == (out / "psd.csv").read_text()
    # the numbers behind the text: what summary.json prints is what the result holds
    s = json.loads((out / "summary.json").read_text())
    sol = r.solution
    assert s["input_grms"] == r.input_grms and s["response_grms"] == sol["response_grms"]
    assert s["modes_hz"] == sol["modes_hz"].tolist() and s["iterations"] == sol["iterations"]
    assert len(s["solutions"]) == len(r.solutions)
    assert [a["axis"] for a in s["mount_axes"]] == [a["label"] for a in sol["axes"]]
    for printed, a in zip(s["mount_axes"], sol["axes"]):
        assert printed["rms_deflection_m"] == a["rms_deflection_m"]
        assert printed["three_sigma_deflection_m"] == a["three_sigma_deflection_m"]
        assert printed["k_eq_N_per_m"] == a["k_eq_N_per_m"] and printed["loss_eq_N_per_m"] == a["loss_eq_N_per_m"]
        assert printed["outside_probability"] == a["outside_validity_probability"]
    for printed in s["outputs"]:
        o = sol["outputs"][printed["output"]]
        if "rms_acceleration_m_per_s2" in printed:
            assert printed["rms_acceleration_m_per_s2"] == o["rms_acceleration"]
        if "rms_relative_m" in printed:
            assert printed["rms_relative_m"] == o["rms_relative"]
    rows = cli_rows((out / "psd.csv").read_text())
    assert len(rows) == len(r.frequency_hz)
    assert set(r.output_psd) == set(r.outputs) == set(wri.body(CANISTER).outputs)
    assert r.solution["modes_hz"].shape == (6,)


def test_random_body_with_outputs_from_a_dict():
    spec = json.loads(CANISTER.read_text())
    r = wri.random_body(wri.body(spec, base_dir=CASES), wri.psd("10:0.002,100:0.002"), outputs=["cg.z", "mount:B2.tc"])
    f = wri.random_body(CANISTER, "10:0.002,100:0.002", outputs=["cg.z", "mount:B2.tc"])
    assert r.outputs == ["cg.z", "mount:B2.tc"] and r.psd_csv() == f.psd_csv()
    assert r.output_psd_units == {"cg.z": "g2_per_Hz", "mount:B2.tc": "m2_per_Hz"}
    assert np.array_equal(r.output_psd["cg.z"], f.output_psd["cg.z"])


def test_modes_of_a_body_object_equal_the_file():
    a = wri.modes(CANISTER)
    b = wri.modes(wri.body(CANISTER))
    assert np.array_equal(a.frequency, b.frequency) and np.array_equal(a.shapes, b.shapes)


@pytest.mark.parametrize("call, message", [
    (lambda: wri.sweep_body(CANISTER, [1.0], F, outputs=["cg.q"]), "outputs: "),
    (lambda: wri.sweep_body(CANISTER, [1.0], F, base_direction=(0, 0, 0)), "base_direction: a direction of zero"),
    (lambda: wri.sweep_body(CANISTER, [1.0], F, base_direction=(0, 1)), "base_direction: 2 numbers given"),
    (lambda: wri.sweep_body(CANISTER, [1.0], F, harmonics=5), "harmonics: applies to solver='hbm'"),
    (lambda: wri.sweep_body(CANISTER, [1.0], F, solver="all"), "solver: 'all' on a rigid body"),
    (lambda: wri.sweep_body(CANISTER, [-1.0], F), "levels: every level must be"),
    (lambda: wri.sweep_body(CANISTER, [1.0], F[::-1]), "freq: frequencies must be ascending"),
    (lambda: wri.sweep(CANISTER, [1.0], F), "is a rigid body on mounts; use wri.sweep_body"),
    (lambda: wri.random(CANISTER, "10:0.01,100:0.01"), "is a rigid body on mounts"),
    (lambda: wri.random_body(CANISTER, "10:0.01,100:0.01", outputs=["point:nowhere.x"]), "outputs: "),
])
def test_bad_body_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=None) as e:
        call()
    assert message in str(e.value), str(e.value)


def test_a_body_dict_with_non_unit_axes_raises_the_readers_message():
    spec = json.loads(CANISTER.read_text())
    spec["mounts"][0]["axes"]["tc"] = [0.0, -0.5, 0.5]
    with pytest.raises(ValueError) as e:
        wri.body(spec, name="bad body", base_dir=CASES)
    assert str(e.value).startswith("bad body: at mounts[0].axes")
    bad = CASES.parent.parent / "does-not-exist.json"
    with pytest.raises(ValueError):
        wri.body(bad)


def test_a_bad_body_file_raises_the_message_of_wri_sweep(tmp_path):
    spec = json.loads(CANISTER.read_text())
    for mount in spec["mounts"]:
        for axis in ("tc", "shear", "roll"):
            mount[axis] = {"file": str(CASES / mount[axis]["file"])}
    spec["mounts"][3]["axes"]["shear"] = [0.0, 1.0, 0.0]  # not perpendicular to tc
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(spec))
    p = run_wri("sweep", bad, "--base-accel", "1", "--freq", FREQ, check=False)
    assert p.returncode != 0
    with pytest.raises(ValueError) as e:
        wri.sweep_body(bad, [1.0], F)
    assert str(e.value) in p.stderr and str(e.value).startswith(str(bad))
    with pytest.raises(ValueError) as e:
        wri.shock(bad, "half-sine:10g:11ms")
    assert str(e.value) in p.stderr


def test_body_solver_satisfies_the_defining_equation_and_equals_the_sweep():
    solver = wri.BodySolver(CANISTER)
    f = 23.0
    p = solver.solve(f, 4.0, "base_acceleration", outputs=["cg.z", "mount:B1.tc", "cg.rx"])
    ok = [s for s in p["solutions"] if s["converged"]]
    assert ok and all(s["status"] == wri.SolutionStatus.CONVERGED for s in ok)
    for s in ok:
        assert s["equation_residual"] <= 1e-9  # D(a) Z = w^2 M Y_b, k*(a) evaluated afresh at |B_e Z|
        assert s["relative"].shape == (6,) and s["axis_amplitude_m"].shape == (30,)
    # the continuation of sweep_body finds the same steady state at this frequency
    r = wri.sweep_body(CANISTER, [4.0], [f], kind="base_acceleration", outputs=["cg.z", "mount:B1.tc"])
    for label in ("cg.z", "mount:B1.tc"):
        z = [r.z[i] for i in np.flatnonzero(r.of(label) & r.converged)]
        assert any(abs(abs(s["outputs"][label]) - z[0]) <= 1e-8 * z[0] for s in ok), label
    # relative and absolute differ by the base motion Y d = -A / w^2 along z
    w2 = (2 * np.pi * f) ** 2
    s = ok[0]
    assert abs(s["absolute"][2] - s["relative"][2] - (-4.0 / w2)) <= 1e-12 * abs(s["absolute"][2])


def test_body_solver_is_shared_by_threads():
    import concurrent.futures as cf
    solver = wri.BodySolver(wri.body(CANISTER))
    freqs = [15.0, 20.0, 25.0, 30.0] * 2
    serial = [solver.solve(x, 3.0, "base_acceleration", outputs=["cg.z"]) for x in freqs]
    with cf.ThreadPoolExecutor(max_workers=4) as ex:
        parallel = list(ex.map(lambda x: solver.solve(x, 3.0, "base_acceleration", outputs=["cg.z"]), freqs))
    for a, b in zip(serial, parallel):
        assert [s["outputs"]["cg.z"] for s in a["solutions"]] == [s["outputs"]["cg.z"] for s in b["solutions"]]
    with pytest.raises(ValueError, match="outputs: "):
        solver.solve(20.0, 1.0, outputs=["mount:Z9.tc"])
    with pytest.raises(ValueError, match="frequency: must be a finite number > 0"):
        solver.solve(0.0, 1.0)
