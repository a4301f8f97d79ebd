"""The one YAML loader (zmpjax.config): YAML 1.2 numbers, duplicate keys, unreadable files."""

import math

import pytest
import yaml

from zmpjax.config import ConfigError, parse_yaml, read_yaml


@pytest.mark.parametrize(
    "text, value",
    [
        ("1e-6", 1e-6),
        ("1E+3", 1e3),
        ("-2.5e-3", -2.5e-3),
        (".inf", math.inf),
        ("-.inf", -math.inf),
        ("1.0e-06", 1e-6),
        (".5", 0.5),
        ("3", 3),
        ("0.8", 0.8),
    ],
)
def test_numbers_as_python_writes_them(text, value):
    got = parse_yaml(f"x: {text}")["x"]
    assert got == value and type(got) is type(value)
    # Python's own repr of the float reads back as the same float
    assert parse_yaml(f"x: {value!r}".replace("inf", ".inf"))["x"] == value


def test_strings_stay_strings():
    assert parse_yaml("a: '1e-6'\nb: support\nc: 1e-6x") == {
        "a": "1e-6",
        "b": "support",
        "c": "1e-6x",
    }
    assert math.isnan(parse_yaml("a: .nan")["a"])
    # the stock loader is what the fix is about: it reads 1e-6 as a string
    assert yaml.safe_load("x: 1e-6")["x"] == "1e-6"


def test_duplicate_key_is_an_error_naming_file_and_line():
    with pytest.raises(
        ConfigError,
        match=r"s\.yaml: line 3, column 3: .*'com_height' given twice \(first on line 2\)",
    ):
        parse_yaml(
            "grid:\n  com_height: {values: [0.7]}\n  com_height: {values: [0.8]}\n", "s.yaml"
        )


def test_unreadable_files(tmp_path):
    with pytest.raises(ConfigError, match="is a directory"):
        read_yaml(tmp_path)
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(b"a: \xff\xfe\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: not UTF-8"):
        read_yaml(bad)
    with pytest.raises(ConfigError, match="file not found"):
        read_yaml(tmp_path / "missing.yaml")
