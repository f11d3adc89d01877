"""The package's API against the CLI: version, case loading, overrides and their messages, options."""
import os
import re

import pytest

import crushlab
from conftest import BINARY, SOURCE, TINY, cli, cli_error


def test_version_and_build_are_the_binarys():
    rc, out, _ = cli("version")
    assert rc == 0
    assert crushlab.build == out.strip()
    assert out.startswith(f"crushlab {crushlab.__version__} (")
    b = crushlab.build_info
    assert crushlab.build == f"crushlab {b['version']} ({b['git']}, {b['compiler']}, {b['flags']}; SIMD {b['simd_target']})"


def test_case_error_is_a_value_error():
    assert issubclass(crushlab.CaseError, ValueError)
    assert issubclass(crushlab.OutputError, crushlab.CaseError)


def test_check_prints_what_the_cli_prints():
    case = crushlab.Case.load(TINY)
    assert case.kind == "crush"
    rc, out, _ = cli("check", TINY)
    assert rc == 0
    assert case.check() == out.strip()


def test_set_checked_value_is_applied_and_recorded():
    case = crushlab.Case.load(TINY).set("bond.tensile_strength", 2.0e8).set("series.tests", 4)
    assert case.overrides == ["bond.tensile_strength=200000000.0", "series.tests=4"]
    assert case.to_dict()["bond"]["tensile_strength"] == 2.0e8
    case.set("series.tests", 5)  # a key set again replaces its override
    assert case.overrides == ["bond.tensile_strength=200000000.0", "series.tests=5"]
    rc, out, _ = cli("check", TINY, "--set", "bond.tensile_strength=200000000.0", "--set", "series.tests=5")
    assert rc == 0 and case.check() == out.strip()


@pytest.mark.parametrize("key,value,cli_value", [
    ("bond.tensile_strength", "strong", '"strong"'),   # wrong type
    ("bond.tensile_strength", -1.0, "-1.0"),           # out of range
    ("bond.strenght", 2.0e8, "200000000.0"),            # unknown key
    ("series.tests", 2.5, "2.5"),                       # an integer key
    ("compression.platen_velocity", True, "true"),
])
def test_bad_override_raises_the_clis_message(key, value, cli_value):
    case = crushlab.Case.load(TINY)
    with pytest.raises(crushlab.CaseError) as e:
        case.set(key, value)
    assert str(e.value) == cli_error("check", TINY, "--set", f"{key}={cli_value}")
    assert case.overrides == []  # the case is left as it was


def test_malformed_key_path_raises_the_clis_message():
    with pytest.raises(crushlab.CaseError) as e:
        crushlab.Case.load(TINY).set("bond..strength", 1.0)
    assert str(e.value) == cli_error("check", TINY, "--set", "bond..strength=1.0")


def test_unwritable_value_is_a_case_error():
    with pytest.raises(crushlab.CaseError, match="cannot write object"):
        crushlab.Case.load(TINY).set("bond.tensile_strength", object())


@pytest.mark.parametrize("name", ["bad_unknown_key.toml", "bad_max_strain.toml", "bad_grain_path.toml", "bad_variation.toml"])
def test_bad_case_files_raise_the_clis_message(name):
    f = os.path.join(SOURCE, "tests/cases_crush", name)
    with pytest.raises(crushlab.CaseError) as e:
        crushlab.Case.load(f).check()
    assert str(e.value) == cli_error("check", f)


def test_missing_case_file_raises_the_clis_message(tmp_path):
    f = str(tmp_path / "nothing.toml")
    with pytest.raises(crushlab.CaseError) as e:
        crushlab.Case(f)
    assert str(e.value) == cli_error("check", f)


def test_bad_option_value_raises_the_clis_message(tmp_path):
    with pytest.raises(crushlab.CaseError) as e:
        crushlab.crush(TINY, tests=0, output=tmp_path / "x")
    assert str(e.value) == cli_error("crush", TINY, "--tests", "0", "--output", tmp_path / "x")
    assert not os.path.exists(tmp_path / "x")


def test_option_the_command_does_not_take_raises_the_clis_message():
    with pytest.raises(crushlab.CaseError) as e:
        crushlab.command("crush", TINY, threads=2)
    assert str(e.value) == cli_error("crush", TINY, "--threads", "2")


def test_case_from_dict_reads_like_its_file(tmp_path):
    d = crushlab.Case.load(TINY).to_dict()
    d["grain"]["path"] = os.path.join(SOURCE, "cases/grains/grain_2mm_normal.txt")
    d["series"]["tests"] = 2
    case = crushlab.Case.from_dict(d, file=tmp_path / "from_dict.toml")
    assert case.kind == "crush"
    assert case.check() == f"{tmp_path / 'from_dict.toml'}: valid crush case — crushing series short_2mm"
    assert crushlab.Case(tmp_path / "from_dict.toml").to_dict() == d


def test_toml_values():
    assert crushlab.toml_value(2.0e8) == "200000000.0"
    assert crushlab.toml_value([1, 2.5, "a"]) == '[1, 2.5, "a"]'
    assert crushlab.toml_value(float("inf")) == "inf"
    assert crushlab.toml_value({"a": True}) == "{a = true}"


def test_keys_are_the_clis():
    rc, out, _ = cli("keys", "crush")
    assert rc == 0 and crushlab.keys("crush") == out
