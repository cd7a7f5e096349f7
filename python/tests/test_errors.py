"""Bad input raises retarder.ScenarioError naming the key, file, line and column; bad tool
arguments raise ValueError; nothing runs."""

import pytest

import retarder


def test_a_bad_value_in_toml_text_names_key_line_and_column():
    text = 'name = "x"\n[vehicle]\nmass_kg = "heavy"\n'
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.simulate(text)
    (d,) = e.value.errors
    assert (d.key, d.file, d.line, d.column) == ("vehicle.mass_kg", "<toml>", 3, 11)
    assert "expected a number" in d.message
    assert "<toml>:3:11: vehicle.mass_kg" in str(e.value)
    assert isinstance(e.value, ValueError)


def test_a_value_out_of_range_in_a_file(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('name = "bad"\n\n[vehicle]\nmass_kg = -3\nwheel_radius_m = 0\n')
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.simulate(f)
    by_key = {d.key: d for d in e.value.errors}
    assert set(by_key) == {"vehicle.mass_kg", "vehicle.wheel_radius_m"}  # every problem, not the first
    assert (by_key["vehicle.mass_kg"].line, by_key["vehicle.mass_kg"].column) == (4, 11)
    assert by_key["vehicle.mass_kg"].file == str(f)


def test_an_unknown_key_suggests_the_right_one(examples):
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.simulate(examples / "paper-bus-descent.toml", vehicle__mass_kgs=1)
    (d,) = e.value.errors
    assert d.override == "vehicle.mass_kgs=1"
    assert "mass_kg" in d.message


def test_a_bad_override_names_the_override(examples):
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.simulate(examples / "paper-bus-descent.toml", overrides={"vehicle.mass_kg": -1})
    assert e.value.keys == ["vehicle.mass_kg"]
    assert e.value.errors[0].override == "vehicle.mass_kg=-1"


def test_a_dict_with_a_bad_value():
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.simulate({"name": "d", "vehicle": {"mass_kg": True}})
    assert e.value.keys == ["vehicle.mass_kg"]
    assert e.value.errors[0].file == "<dict>"


def test_a_missing_file_and_a_syntax_error(tmp_path):
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.simulate(tmp_path / "nowhere.toml")
    assert "cannot read" in str(e.value)
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.simulate("name = \n[vehicle\n")
    assert e.value.errors[0].line == 1 and "syntax" in e.value.errors[0].message


def test_tool_arguments_are_checked_before_anything_runs(examples, tmp_path):
    with pytest.raises(ValueError, match="max_speed_km_h"):
        retarder.capability(max_speed_km_h=5)
    with pytest.raises(ValueError, match="no study named"):
        retarder.study("paper-fig-0.0")
    with pytest.raises(ValueError, match="--vary"):
        retarder.sweep(examples / "paper-bus-descent.toml", {"vehicle.mass": [1, 2]})
    with pytest.raises(retarder.ScenarioError):
        retarder.sweep(examples / "paper-bus-descent.toml", {"vehicle.mass_kg": [1e4]}, vehicle__mass_kg=-1)


def test_a_folder_of_someone_elses_files_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValueError, match="not written by retarder"):
        retarder.static(out=tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_a_str_naming_a_file_is_a_path_even_with_an_equals_sign(tmp_path, monkeypatch):
    # Sweeps name their files so: runs/m=18000.toml. Once read as TOML text it was refused.
    monkeypatch.chdir(tmp_path)
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "m=18000.toml").write_text('name = "m18"\n[vehicle]\nmass_kg = 18000\n[simulation]\nduration_s = 2\n')
    r = retarder.check("runs/m=18000.toml")
    assert r.scenario["vehicle"]["mass_kg"] == 18000
    # One line of TOML is unmistakable only when wrapped; unwrapped it is a path, and a missing one.
    assert retarder.check(retarder.Toml("vehicle.mass_kg = 17000")).scenario["vehicle"]["mass_kg"] == 17000
    with pytest.raises(retarder.ScenarioError) as e:
        retarder.check("vehicle.mass_kg = 17000")
    assert "cannot read" in str(e.value)
