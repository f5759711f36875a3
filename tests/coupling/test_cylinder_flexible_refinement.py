"""The arithmetic of `fsi study cylinder_flexible_refinement`: its levels, the extrapolation to
dx → 0 on known sequences, and the table from run folders already there (no run)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fsi.studies import cylinder_flexible_refinement as study


def test_levels_refine_the_liquid_and_the_wall_apart():
    """Every R/dx on the first shell mesh, then every further mesh at the first R/dx (or at
    each R/dx asked)."""
    got = study.levels([6.0, 8.0, 10.0], [768, 1536])
    assert got == [(6.0, 768), (8.0, 768), (10.0, 768), (6.0, 1536)], got
    got = study.levels([6.0, 10.0], [768, 1536], shell_at=[6.0, 10.0])
    assert got == [(6.0, 768), (10.0, 768), (6.0, 1536), (10.0, 1536)], got


def test_extrapolation_recovers_limit_and_order():
    """f = 13 − 0.9 (dx/0.5)^1.5 on four spacings: f∞ and p to 1e-6; a first-order sequence
    f = 13 − 2 dx: the two-level Richardson (p = 1) exact."""
    h = np.array([5 / 6, 5 / 8, 5 / 10, 5 / 12])
    e = study.extrapolate(h, 13.0 - 0.9 * (h / 0.5) ** 1.5)
    assert abs(e["f_inf_Hz"] - 13.0) < 1e-6 and abs(e["order"] - 1.5) < 1e-6, e
    e1 = study.extrapolate(h[:2], 13.0 - 2.0 * h[:2])
    assert abs(e1["richardson_p1_Hz"] - 13.0) < 1e-12, e1
    assert np.isnan(e1["order"]), e1


def _run_json(rdx: float, f_u: float, f_load: float) -> dict:
    """The fields of a cylinder_flexible.json that the refinement reads."""
    return {
        "radius_cells": rdx,
        "particles": [int(6.2 * rdx**3), int(7.8 * rdx**2)],
        "shell_dofs": 19008,
        "shell_cells": 768,
        "fit": {
            "frequency_Hz": f_u,
            "damping_ratio": 0.05,
            "fit_residual": 0.2,
            "wall_load_Fx": {"frequency_Hz": f_load, "damping_ratio": 0.04, "fit_residual": 0.04},
        },  # fmt: skip
        "references_Hz": {"added_mass_at_c0_Hz": 12.8, "code_Hz": 13.3},
        "setup_s": 20.0,
        "run_s": 10.0 * rdx,
        "setup_cpu_s": 19.0,
        "run_cpu_s": 9.0 * rdx,
        "load_average": [2.0, 2.5],
        "pulse": {"T_p": 0.05, "a0_g": 0.1},
        "displacement_measure": "ring",
        "peaks": {"shear": {"coupled": 6e5}},
    }


def test_two_point_displacement_left_out():
    """A run recorded before the ring's coefficient (its displacement on the two points
    θ = 0, π, which carries the free top's ovalling): no displacement frequency, the load's
    kept."""
    data = _run_json(8.0, 3.31, 12.67)
    del data["displacement_measure"]
    r = study.row(data, 768, None, {}, [0.0, 0.0])
    assert np.isnan(r["f_displacement_Hz"]) and r["f_load_Hz"] == 12.67, r


def _write_run(folder, rdx: float, f_u: float, f_load: float, ringing_amplitude=1e4) -> None:
    """A run folder: its JSON and its histories, the wall load a damped cosine at f_load after
    the pulse (ζ = 3 %) with a 200 Hz ringing of 10 kN over the last 60 ms, the ring's
    displacement one at f_u, on a slow drift."""
    folder.mkdir()
    (folder / "cylinder_flexible.json").write_text(json.dumps(_run_json(rdx, f_u, f_load)))
    t = np.arange(1, 301) * 1e-3
    tau = t - 0.05  # smooth through the pulse's end: no kink to ring above 40 Hz

    def ring(f, amp):
        w = 2 * np.pi * f
        return amp * np.exp(-0.03 * w * tau) * np.sin(w * tau) + 0.1 * amp * t

    ringing = np.where(t > 0.24, ringing_amplitude * np.sin(2 * np.pi * 200 * t), 0.0)
    cols = {"t": t, "Fx_wall": ring(f_load, 5e5) + ringing, "ur_cos_H": ring(f_u, 2e-4)}
    header = ["t", "ux_R_H", "ux_-R_H", "ux_R_top", "ux_-R_top", "Fx_wall", "My_wall",
              "N_theta_mean_2m", "N_theta_cos_2m", "ur_cos_H", "ur_cos_top", "code_shear",
              "code_moment", "code_hoop"]  # fmt: skip
    table = np.column_stack([cols.get(h, np.zeros_like(t)) for h in header])
    np.savetxt(folder / "cylinder_flexible.csv", table, delimiter=",", header=",".join(header),
               comments="")  # fmt: skip


def test_table_from_run_folders(tmp_path):
    """Levels whose folders hold a run are read, not run: the rows' errors against the run's
    references, the fits again over the windows on the histories (within 0.2 % of the
    signals' frequencies), the ringing's rms after the pulse (the damped cosine's part above
    40 Hz: below 1 kN) and over the last 50 ms (10 kN/√2 = 7.1 kN, within 5 %; measured
    +2.6 to +4.4 %, the filter's end effect),
    the liquid levels' extrapolation, the JSON, CSV and PNG written."""
    for rdx, fu, fl in ((6.0, 12.3, 12.5), (8.0, 12.5, 12.65), (10.0, 12.6, 12.74)):
        _write_run(study.folder(tmp_path, rdx, 768), rdx, fu, fl)
    args = ["--out", str(tmp_path), "--radius-cells", "6,8,10", "--elements", "768",
            "--reference-elements", ""]  # fmt: skip
    assert study.main(args) == 0
    data = json.loads((tmp_path / f"{study.NAME}.json").read_text())
    rows = data["rows"]
    assert [r["R_over_dx"] for r in rows] == [6.0, 8.0, 10.0]
    assert rows[2]["error_load_vs_code"] == pytest.approx(12.74 / 13.3 - 1, abs=1e-12)
    assert rows[0]["error_displacement_vs_potential_flow"] == pytest.approx(12.3 / 12.8 - 1)
    assert data["extrapolation"]["load"]["f_inf_Hz"] > 12.74, data["extrapolation"]
    for r, f in zip(rows, (12.5, 12.65, 12.74), strict=True):
        print("windows / f:", np.array(r["window_load_Hz"]) / f)
        assert np.allclose(r["window_load_Hz"], f, rtol=2e-3), r["window_load_Hz"]
    assert np.allclose(rows[0]["window_displacement_Hz"], 12.3, rtol=2e-3), rows[0]
    for r in rows:
        early, late = r["ringing_N"]
        print("ringing [N]:", early, late)
        assert early < 1e3 and abs(late / (1e4 / np.sqrt(2)) - 1) < 0.05, r["ringing_N"]
    for ext in ("csv", "png"):
        assert (tmp_path / f"{study.NAME}.{ext}").stat().st_size > 0


def test_a_ringing_wall_load_is_left_out_of_the_extrapolation(tmp_path):
    """The finest level's wall load ringing at the end at 1 MN, above RINGING_LIMIT of its
    6e5 N peak: its load frequency is not extrapolated (the first-order Richardson on the two
    others, exact for f = 13 − 2 dx), its displacement is."""
    levels = ((6.0, 12.3, 13 - 2 * 5 / 6), (8.0, 12.5, 13 - 2 * 5 / 8), (10.0, 12.6, 11.0))
    for rdx, fu, fl in levels:
        _write_run(study.folder(tmp_path, rdx, 768), rdx, fu, fl, 1e6 if rdx == 10 else 1e4)
    args = ["--out", str(tmp_path), "--radius-cells", "6,8,10", "--elements", "768",
            "--reference-elements", ""]  # fmt: skip
    assert study.main(args) == 0
    data = json.loads((tmp_path / f"{study.NAME}.json").read_text())
    assert data["rows"][2]["ringing_over_peak_load"] > study.RINGING_LIMIT, data["rows"][2]
    load = data["extrapolation"]["load"]
    assert abs(load["richardson_p1_Hz"] - 13.0) < 2e-3 and load["order"] is None, load
    assert data["extrapolation"]["displacement"]["order"] is not None, data["extrapolation"]
