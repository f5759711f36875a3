"""Readers of accelerograms (fsi.motion.records): AT2, V2, CSV and the El Centro file."""

from __future__ import annotations

import numpy as np
import pytest

from fsi.motion import records
from fsi.motion.records import G0, RecordError, read

VALUES = np.array([0.001, -0.0025, 0.004, 0.0125, -0.03, 0.0211, 0.0, -0.0044, 0.002, 0.0007])


def _at2(path, header4, values=VALUES, units="G"):
    lines = [
        "PEER NGA STRONG MOTION DATABASE RECORD",
        "Test event, 1/1/2000, Station, 090",
        f"ACCELERATION TIME SERIES IN UNITS OF {units}",
        header4,
    ]
    rows = [values[i : i + 5] for i in range(0, values.size, 5)]
    lines += ["".join(f"{v:15.7E}" for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


# the header styles of NGA-West2 ("NPTS=  16396, DT= 0.005 SEC", with or without the comma and
# spaces) and of the older NGA flat files ("4096   0.0100   NPTS, DT")
@pytest.mark.parametrize(
    "header",
    ["NPTS=   10, DT=   .0050 SEC", "NPTS=10, DT=0.0050 SEC", "NPTS=     10  DT=  0.0050 SEC,",
     "   10    0.00500    NPTS, DT"],
)  # fmt: skip
def test_at2_both_header_styles(tmp_path, header):
    rec = read(_at2(tmp_path / "a.AT2", header))
    assert rec.dt == pytest.approx(0.005)
    np.testing.assert_allclose(rec.acc, VALUES * G0, rtol=1e-6)


def test_at2_errors_name_what_is_wrong(tmp_path):
    with pytest.raises(RecordError, match="states 12 samples, the file has 10"):
        read(_at2(tmp_path / "a.at2", "NPTS=   12, DT=   .0050 SEC"))
    with pytest.raises(RecordError, match="line 4 must give the count"):
        read(_at2(tmp_path / "b.at2", "no count here"))
    with pytest.raises(RecordError, match="states its units as 'g', the scene 'cm/s2'"):
        read(_at2(tmp_path / "c.at2", "NPTS=   10, DT=   .0050 SEC"), units="cm/s2")


def test_v2_fixed_width_fields_that_touch(tmp_path):
    # CSMIP Volume 2: values cut by the width the block's format states (8f10.5); a value of
    # ten characters touches its neighbour
    vals = np.array([-0.00067, 12.5, -388.16556, 0.5, -999.12345, 3.0, 0.0, -0.25, 1.0])
    lines = ["Corrected accelerogram   test", "header line"] * 3
    lines.append(" 9 points of accel data equally spaced at 0.010 sec, in cm/sec2. (8f10.5)")
    body = "".join(f"{v:10.5f}" for v in vals)
    lines += [body[:80], body[80:]]
    lines.append(" 9 points of veloc data equally spaced at 0.010 sec, in cm/sec. (8f10.5)")
    lines.append("   1.00000" * 8)
    path = tmp_path / "rec.V2"
    path.write_text("\n".join(lines) + "\n")
    rec = read(path)
    assert rec.dt == pytest.approx(0.01)
    np.testing.assert_allclose(rec.acc, vals * 0.01, rtol=1e-12)


def test_cosmos_step_from_real_header_entry_34(tmp_path):
    # COSMOS V1.20: the block line gives only a rounded duration; the step is real-header
    # entry 34 (1-based). Values in 10F8.5 touch each other when negative.
    real = np.full(100, -999.0)
    real[33] = 0.005
    vals = np.array([-0.00003, -0.00004, 0.00001, 0.5, -1.25, 3.0, 0.0, -0.00002, 1.0, 2.0, -3.0])
    lines = ["Corrected acceleration  (Format v01.20 with 13 text lines) Src: test"] + ["t"] * 12
    lines.append(" 100 Integer-header values follow on 10 lines, Format= (10I8)")
    lines += ["    -999" * 10] * 10
    lines.append(" 100 Real-header values follow on 20 lines, Format= (5F15.6)")
    lines += ["".join(f"{v:15.6f}" for v in real[i : i + 5]) for i in range(0, 100, 5)]
    lines.append('   1 Comment line(s) follow, each starting with a "|":')
    lines.append("| test")
    lines.append("      11 acceleration pts, approx    0 secs, units=cm/sec2 (04),Format=(10F8.5)")
    body = "".join(f"{v:8.5f}" for v in vals)
    lines += [body[:80], body[80:]]
    lines.append("End-of-data for Chan  1 acceleration")
    path = tmp_path / "rec.v2"
    path.write_text("\n".join(lines) + "\n")
    rec = read(path)
    assert rec.dt == 0.005
    np.testing.assert_allclose(rec.acc, vals * 0.01, rtol=1e-12)


def test_csv_columns_by_index_and_name_units_and_step(tmp_path):
    t = 0.02 * np.arange(10)
    path = tmp_path / "two.csv"
    rows = "\n".join(f"{a:.2f},{b},{-b}" for a, b in zip(t, VALUES, strict=True))
    path.write_text("# a comment\ntime,ns,ew\n" + rows + "\n")
    np.testing.assert_allclose(read(path, units="g", column="ew").acc, -VALUES * G0)
    np.testing.assert_allclose(read(path, units="cm/s2", column=1).acc, VALUES * 0.01)
    only = tmp_path / "one.csv"
    only.write_text("\n".join(str(v) for v in VALUES))
    rec = read(only, units="m/s2", column=0, dt=0.005)
    assert rec.dt == 0.005 and rec.acc.size == 10


def test_csv_refusals(tmp_path):
    path = tmp_path / "r.csv"
    path.write_text("0,0\n0.01,1\n0.025,2\n0.03,3\n")
    with pytest.raises(RecordError, match="not uniform: 0.015 s at row 3"):
        read(path, units="g")
    path.write_text("0,0\n0.01,1\n0.01,2\n")
    with pytest.raises(RecordError, match="increase strictly"):
        read(path, units="g")
    with pytest.raises(RecordError, match="needs its units stated"):
        read(path)
    path.write_text("0,0\n0.01,1\n")
    with pytest.raises(RecordError, match="unknown units 'ft/s2'"):
        read(path, units="ft/s2")
    with pytest.raises(RecordError, match="file not found"):
        read(tmp_path / "missing.csv", units="g")


def test_el_centro_is_the_published_record():
    # Chopra, Dynamics of Structures, Fig. 6.1.4: 0.02 s, PGA 0.319 g (here 0.31882 g at
    # t = 2.04 s), 31.18 s long (1560 samples)
    assert "fsi:elcentro_1940_ns.csv" in records.packaged()
    rec = read("fsi:elcentro_1940_ns.csv", units="g")
    assert rec.dt == pytest.approx(0.02) and rec.acc.size == 1560
    i = int(np.argmax(np.abs(rec.acc)))
    assert abs(rec.acc[i]) / G0 == pytest.approx(0.319, abs=5e-4) and rec.times[i] == 2.04
