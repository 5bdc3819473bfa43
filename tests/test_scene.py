"""Scene: defaults, exact TOML round trip, validation messages, CLI exit status."""
import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from kinetic_flow.cli import main
from kinetic_flow.scene import G, Scene, default_scene, dump_scene, load_scene, parse_scene


def test_embedded_defaults_equal_dataclass_defaults():
    # the embedded default is the dataclass defaults with the calibration file's values (tests/test_calibration.py)
    from kinetic_flow.calibration import load_calibration
    assert default_scene() == Scene().with_(**load_calibration().values)


def test_round_trip_default_and_inf():
    s = default_scene()
    for scene in (s, s.with_(**{"intruder.n": math.inf}),
                  s.with_(**{"grains.restitution": 0.1 + 0.2, "inflow.temperature_ratio": 1.2345678901234567e-7,
                             "numerics.order": 1, "model.gravity": False, "model.closure": "haff"}),
                  dataclasses.replace(s, name='odd "name" \\ here')):
        text = dump_scene(scene)
        back = parse_scene(text)
        assert back == scene
        assert dump_scene(back) == text
    assert "n = inf" in dump_scene(s.with_(**{"intruder.n": math.inf}))
    assert parse_scene(dump_scene(s.with_(**{"intruder.n": math.inf}))).intruder.n == math.inf


def test_load_scene_file_round_trip(tmp_path):
    s = default_scene().with_(**{"intruder.n": 0.75, "window.above": 2.0})
    f = tmp_path / "s.toml"
    f.write_text(dump_scene(s))
    assert load_scene(f) == s


def test_partial_file_takes_defaults(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('name = "p"\n[intruder]\nn = 10\n')
    s = load_scene(f)
    assert s.intruder.n == 10.0 and isinstance(s.intruder.n, float)
    assert s.hopper == Scene().hopper and s.name == "p"


@settings(max_examples=40, deadline=None)
@given(density=st.floats(1e-3, 1e6), gamma=st.floats(1.0, 10.0, exclude_min=True),
       t_end=st.floats(1e-6, 1e6), ratio=st.floats(1e-12, 1.0))
def test_round_trip_exact_floats(density, gamma, t_end, ratio):
    s = default_scene().with_(**{"grains.density": density, "model.gamma": gamma,
                                 "numerics.t_end": t_end, "inflow.temperature_ratio": ratio})
    assert parse_scene(dump_scene(s)) == s


BAD = [
    ("[foo]\nx = 1\n", ["foo", "unknown section"]),
    ("[intruder]\nnn = 2\n", ["intruder.nn", "unknown key"]),
    ("intruder = 3\n", ["intruder", "3"]),
    ("name = 3\n", ["name", "3"]),
    ('[intruder]\nn = "two"\n', ["intruder.n", "'two'"]),
    ("[hopper]\nwidth = true\n", ["hopper.width", "True"]),
    ("[intruder]\nn = nan\n", ["intruder.n", "NaN", "nan"]),
    ("[hopper]\nwidth = inf\n", ["hopper.width", "inf"]),
    ("[mesh]\nsize_intruder = -0.01\n", ["mesh.size_intruder", "-0.01"]),
    ("[mesh]\nsize_far = 0.0\n", ["mesh.size_far", "0.0"]),
    ("[mesh]\nsize_far = 0.01\n", ["mesh.size_far", "0.01", "mesh.size_intruder"]),
    ("[mesh]\ngrading = 0\n", ["mesh.grading", "0"]),
    ("[intruder]\nR = 0\n", ["intruder.R", "0"]),
    ("[grains]\ndiameter = -0.003\n", ["grains.diameter", "-0.003"]),
    ("[intruder]\nn = -1\n", ["intruder.n", "-1"]),
    ("[intruder]\nn = -inf\n", ["intruder.n", "-inf"]),
    ("[grains]\nrestitution = 1.5\n", ["grains.restitution", "1.5"]),
    ("[numerics]\norder = 1.5\n", ["numerics.order", "1.5"]),
    ("[numerics]\nwave_speed_sweeps = -1\n", ["numerics.wave_speed_sweeps", "-1"]),
    ("[numerics]\nwave_speed_sweeps = 2.5\n", ["numerics.wave_speed_sweeps", "2.5"]),
    ("[numerics]\nwave_speed_sweeps = 17\n", ["numerics.wave_speed_sweeps", "17"]),
    ("[intruder]\nseed = -1\n", ["intruder.seed", "-1"]),
    ('[numerics]\nresolution = "ultra"\n', ["numerics.resolution", "'ultra'"]),
    ('[model]\nclosure = "magic"\n', ["model.closure", "'magic'"]),
    ('[intruder]\nshape = "polygon"\n', ["intruder.outline_file"]),
    ('[intruder]\nshape = "polygon"\noutline_file = "no/such.csv"\n', ["intruder.outline_file", "no/such.csv"]),
    ("[intruder]\nx_center = 0.25\n", ["intruder.x_center", "0.25"]),
    ("[intruder]\nR = 0.6\n", ["intruder.R", "0.6"]),
    ("[window]\nhalf_width = 0.03\n", ["window.half_width", "0.03"]),
    ("[window]\nhalf_width = 0.3\n", ["window.half_width", "0.3"]),
    ("[window]\nabove = 1.0\n", ["window.above", "1.0"]),
    ("[window]\nabove = 7.0\n", ["window.above", "7.0"]),
    ("[window]\nbelow = 4.0\n", ["window", "below = 4.0"]),
    ("[grains]\ndiameter = 0.2\n", ["grains.diameter", "0.2"]),
    ("[inflow]\nnumber_flux = 1e9\n", ["inflow.number_flux", "1000000000.0"]),
    ('[model]\nclosure = "sphere"\nnu_rcp = 0.7\n', ["model.nu_rcp", "0.7", "0.64"]),
    ('[model]\nclosure = "sphere"\nplate_knudsen = true\n', ["model.plate_knudsen", "sphere"]),
    ("[grains]\nfriction = -0.1\n", ["grains.friction", "-0.1"]),
    ('[model]\nclosure = "sphere"\n[grains]\nrestitution = 0.1\nfriction = 0.3\n',
     ["grains.friction", "0.3", "restitution 0.1", "<= 0"]),
    ("[numerics]\nlimiter_cfl = 0.25\n", ["numerics.limiter_cfl", "0.25", "numerics.cfl 0.9"]),
    ("[numerics]\nlimiter_cfl = 1.5\n", ["numerics.limiter_cfl", "1.5"]),
]


@pytest.mark.parametrize("text, words", BAD, ids=[t.replace("\n", " ").strip() for t, _ in BAD])
def test_bad_input_names_key_and_value(text, words):
    with pytest.raises(ValueError) as exc:
        parse_scene(text, "bad.toml")
    msg = str(exc.value)
    assert msg.startswith("bad.toml: ")
    for w in words:
        assert w in msg, (w, msg)


def test_toml_syntax_error_names_line():
    with pytest.raises(ValueError, match=r"bad.toml: TOML syntax error.*line 3"):
        parse_scene('name = "x"\n[intruder]\nn = = 2\n', "bad.toml")


def test_missing_scene_file(tmp_path):
    with pytest.raises(ValueError, match="nope.toml.*cannot read"):
        load_scene(tmp_path / "nope.toml")


def test_with_validates_and_scene_is_frozen():
    s = default_scene()
    with pytest.raises(ValueError, match="intruder.n"):
        s.with_(**{"intruder.n": -2.0})
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.intruder.n = 3.0  # type: ignore[misc]
    assert s.with_(**{"intruder.n": 1}).intruder.n == 1.0


def test_derived_quantities():
    s = default_scene()
    assert s.v0 == pytest.approx(math.sqrt(2 * G * 0.57))
    assert float(s.free_fall_fraction(-0.57)) == pytest.approx(0.017, abs=1e-3)
    x0, y0 = s.corner
    R = s.intruder.R
    assert x0 == pytest.approx(-R / 2)  # bounding box of the n = 2 quadrant centred on x = 0
    assert y0 == pytest.approx(-0.57 - R * 4 / (3 * math.pi))  # centre of mass at depth h
    xmin, xmax, ymin, ymax = s.window_box
    assert (xmin, xmax) == (-0.279, 0.279)
    assert ymin == pytest.approx(y0 - R) and ymax == pytest.approx(y0 + 2.5 * R)
    assert s.inflow_temperature > 0


def test_cli_bad_scene_exit_status_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[intruder]\nn = -1\n")
    assert main(["mesh", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "intruder.n" in err
    assert main(["mesh", str(tmp_path / "missing.toml")]) == 2
    assert "missing.toml" in capsys.readouterr().err
    syntax = tmp_path / "syntax.toml"
    syntax.write_text("[intruder\n")
    assert main(["mesh", str(syntax)]) == 2
    assert "line 1" in capsys.readouterr().err
    assert main(["mesh", "--n", "-1"]) == 2
    assert "intruder.n" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["mesh", "--resolution", "ultra"])
    assert exc.value.code == 2


def test_cli_scene_prints_the_scene_a_run_uses(tmp_path, capsys):
    """``kinetic-flow scene`` prints the embedded default scene with the calibration applied (not the
    data file's plate friction), with --n / --resolution applied; its output loads back equal."""
    import tomllib
    from importlib.resources import files
    assert main(["scene"]) == 0
    text = capsys.readouterr().out
    assert parse_scene(text) == default_scene()
    data_file = tomllib.loads(files("kinetic_flow").joinpath("data/default.toml").read_text())
    assert data_file["model"]["plate_friction"] != default_scene().model.plate_friction   # the calibration
    assert tomllib.loads(text)["model"]["plate_friction"] == default_scene().model.plate_friction
    out = tmp_path / "s.toml"
    assert main(["scene", "--n", "0.75", "--resolution", "coarse", "-o", str(out)]) == 0
    assert capsys.readouterr().out == ""
    s = load_scene(out)
    assert s == default_scene().with_(**{"intruder.n": 0.75, "numerics.resolution": "coarse"})
    assert main(["scene", str(tmp_path / "missing.toml")]) == 2
    assert "missing.toml" in capsys.readouterr().err


def test_default_scene_is_frictional_throughout_its_dense_zone():
    """The results' dense zone (ν ≥ ``DENSE_FRACTION``) lies above the default scene's frictional onset,
    so its rim carries frictional pressure; with the onset at the threshold (Johnson–Jackson's 0.5
    before version 0.9.0) the rim carries none and the n = 0.75 pile's flank slid at 0.06 v0."""
    import numpy as np

    from kinetic_flow.closures.frictional import johnson_jackson_pressure
    from kinetic_flow.solver.diagnostics import DENSE_FRACTION
    onset = default_scene().model.friction_onset
    at_rim = np.array([DENSE_FRACTION])
    assert onset < DENSE_FRACTION
    assert johnson_jackson_pressure(at_rim, nu_min=onset)[0] > 0.0
    assert johnson_jackson_pressure(at_rim, nu_min=DENSE_FRACTION)[0] == 0.0
