"""python -m labkit accuracy: error statistics and the tolerance verdict of recorded sessions."""

from __future__ import annotations

import io
import json
import subprocess
import sys

import numpy as np
import pytest

from labkit import __main__ as cli
from labkit import accuracy as acc
from labkit import datasets
from labkit import io as lkio

DATA = datasets.DATA_DIR


def run(*argv):
    out, err = io.StringIO(), io.StringIO()
    code = cli.main(list(argv), stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


def _physical(name):
    """The grid's physical error computed here from the loaded session (oracle for the CLI)."""
    rec = lkio.load_session(name)
    f, g = rec.fiducials(), rec.grid()
    reg = acc.register_points(f.p_meas, f.p_cmd)
    return acc.error_stats(g.p_cmd.reshape(-1, 3), reg.apply(g.p_meas.reshape(-1, 3)))


def test_text_output_and_verdicts():
    code, out, err = run("accuracy", str(DATA / "accuracy_grid_movej.csv"))
    assert code == 0 and err == ""
    st = _physical("accuracy_grid_movej")
    assert f"max {st.max * 1e3:7.3f} mm" in out and "registered on 6 fiducials" in out
    assert out.rstrip().splitlines()[-1] == (
        f"verdict: FAIL -- largest physical error {st.max * 1e3:.3f} mm > 0.5 mm"
    )
    assert "calibrated model" in out and "explains" in out
    code, out, _ = run("accuracy", str(DATA / "accuracy_grid_movel.csv"))
    assert code == 0 and out.rstrip().splitlines()[-1].startswith("verdict: PASS")


def test_json_output_and_tolerance_option():
    code, out, _ = run("accuracy", str(DATA / "accuracy_repeat.csv"), "--json", "--tol-mm", "0.05")
    assert code == 0
    d = json.loads(out)
    assert d["kind"] == "session" and d["tol_mm"] == 0.05 and d["simulated"] is True
    assert d["repeat"]["physical"]["tol"] == pytest.approx(5e-5)
    assert d["passed"] is False  # the largest visit error exceeds 0.05 mm
    rec = lkio.load_session("accuracy_repeat")
    f, r = rec.fiducials(), rec.repeats()
    reg = acc.register_points(f.p_meas, f.p_cmd)
    pa = acc.pose_accuracy(r.p_cmd, reg.apply(r.p_meas))
    np.testing.assert_allclose(d["iso9283"]["RP"], pa.rp, rtol=1e-12)
    np.testing.assert_allclose(d["iso9283"]["AP"], pa.ap, rtol=1e-12)
    assert 0.99 < d["kinematics"]["explained"] <= 1.0
    assert d["units"]["RP"] == "m"


def test_pendant_export_with_and_without_calibration():
    path = lkio.real_data_path("ur5e_weijieyong", "joint-eef-data.csv")  # shipped real data
    conf = lkio.real_data_path("ur5e_weijieyong", "calibration.conf")
    code, out, _ = run("accuracy", str(path), "--calibration", str(conf), "--json")
    d = json.loads(out)
    assert code == 0 and d["kind"] == "pendant_export"
    assert d["nominal"]["max"] > 1e-3 and not d["nominal"]["passed"]  # PROVENANCE.md: 0.6-1.7 mm
    assert d["calibrated"]["max"] < 0.1e-3 and d["passed"] is True
    assert d["max_angle_deg"]["calibrated"] < 0.05 and d["explained"] > 0.99
    code, out, _ = run("accuracy", str(path))
    assert code == 0 and "nominal model" in out and "pass --calibration" in out


def test_bad_input_is_one_line_with_exit_code_1(tmp_path):
    code, out, err = run("accuracy", str(DATA / "tcp_good.csv"))
    assert code == 1 and out == "" and "calibrate tcp" in err and err.count("\n") == 1
    code, _, err = run("accuracy", str(tmp_path / "missing.csv"))
    assert code == 1 and "file not found" in err
    bad = tmp_path / "x.csv"
    bad.write_text("a,b\n1,2\n")
    code, _, err = run("accuracy", str(bad))
    assert code == 1 and err.startswith("labkit: error:") and "unexpected column" in err
    code, _, _ = run("accuracy")
    assert code == 2


def test_runs_as_a_module():
    p = subprocess.run(
        [sys.executable, "-m", "labkit", "accuracy", str(DATA / "accuracy_grid_movel.csv")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0 and "verdict: PASS" in p.stdout
