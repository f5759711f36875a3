"""`fsi study stability` on its cheapest hard cases (quick sizes).

References: at rest and without forcing the energy cannot grow (a dissipative system; the
tolerance 1e-2 of E0 = Σ m g z allows the weak compressibility: with c0 = 10 sqrt(g H) the
density varies by up to about 1 %, and with it the height of the column); no fluid particle may
enter or cross a wall; the thin plate (t/a = 1e-4) against Navier's series within 2 %
(Timoshenko & Woinowsky-Krieger 1959, §30)."""

from __future__ import annotations

import json

import pytest

from fsi import cli


@pytest.mark.slow
def test_quiet_tank_and_thin_plate(tmp_path):
    out = tmp_path / "stab"
    assert cli.main(["-q", "study", "stability", "--quick", "--cases", "quiet,thin_plate",
                     "--out", str(out)]) == 0  # fmt: skip
    rows = {r["case"]: r for r in json.loads((out / "stability.json").read_text())["rows"]}
    quiet = rows["quiet"]
    assert quiet["status"] == "complete" and quiet["t_end"] >= 10.0 - 1e-9
    assert quiet["in_walls"] == 0 and quiet["beyond_walls"] == 0
    assert quiet["energy_drift"] <= 1e-2
    assert rows["thin_plate"]["status"] == "complete", rows["thin_plate"]["reason"]
    assert (out / "stability.csv").exists()
