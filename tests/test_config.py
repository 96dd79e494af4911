from dataclasses import dataclass, field

import pytest

from ucql.config import from_mapping, load_yaml, to_mapping
from ucql.errors import ConfigError


@dataclass(frozen=True)
class Inner:
    rate: float = 1.0

    def __post_init__(self):
        if self.rate < 0:
            raise ValueError(f"rate: must be non-negative, got {self.rate}")


@dataclass(frozen=True)
class Outer:
    name: str = "x"
    inner: Inner = field(default_factory=Inner)
    items: tuple[Inner, ...] = ()
    size: tuple[float, float] = (1.0, 2.0)


def test_missing_keys_take_defaults_and_ints_become_floats():
    o = from_mapping(Outer, {"inner": {"rate": 2}})
    assert o.inner.rate == 2.0 and isinstance(o.inner.rate, float) and o.name == "x"


def test_unknown_keys_are_rejected_with_their_path():
    with pytest.raises(ConfigError, match=r"f.yaml: inner.rat: unknown key 'rat'"):
        from_mapping(Outer, {"inner": {"rat": 2}}, file="f.yaml")


def test_range_errors_carry_the_list_index_in_the_path():
    with pytest.raises(ConfigError, match=r"items\[1\].rate: must be non-negative"):
        from_mapping(Outer, {"items": [{"rate": 1}, {"rate": -1}]}, file="f.yaml")


@pytest.mark.parametrize(
    "data,fragment",
    [
        ({"name": 3}, "name: must be a string"),
        ({"size": [1.0]}, "size: must have 2 items"),
        ({"inner": {"rate": "fast"}}, "inner.rate: must be a number"),
        ({"inner": {"rate": True}}, "inner.rate: must be a number"),
        ({"inner": {"rate": float("nan")}}, "inner.rate: must be finite"),
        ([1, 2], "must be a mapping"),
    ],
)
def test_wrong_types_are_rejected(data, fragment):
    with pytest.raises(ConfigError, match=fragment):
        from_mapping(Outer, data, file="f.yaml")


def test_round_trip_through_to_mapping():
    o = Outer(name="y", items=(Inner(3.0),))
    assert from_mapping(Outer, to_mapping(o)) == o


def test_yaml_errors_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\nb: 3\n")
    with pytest.raises(ConfigError, match=r"bad.yaml: not valid YAML at line"):
        load_yaml(bad)
    with pytest.raises(ConfigError, match="file not found"):
        load_yaml(tmp_path / "nope.yaml")
