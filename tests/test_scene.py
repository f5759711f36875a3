"""The scene reader: the seed scenes, derived values, round trip, and one message per bad input."""

from __future__ import annotations

import math
import tomllib

import pytest

from fsi import scene as scenes
from fsi.io import resolved_toml


def test_paper_scenes_give_the_linear_sloshing_frequencies(root):
    # Linear theory (Ibrahim 2005, eq. 1.1): ω² = g k tanh(k H), k = π/L. The paper's tanks:
    # L = 0.8 m, H = 0.3 m -> 0.898 Hz; L = 5.0 m, H = 4.0 m -> 0.393 Hz.
    rigid = scenes.load(root / "scenes/rigid_tank.toml")
    deform = scenes.load(root / "scenes/deformable_tank.toml")
    assert round(rigid.derived.f1, 3) == 0.898
    assert round(deform.derived.f1, 3) == 0.393
    assert rigid.derived.h == pytest.approx(0.0375)
    assert deform.derived.h == pytest.approx(0.3)
    assert not rigid.has_structure and rigid.has_fluid
    assert deform.is_coupled and [w.side for w in deform.walls] == ["x-", "x+"]
    assert deform.walls[0].material.E == 5.0e9 and deform.walls[1].elements == 160


def test_linear_sloshing_seed_carries_the_chosen_numerics(root):
    # scenes/sloshing_linear.toml is the user's copy of fsi.fluid.cases.LINEAR_SLOSHING; the
    # two must not drift apart
    from fsi.fluid.boundaries import layers_needed
    from fsi.fluid.cases import LINEAR_SLOSHING

    num = scenes.load(root / "scenes/sloshing_linear.toml").fluid.numerics
    assert {k: getattr(num, k) for k in LINEAR_SLOSHING} == LINEAR_SLOSHING
    assert num.boundary_layers == layers_needed(num.wall, num.h_ratio)


def test_derived_values_follow_their_definitions(rigid_2d):
    s = scenes.from_dict(rigid_2d)
    g, H, dx = 9.81, 0.3, 0.02
    c0 = 10 * math.sqrt(g * H)  # c0 = 10 sqrt(g H): Monaghan (1994), at most 1 % density change
    assert s.derived.c0 == pytest.approx(c0)
    assert s.derived.B == pytest.approx(c0**2 * 1000.0 / 7.0)
    assert s.derived.n_fluid == round(0.8 / dx) * round(0.3 / dx)
    assert s.derived.mass == pytest.approx(1000.0 * dx**2)
    h = 1.5 * dx
    assert s.derived.dt_estimate == pytest.approx(0.3 * min(math.sqrt(h / g), h / c0))
    # frequency_ratio is resolved to Hz once, at load time
    assert s.excitation.frequency == pytest.approx(s.derived.f1)


def test_sloshing_frequency_deep_and_shallow_limits():
    # deep water: ω² -> g k; shallow water: ω -> k sqrt(g H)
    L = 1.0
    k = math.pi / L
    assert scenes.sloshing_frequency(L, 100.0) == pytest.approx(math.sqrt(9.81 * k) / (2 * math.pi))
    assert scenes.sloshing_frequency(L, 1e-4) == pytest.approx(
        k * math.sqrt(9.81 * 1e-4) / (2 * math.pi), rel=1e-6
    )


def test_excitation_harmonic_and_record(tmp_path, rigid_2d):
    s = scenes.from_dict(rigid_2d)
    f = s.excitation.frequency
    assert s.excitation.acceleration(1 / (4 * f)) == pytest.approx(0.49)
    csv = tmp_path / "quake.csv"
    csv.write_text("# t, a\n0.0, 0.0\n1.0, 2.0\n2.0, -2.0\n")
    rigid_2d["excitation"] = {"kind": "record", "record": str(csv), "record_scale": 0.5}
    s = scenes.from_dict(rigid_2d)
    assert s.excitation.acceleration(0.5) == pytest.approx(0.5)  # 0.5 * interp(1.0)
    assert s.excitation.acceleration(1.5) == pytest.approx(0.0)
    assert s.excitation.acceleration(3.0) == 0.0  # zero after the record ends


@pytest.mark.parametrize("name", ["rigid_tank.toml", "deformable_tank.toml"])
def test_round_trip(root, tmp_path, name):
    s = scenes.load(root / "scenes" / name)
    path = tmp_path / "scene.resolved.toml"
    path.write_text(resolved_toml(s))
    again = scenes.load(path)
    assert again == s
    assert scenes.derived_dict(again) == scenes.derived_dict(s)


def test_round_trip_of_a_plate_with_loads(plate, tmp_path):
    s = scenes.from_dict(plate)
    path = tmp_path / "p.toml"
    path.write_text(resolved_toml(s))
    again = scenes.load(path)
    assert again == s and again.shells[0].loads[0].shell == "plate"


def test_overrides_revalidate(rigid_2d):
    s = scenes.from_dict(rigid_2d)
    finer = s.with_overrides({"fluid.numerics.spacing": 0.01, "probe.0.position": [0.5, 0, 0]})
    assert finer.derived.n_fluid == 4 * s.derived.n_fluid
    assert finer.probes[0].position == (0.5, 0.0, 0.0)
    with pytest.raises(scenes.SceneError, match="fluid.numerics.spacing"):
        s.with_overrides({"fluid.numerics.spacing": -1.0})


def _set(data: dict, dotted: str, value):
    node = data
    parts = dotted.split(".")
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node.setdefault(p, {})
    if isinstance(node, list):
        node[int(parts[-1])] = value
    else:
        node[parts[-1]] = value


# (what is broken, the value, the words the message must contain)
BAD = [
    ("fluid.density", -1000.0, ["fluid.density", "-1000.0", "> 0.0"]),
    ("fluid.numerics.spacing", 0.5, ["fluid.numerics.spacing", "0.5", "quarter"]),
    ("fluid.numerics.spacing", 0.0, ["fluid.numerics.spacing", "> 0.0"]),
    ("fluid.numerics.h_ratio", 0.8, ["fluid.numerics.h_ratio", "below the spacing"]),
    ("tank.fill_depth", 0.7, ["tank.fill_depth", "below the tank height"]),
    ("excitation.frequency_ratio", 0.0, ["excitation.frequency_ratio", "> 0"]),
    ("fluid.numerics.kernel", "gaussian", ["fluid.numerics.kernel", "cubic", "wendland"]),
    ("fluid.numerics.viscosity", "laminer", ["did you mean 'laminar'"]),
    ("fluid.numerics.spcing", 0.02, ["fluid.numerics.spcing", "did you mean 'spacing'"]),
    ("tnak", {"length": 1.0}, ["tnak", "did you mean 'tank'"]),
    ("scene.dimension", 4, ["scene.dimension", "[2, 3]"]),
    ("scene.duration", -1.0, ["scene.duration", "> 0.0 s"]),
    ("probe.0.position", [1.5, 0.0, 0.0], ["probe[0].position", "outside the tank"]),
    ("probe.1.position", [0.4, 0.0, 0.9], ["probe[1].position", "outside the tank"]),
    ("probe.0.kind", "velocity", ["probe[0].kind", "elevation"]),
    ("fluid.numerics.reinit_interval", 2.5, ["reinit_interval", "integer"]),
    ("fluid.numerics.sound_speed", "fast", ["sound_speed", "auto"]),
    ("fluid.numerics.sound_speed", -3.0, ["sound_speed", "> 0"]),
    ("excitation.direction", "y", ["excitation.direction", "x-z plane"]),
    ("excitation.amplitude", "big", ["excitation.amplitude", "number"]),
    (
        "wall",
        [{"side": "z+", "thickness": 0.1, "material": {"E": 1e9, "density": 7000.0}}],
        ["wall[0].side", "'z+'"],
    ),
    (
        "wall",
        [{"side": "y-", "thickness": 0.1, "material": {"E": 1e9, "density": 7000.0}}],
        ["wall[0].side", "2D tank has the sides"],
    ),
    (
        "wall",
        [
            {
                "side": "x+",
                "thickness": 0.1,
                "material": {"E": 1e9, "density": 7000.0},
                "supports": {"top": "glued"},
            }
        ],
        ["wall[0].supports.top", "clamped"],
    ),
    (
        "wall",
        [{"side": "x+", "thickness": 0.1, "material": {"E": 1e9, "nu": 0.6, "density": 7.0}}],
        ["wall[0].material.nu", "< 0.5"],
    ),
    (
        "wall",
        [{"side": "x+", "material": {"E": 1e9, "density": 7.0}}],
        ["wall[0].thickness", "required"],
    ),
    ("fluid.numerics.wall_alpha", 0.05, ["fluid.numerics.wall_alpha", "viscosity = 'laminar'"]),
    ("fluid.numerics.wall_repulsion", -0.01, ["fluid.numerics.wall_repulsion", ">= 0"]),
    ("tank.initial_surface", "cosine", ["tank.initial_amplitude", "> 0"]),
    ("tank.column_length", 0.9, ["tank.column_length", "<= the tank length 0.8"]),
]


@pytest.mark.parametrize("field,value,words", BAD, ids=[f"{b[0]}={b[1]!r}"[:40] for b in BAD])
def test_bad_input_names_the_field(rigid_2d, field, value, words):
    if field == "excitation.frequency_ratio":
        rigid_2d["excitation"]["frequency_ratio"] = value
    else:
        _set(rigid_2d, field, value)
    with pytest.raises(scenes.SceneError) as err:
        scenes.from_dict(rigid_2d)
    for word in words:
        assert word in str(err.value), f"message {str(err.value)!r} lacks {word!r}"


def test_bad_input_in_a_file_names_the_file(tmp_path, rigid_2d):
    from fsi.io import toml_writer

    rigid_2d["fluid"]["density"] = -1.0
    path = tmp_path / "bad.toml"
    path.write_text(toml_writer.dumps(rigid_2d))
    with pytest.raises(scenes.SceneError, match=r"bad\.toml: field 'fluid\.density' = -1\.0"):
        scenes.load(path)


def test_missing_file_and_toml_syntax(tmp_path):
    with pytest.raises(scenes.SceneError, match="not found"):
        scenes.load(tmp_path / "nope.toml")
    path = tmp_path / "broken.toml"
    path.write_text("[scene\nname = 1\n")
    with pytest.raises(scenes.SceneError, match="broken.toml: not valid TOML"):
        scenes.load(path)


def test_record_file_missing_and_unreadable(tmp_path, rigid_2d):
    rigid_2d["excitation"] = {"kind": "record", "record": str(tmp_path / "none.csv")}
    with pytest.raises(scenes.SceneError, match="excitation.record.*not found"):
        scenes.from_dict(rigid_2d)
    bad = tmp_path / "bad.csv"
    bad.write_text("0.0, 1.0\n0.0, 2.0\n")  # times do not increase
    rigid_2d["excitation"] = {"kind": "record", "record": str(bad)}
    with pytest.raises(scenes.SceneError, match="excitation.record.*increase"):
        scenes.from_dict(rigid_2d)


def test_nothing_to_compute_and_incomplete_fluid():
    with pytest.raises(scenes.SceneError, match="nothing to compute"):
        scenes.from_dict({"scene": {"name": "empty"}})
    with pytest.raises(scenes.SceneError, match="fluid.numerics"):
        scenes.from_dict({"tank": {"length": 1, "height": 1, "fill_depth": 0.5}, "fluid": {}})


def test_plate_loads_and_probes(plate):
    s = scenes.from_dict(plate)
    assert s.has_structure and not s.has_fluid
    assert s.shells[0].edges == {e: "simply_supported" for e in ("x0", "x1", "y0", "y1")}
    plate["probe"][0]["position"] = [2.0, 0.5, 0.0]
    with pytest.raises(scenes.SceneError, match=r"probe\[0\].position.*outside the plate"):
        scenes.from_dict(plate)
    plate["probe"][0]["position"] = [0.5, 0.5, 0.0]
    plate["load"][0]["shell"] = "lid"
    with pytest.raises(scenes.SceneError, match=r"load\[0\].shell.*'lid'"):
        scenes.from_dict(plate)


def test_resolved_toml_is_valid_toml(root):
    text = resolved_toml(scenes.load(root / "scenes/rigid_tank.toml"))
    data = tomllib.loads(text)
    assert data["excitation"]["frequency"] == pytest.approx(0.8982518546, rel=1e-9)
    assert "frequency_ratio" not in data["excitation"]


def test_coupled_newmark_is_implied_and_shown_as_derived(root, tmp_path):
    # A deformable wall's Newmark step defaults to γ = 0.6, β = (γ + ½)²/4 = 0.3025 (the
    # numerical damping of the shell's unresolved modes, fsi.coupling.scheme); a rigid scene and
    # a shell alone keep average acceleration γ = ½, β = ¼. The implied values are noted and
    # printed as derived, and the resolved file repeats them as written values.
    s = scenes.load(root / "scenes/deformable_tank.toml")
    assert (s.structure.newmark_gamma, s.structure.newmark_beta) == (0.6, 0.3025)
    assert {n.path: n.value for n in s.implied} == {
        "structure.numerics.newmark_gamma": 0.6,
        "structure.numerics.newmark_beta": 0.3025,
    }
    text = resolved_toml(s)
    assert "# derived: structure.numerics.newmark_gamma = 0.6 because a coupled wall" in text
    path = tmp_path / "scene.resolved.toml"
    path.write_text(text)
    again = scenes.load(path)
    assert again.structure == s.structure and again.implied == ()
    # one of the pair written: nothing implied (the file's choice is kept whole)
    mine = s.with_overrides({"structure.numerics.newmark_gamma": 0.55})
    assert (mine.structure.newmark_gamma, mine.structure.newmark_beta) == (0.55, 0.25)
    assert mine.implied == ()
    # an override of an unrelated field re-implies the pair, still noted as derived
    longer = s.with_overrides({"scene.duration": 0.5})
    assert longer.structure == s.structure and longer.implied == s.implied
    rigid = scenes.load(root / "scenes/rigid_tank.toml")
    assert (rigid.structure.newmark_gamma, rigid.structure.newmark_beta) == (0.5, 0.25)
    assert rigid.implied == ()
