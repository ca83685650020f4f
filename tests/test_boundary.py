"""The input boundary (rcsim.base): the YAML reader, the pydantic error formatter, dotted keys,
the clock. Through the CLI: tests/test_input_cli.py."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import pytest
from conftest import ALIAS_BOMB, CONFIGS
from pydantic import ValidationError

import rcsim
from rcsim.base.clock import utc_now_iso
from rcsim.base.dotted import get_dotted, set_dotted, split_key
from rcsim.base.errors import ConfigError, InputError, ParameterFileError
from rcsim.base.validation import format_validation_error
from rcsim.base.yamlio import MAX_BYTES, Loader, PythonLoader, parse_yaml, read_text, read_yaml
from rcsim.io.config import config_model, load_config

# ------------------------------------------------------------------------------------ YAML

REPOSITORY = Path(__file__).resolve().parents[1]


@pytest.fixture(params=[Loader, PythonLoader], ids=["libyaml", "python"])
def loader(request):
    """Both strict loaders: the one in use (libyaml's parser) and the all-Python one."""
    return request.param


def test_the_strict_loader_parses_on_libyaml_and_reads_every_shipped_file_as_pythons_does():
    """The loader in use parses with libyaml (PyYAML's wheels have it; 5x faster for a config);
    every YAML file the repository ships reads the same through both loaders."""
    import yaml

    assert issubclass(Loader, yaml._yaml.CParser)
    files = sorted(p for d in ("configs", "campaigns", "profiles", "rcsim/data", "tests/data")
                   for p in (REPOSITORY / d).rglob("*.yaml"))
    assert len(files) > 40
    for path in files:
        text = path.read_text()
        assert parse_yaml(text, path) == parse_yaml(text, path, loader=PythonLoader), path


def test_yaml_1_1_floats_without_a_decimal_point_are_numbers(loader):
    data = parse_yaml("a: 1e-9\nb: 1.0e9\nc: -2E+5\nd: 1_000\ne: '1e-9'\nf: 1e\ng: .5e-3\n", "f.yaml",
                      loader=loader)
    assert data == {"a": 1e-9, "b": 1e9, "c": -2e5, "d": 1000, "e": "1e-9", "f": "1e", "g": 5e-4}
    assert isinstance(data["a"], float) and isinstance(data["d"], int)


def test_duplicate_keys_are_named_with_their_line(loader):
    with pytest.raises(ConfigError, match=r"^f.yaml: duplicate key 'C1' at line 4$"):
        parse_yaml("controller:\n  law: avsc\n  C1: 1.0\n  C1: 2.0\n", "f.yaml", ConfigError, loader)
    with pytest.raises(InputError, match="duplicate key 'b' at line 1"):
        parse_yaml("a: {b: 1, b: 2}\n", "f.yaml", loader=loader)


def test_anchors_and_aliases_are_refused_before_anything_expands(loader):
    """Refused at the first anchor (line 1 of the bomb): nothing was expanded."""
    with pytest.raises(InputError, match=r"YAML anchor or alias at line 1 \(anchors & and aliases \*"):
        parse_yaml(ALIAS_BOMB, "bomb.yaml", loader=loader)
    with pytest.raises(InputError, match="at line 2"):
        parse_yaml("a: [1]\nb: *a\n", "f.yaml", loader=loader)  # an alias of nothing


def test_deep_nesting_is_refused_at_its_line(loader):
    for levels in (60, 5000):  # libyaml stops at 1,000 by itself
        deep = "x:\n  " + "[" * levels + "]" * levels + "\n"
        with pytest.raises(InputError, match=r"^f.yaml: nested more than 50 levels deep at line 2 \(rcsim"):
            parse_yaml(deep, "f.yaml", loader=loader)
    assert parse_yaml("x: " + "[" * 49 + "]" * 49 + "\n", "f.yaml", loader=loader)["x"]


def test_malformed_yaml_names_the_line(loader):
    with pytest.raises(InputError, match=r"^f.yaml: malformed YAML at line 2: "):
        parse_yaml("a: [1\nb: 2\n", "f.yaml", loader=loader)
    with pytest.raises(InputError, match=r"^f.yaml: malformed YAML at line 1: mapping values are not"):
        parse_yaml("a: b: c\n", "f.yaml", loader=loader)
    for text, line, char in (("\tx: 1\n", 1, r"'\\t'"), ("a: 1\nb: @x\n", 2, "'@'")):  # named once
        with pytest.raises(InputError, match=rf"^f.yaml: malformed YAML at line {line}: [^']*{char}[^']*$"):
            parse_yaml(text, "f.yaml", loader=loader)
    with pytest.raises(InputError, match=r"^f.yaml: malformed YAML at line 2: expected a single document in "
                       r"the stream, but found another document$"):
        parse_yaml("a: 1\n---\nb: 2\n", "f.yaml", loader=loader)


@pytest.mark.parametrize("raw, reason", [
    ("flight_condition: fc1 # Qualité\n".encode("latin-1"), r"byte 0xe9 at line 1"),
    ("a: 1\nb: 2\n".encode("utf-16"), "UTF-16 byte-order mark"),
    ("a: 1\nb: 2\n".encode("utf-16-le"), "NUL character at line 1"),
    (bytes(range(256)) * 4, "not UTF-8 text"),
])
def test_text_that_is_not_utf8_is_refused(tmp_path, raw, reason):
    path = tmp_path / "f.yaml"
    path.write_bytes(raw)
    with pytest.raises(ParameterFileError, match=reason) as exc:
        read_yaml(path, ParameterFileError)
    assert str(exc.value).startswith(f"{path}: not UTF-8 text") and "\n" not in str(exc.value)


def test_a_utf8_byte_order_mark_is_allowed(tmp_path):
    path = tmp_path / "f.yaml"
    path.write_bytes("\ufeffname: Qualité\n".encode())
    assert read_yaml(path) == {"name": "Qualité"}


def test_files_are_read_up_to_the_size_limit(tmp_path):
    with pytest.raises(ConfigError, match=r"^/dev/zero: larger than 10 MB; not read$"):
        read_text("/dev/zero", ConfigError)  # endless: read up to the limit, then refused
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (MAX_BYTES + 1))
    with pytest.raises(InputError, match="larger than"):
        read_text(big)
    big.write_bytes(b"#" * MAX_BYTES)
    assert read_text(big) == "#" * MAX_BYTES


def test_missing_files_directories_and_non_mappings(tmp_path):
    with pytest.raises(ConfigError, match="nope.yaml: file not found"):
        read_yaml(tmp_path / "nope.yaml", ConfigError)
    with pytest.raises(ConfigError, match="is a directory"):
        read_yaml(tmp_path, ConfigError)
    (tmp_path / "list.yaml").write_text("- 1\n")
    with pytest.raises(ConfigError, match="list.yaml: a config must be a YAML mapping"):
        read_yaml(tmp_path / "list.yaml", ConfigError, what="a config")


# ------------------------------------------------------------------------- pydantic errors


def _error(data):
    try:
        config_model().model_validate(data)
    except ValidationError as exc:
        return format_validation_error(exc, data, {"law": rcsim.io.config.law_names()})
    raise AssertionError("valid")


def _avsc(**controller):
    data = load_config(CONFIGS / "fc1_avsc.yaml").model_dump()
    data["controller"].update(controller)
    return data


def test_formatter_names_the_key_without_union_tags():
    assert _error(_avsc(gamma=[1.0, -1.0, 1.0])) == ("controller.gamma.1", "Input should be greater than 0")
    assert _error(_avsc(bogus=1)) == ("controller.bogus", "unknown key")
    data = _avsc()
    del data["controller"]["C1"]
    assert _error(data) == ("controller.C1", "required key is missing")


@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf")])
def test_formatter_says_not_a_finite_number(value):
    assert _error(_avsc(C1=value)) == ("controller.C1", "not a finite number")
    data = _avsc()
    data["targets"]["phi_star_deg"] = value  # a bare float of a Model is finite too
    assert _error(data) == ("targets.phi_star_deg", "not a finite number")


def test_formatter_names_unknown_and_missing_laws():
    key, reason = _error(_avsc(law="nope"))
    assert key == "controller.law" and reason.startswith("unknown law 'nope' (known: adaptive, ")
    data = _avsc()
    del data["controller"]["law"]
    key, reason = _error(data)
    assert key == "controller.law" and reason.startswith("required key is missing (one of: ")


# ---------------------------------------------------------------------------- dotted keys


def test_split_key():
    assert split_key("controller.gamma[1]") == ["controller", "gamma", 1]
    assert split_key("claims.0.text") == ["claims", 0, "text"]
    assert split_key("a[0][2]") == ["a", 0, 2]
    for bad in ("", "a..b", "1a", "a[x]", "a.b-c", "a[0"):
        with pytest.raises(ValueError, match="malformed key"):
            split_key(bad)


def test_set_dotted_replaces_existing_values_only():
    data = {"controller": {"gamma": [1.0, 2.0, 3.0], "C1": 1.0}, "name": None}
    set_dotted(data, "controller.gamma[1]", 5.0)
    set_dotted(data, "controller.gamma.2", 6.0)
    set_dotted(data, "name", "x")
    assert data == {"controller": {"gamma": [1.0, 5.0, 6.0], "C1": 1.0}, "name": "x"}
    for key, reason in (("controller.C3", "unknown key"), ("targets.phi", "unknown key"),
                        ("controller.C1[0]", "not a list"),
                        ("controller.gamma[3]", "index 3 out of range (the list has 3 entries)"),
                        ("controller..C1", "malformed key")):
        with pytest.raises(ConfigError) as exc:
            set_dotted(data, key, 1.0, source="src", error=ConfigError)
        assert str(exc.value).startswith(f"src: {key}: {reason}"), str(exc.value)
    set_dotted(data, "controller.C3", 2.0, create=True)
    assert data["controller"]["C3"] == 2.0


def test_get_dotted():
    tree = {"figA": {"claims": [{"text": "t"}], "delta": {"a": 1.0}}}
    assert get_dotted(tree, "figA.claims.0.text") == "t"
    assert get_dotted(tree, "figA.claims[0].text") == "t"
    assert get_dotted(tree, "figA.delta.a") == 1.0
    assert get_dotted(tree, "figA.delta.b", None) is None
    with pytest.raises(KeyError):
        get_dotted(tree, "figA.claims.1")


def test_config_with_updates_takes_indexed_keys():
    cfg = load_config(CONFIGS / "fc1_avsc.yaml")
    new = cfg.with_updates({"controller.gamma[2]": 7.0, "solver.rtol": 1e-8})
    assert new.controller.gamma == [*cfg.controller.gamma[:2], 7.0] and new.solver.rtol == 1e-8
    with pytest.raises(ConfigError, match=r"^x: controller.gamma\[5\]: index 5 out of range"):
        cfg.with_updates({"controller.gamma[5]": 1.0}, "x")
    with pytest.raises(ConfigError, match=r"^<override>: solvr.rtol: unknown key$"):
        cfg.with_updates({"solvr.rtol": 1.0})


def test_utc_now_iso():
    stamp = dt.datetime.fromisoformat(utc_now_iso())
    assert stamp.utcoffset() == dt.timedelta(0)
    assert abs((dt.datetime.now(dt.UTC) - stamp).total_seconds()) < 5
