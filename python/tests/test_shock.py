"""wri.shock equals `wri shock`: every sample of time.csv and srs.csv to the printed digit (9
significant), summary.json byte for byte, on a rigid body (the canister, an inclined pulse) and on
a single-axis system, with classical and measured pulses; bad input raises ValueError with the
command line's message."""
import csv
import io
import json

import numpy as np
import pytest

import wri
from conftest import CASES, run_wri

CANISTER = CASES / "canister.json"
SINGLE = CASES / "typeB-masing23.json"


def g9(v):
    return "{:.9g}".format(v)


def column_name(label, unit):
    return "{}_{}".format(label, unit)


def check_equal_cli(r, out):
    assert r.ok and r.status == wri.TransientStatus.OK
    rows = list(csv.reader(io.StringIO((out / "time.csv").read_text())))
    header, rows = rows[0], rows[1:]
    assert header == ["time_s", "base_accel_m_per_s2"] + [column_name(o, r.units[o]) for o in r.outputs]
    assert len(rows) == len(r.time_s)
    columns = [r.time_s, r.base_accel_m_per_s2] + [r.values[o] for o in r.outputs]
    for i, row in enumerate(rows):
        assert row == [g9(c[i]) for c in columns], i
    rows = list(csv.reader(io.StringIO((out / "srs.csv").read_text())))
    header, rows = rows[0], rows[1:]
    names = list(r.srs)
    assert names[0] == "input" and header[1] == "input_m_per_s2"
    assert header[2:] == [column_name(n, "m_per_s2") for n in names[1:]]
    for i, row in enumerate(rows):
        assert row == [g9(r.srs_frequency_hz[i])] + [g9(r.srs[n][i]) for n in names], i
    assert r.summary_json() == (out / "summary.json").read_text()
    s = json.loads((out / "summary.json").read_text())
    assert s == r.summary
    for label, (mx, mn) in r.largest_deflections.items():
        assert s["largest_deflections"][label] == {"max_m": mx, "min_m": mn}
    for label, peak in r.peak.items():
        if label in s["peak_accelerations"]:
            assert peak in s["peak_accelerations"][label].values()


def test_shock_on_a_body_equals_the_cli(tmp_path):
    out = tmp_path / "shock"
    run_wri("shock", CANISTER, "--pulse", "half-sine:15g:11ms", "--base-direction", "0,1,1", "--out", out,
            "--duration", "0.1", "--srs-max", "500")
    r = wri.shock(str(CANISTER), "half-sine:15g:11ms", base_direction=(0, 1, 1), duration=0.1, srs_max=500)
    check_equal_cli(r, out)
    assert r.pulse.shape == "half-sine" and r.pulse.peak_m_per_s2 == 15 * wri.STANDARD_GRAVITY
    assert len(r.largest_deflections) == 30 and abs(r.base_direction[1] - 2 ** -0.5) < 1e-15
    # the base acceleration recorded is the pulse along the direction
    assert np.allclose(r.base_accel_m_per_s2, r.pulse.acceleration(r.time_s), rtol=0, atol=1e-9)


def test_shock_of_chosen_outputs_and_a_measured_pulse_equal_the_cli(tmp_path):
    t = np.linspace(0, 0.02, 41)
    a = 80.0 * np.sin(np.pi * t / 0.02) ** 3
    record = tmp_path / "pulse.csv"
    record.write_text("time_s,accel_m_per_s2\n" + "".join("{!r},{!r}\n".format(x, y) for x, y in zip(t, a)))
    out = tmp_path / "shock"
    run_wri("shock", CANISTER, "--pulse", record, "--outputs", "cg.z,cg.rx,mount:B1.tc", "--out", out,
            "--duration", "0.08", "--srs-min", "5", "--srs-max", "400", "--srs-per-octave", "6",
            "--srs-damping", "0.02")
    args = dict(outputs=["cg.z", "cg.rx", "mount:B1.tc"], duration=0.08, srs_min=5, srs_max=400, srs_per_octave=6,
                srs_damping=0.02)
    r = wri.shock(str(CANISTER), str(record), **args)
    check_equal_cli(r, out)
    assert list(r.srs) == ["input", "cg.z"] and r.units["cg.rx"] == "rad_per_s2" and r.units["mount:B1.tc"] == "m"
    # the same record from arrays: the same transient
    p = wri.pulse(time_s=t, accel_m_per_s2=a)
    assert p.shape == "measured"
    q = wri.shock(str(CANISTER), p, **args)
    assert np.array_equal(q.values["cg.z"], r.values["cg.z"])


def test_shock_on_a_single_axis_system_equals_the_cli(tmp_path):
    out = tmp_path / "shock"
    run_wri("shock", SINGLE, "--pulse", "haversine:20g:6ms", "--out", out, "--duration", "0.15")
    r = wri.shock(str(SINGLE), wri.pulse("haversine", peak_m_per_s2=20 * 9.80665, duration_s=0.006), duration=0.15)
    check_equal_cli(r, out)
    assert r.outputs == ["cg.z", "mount:isolators.tc"]


def test_shock_releases_the_gil():
    from conftest import ran_during
    b = wri.body(CANISTER)
    assert len(ran_during(lambda: wri.shock(b, "half-sine:15g:11ms", duration=2.0))) > 0


@pytest.mark.parametrize("call, message", [
    (lambda: wri.shock(CANISTER, "half-moon:15g:11ms"), "pulse: "),
    (lambda: wri.pulse("half-sine", peak_m_per_s2=-1, duration_s=0.01), "pulse: pulse peak must be finite and > 0"),
    (lambda: wri.pulse("square", peak_m_per_s2=10, duration_s=0.01), "pulse: shape 'square'"),
    (lambda: wri.pulse(time_s=[0, 0.01], accel_m_per_s2=[1.0]), "pulse: 2 times but 1 accelerations"),
    (lambda: wri.shock(CANISTER, "half-sine:15g:11ms", outputs=["cg.q"]), "canister.json: "),
    (lambda: wri.shock(CANISTER, "half-sine:15g:11ms", base_direction=(0, 0, 0)), "base_direction"),
    (lambda: wri.shock(CANISTER, "half-sine:15g:11ms", srs_damping=1.0), "srs_damping 1: must be in [0, 1)"),
    (lambda: wri.shock(CANISTER, "half-sine:15g:11ms", srs_min=100, srs_max=50), "srs_min/srs_max/srs_per_octave"),
    (lambda: wri.shock(CANISTER, "half-sine:15g:11ms", sample_interval=1e-3), "fewer than 10 samples per period"),
    (lambda: wri.shock(SINGLE, "half-sine:15g:11ms", base_direction=(1, 0, 0)), "moves along z only"),
    (lambda: wri.shock(SINGLE, "half-sine:15g:11ms", outputs=["cg.z"]), "is a single-axis system"),
    (lambda: wri.shock(CANISTER, "half-sine:15g:11ms", rtol=1.0), "rtol: must be in"),
])
def test_bad_shock_input_raises_value_error(call, message):
    with pytest.raises(ValueError) as e:
        call()
    assert message in str(e.value), str(e.value)
