"""The structure studies run (small) and write their table, JSON and plot."""

import json

from fsi.studies import plate, wall


def test_plate_study_quick(tmp_path):
    assert plate.main(["--out", str(tmp_path), "--quick", "--elements", "Q2-SRI", "Q2-full"]) == 0
    data = json.loads((tmp_path / "plate_study.json").read_text())
    assert (tmp_path / "plate_study.png").stat().st_size > 0
    rows = {(r["element"], r["n"]): r for r in data["rows"]}
    # the locking-free element beats full integration on every mesh
    for n in (2, 4, 8):
        assert rows[("Q2-SRI", n)]["error"] < rows[("Q2-full", n)]["error"]
    assert rows[("Q2-SRI", 8)]["error"] < 5e-3


def test_wall_study_quick(tmp_path):
    assert wall.main(["--out", str(tmp_path), "--quick"]) == 0
    data = json.loads((tmp_path / "wall_study.json").read_text())
    coarse, fine = data["meshes"]
    assert coarse["elements"] == 160
    assert abs(coarse["max_deflection"] / fine["max_deflection"] - 1) < 0.01
    assert abs(coarse["frequencies_hz"][0] / fine["frequencies_hz"][0] - 1) < 0.01
    assert coarse["max_deflection"] > 0  # outward, +x for the x+ wall
