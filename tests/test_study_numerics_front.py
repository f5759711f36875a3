"""`fsi study numerics_front --quick` on the scene preset alone: the table's structure, the
front, and one physical bound.

Reference for the bound: hydrostatics p = ρ0 g (H − z); tests/fluid/test_hydrostatic.py holds
the Wendland/MLS scheme (the scene preset) within 2 % at 0.1 H, and so is it here on the quick
tank (dx = 0.04 m, 7.5 particles deep, 1 s at rest). The dam-break front at a/dx = 10 is held
to 15 % of Martin & Moyce (1952) for 1 ≤ T ≤ 3 (dam_break.py measures 5-10 % at a/dx = 20-40).
"""

import json

from fsi.studies import numerics_front


def test_quick_front_of_the_scene_preset(tmp_path):
    argv = ["--quick", "--candidates", "scene", "--out", str(tmp_path), "--workers", "1"]
    assert numerics_front.main(argv) == 0
    data = json.loads((tmp_path / "numerics_front.json").read_text())
    (r,) = data["rows"]
    assert r["candidate"] == "scene" and r["h_ratio"] == 1.5 and r["wall"] == "dbc"
    for case in ("slosh", "forced", "hydrostatic", "dam_break", "violent", "high_frequency"):
        assert r[f"{case}_cpu_s"] > 0 and r[f"{case}_interactions"] > 0, case
    assert abs(r["hydrostatic_error"]) < 0.02, r["hydrostatic_error"]
    assert abs(r["dam_break_error"]) < 0.15, r["dam_break_error"]
    assert r["stable"]
    assert r["meets_all"] == (r["misses"] == "")
    assert (tmp_path / "numerics_front.png").stat().st_size > 0
    assert (tmp_path / "numerics_front.csv").read_text().startswith("candidate,")


def test_the_front_keeps_the_points_none_beats():
    # (cost, error): (2, 3) is beaten by (1, 2), (3, 1) is not beaten, (4, 1) is tied-and-dearer
    pts = [(2.0, 3.0), (1.0, 2.0), (3.0, 1.0), (4.0, 1.0)]
    assert numerics_front.front(pts) == [1, 2]


def test_every_candidate_reaches_its_scenes(tmp_path):
    # each candidate's fields pass the scene's validation and arrive in all six cases, with
    # the boundary layers a full kernel support needs (`layers_needed`)
    from fsi.fluid.boundaries import layers_needed

    for name, fields in numerics_front.CANDIDATES.items():
        cases = numerics_front.cases_of(name, True, tmp_path)
        assert len(cases) == 6, name
        for case in cases:
            num = case.scene.fluid.numerics
            for key, value in fields.items():
                assert getattr(num, key) == value, (name, case.name, key)
            need = layers_needed(num.wall, num.h_ratio)
            assert num.boundary_layers == need, (name, case.name)


def test_the_spread_groups_a_scheme_with_its_cfl_runs():
    # a scheme and its runs at other CFL numbers form one group with the least, median and
    # largest of each error; a scheme run once has no spread
    def r(name, cfl, err, meets):
        keys = numerics_front.SPREAD_KEYS
        return {"candidate": name, "cfl": cfl, "meets_all": meets} | dict.fromkeys(keys, err)

    rows = [r("a", 0.3, 0.02, True), r("a-cfl0.28", 0.28, -0.01, False),
            r("a-cfl0.31", 0.31, 0.05, True), r("b", 0.3, 0.0, True)]  # fmt: skip
    ((base, sp),) = numerics_front.spreads(rows).items()
    assert base == "a" and sp["cfl"] == [0.28, 0.3, 0.31] and sp["runs"] == 3
    assert sp["meeting"] == 2
    assert sp["zeta"] == {"min": -0.01, "median": 0.02, "max": 0.05}
