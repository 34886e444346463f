"""``simulation/plants/mjcf_options.py``: ``export mjcf``'s option checks name the command-line option."""

import math

import pytest

from smqtool.errors import ArgumentError
from smqtool.io.loader import load_design
from smqtool.simulation.plants.mjcf_options import check_mjcf_options, export_design_mjcf


@pytest.mark.parametrize(
    "values, option",
    [
        ({"joint_offset": math.nan}, "--joint-offset"),
        ({"thrust_lag": math.inf}, "--thrust-lag"),
        ({"timestep": 0.0}, "--timestep"),
        ({"solref_stop": -1.0}, "--solref-stop"),
    ],
)
def test_a_bad_value_is_refused_naming_its_option(values, option):
    with pytest.raises(ArgumentError) as exc:
        check_mjcf_options(**values)
    assert exc.value.name == option


def test_defaults_pass():
    check_mjcf_options(joint_offset=None, joint_friction=None, thrust_lag=0.0, solref_stop=0.005, timestep=0.001)


def test_the_model_s_own_refusals_are_renamed_to_options(tmp_path):
    platform = load_design("s3q-prototype").platform
    with pytest.raises(ArgumentError) as exc:
        export_design_mjcf(platform, tmp_path / "m.xml", cone_sides=7)
    assert exc.value.name == "--cone-sides" and str(exc.value).startswith("option --cone-sides: ")
    assert not (tmp_path / "m.xml").exists()
    assert export_design_mjcf(platform, tmp_path / "m.xml").read_text().startswith("<")


def test_out_must_be_a_writable_file_name(tmp_path):
    with pytest.raises(ArgumentError) as exc:
        check_mjcf_options(tmp_path, timestep=0.001)  # a folder
    assert exc.value.name == "--out" and "is a directory" in str(exc.value)
    (tmp_path / "f").write_text("x")
    with pytest.raises(ArgumentError) as exc:
        check_mjcf_options(tmp_path / "f" / "m.xml")  # its parent is a file
    assert exc.value.name == "--out"
    check_mjcf_options(tmp_path / "m.xml")  # a new file in a writable folder
    with pytest.raises(ArgumentError) as exc:  # the values first, as before
        check_mjcf_options(tmp_path, timestep=0.0)
    assert exc.value.name == "--timestep"
