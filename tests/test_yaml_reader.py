"""The one YAML reader: ``yaml.safe_load`` semantics, without its silent acceptances."""

from __future__ import annotations

import time

import pytest
import yaml

from dynsim._io import MAX_YAML_VALUES, load_yaml_text, read_yaml
from dynsim.errors import SpecError

SAMPLES = [
    "a: 1\nb: [1, 2.5, 1.0e-3, 200e-6, null, true]\nc: {d: x}\n",
    "base: &base {mass_kg: 1.0, com_m: [0, 0, 0]}\nlink1: *base\nlink2: {<<: *base, mass_kg: 2}\n",
    "- &row [1, 2, 3]\n- *row\n- *row\n",
    "",
    "just text",
]


@pytest.mark.parametrize("text", SAMPLES)
def test_what_safe_load_accepts_it_reads_alike(text):
    assert load_yaml_text(text) == yaml.safe_load(text)


def test_merge_keys_may_override(tmp_path):
    data = load_yaml_text(SAMPLES[1])
    assert data["link2"] == {"mass_kg": 2, "com_m": [0, 0, 0]}


@pytest.mark.parametrize(("text", "line", "key"), [
    ("a: 1\nb: 2\na: 3\n", 3, "a"),
    ("outer:\n  x: 1\n  y: 2\n  x: 1\n", 4, "x"),
    ("- {p: 1, p: 2}\n", 1, "p"),
    ("1: one\n1: uno\n", 2, 1),
])
def test_a_key_given_twice_is_refused_with_its_line(tmp_path, text, line, key):
    path = tmp_path / "dup.yaml"
    path.write_text(text)
    with pytest.raises(SpecError) as err:
        read_yaml(path)
    assert str(err.value).startswith(f"{path}: line {line}: invalid YAML: duplicate key {key!r}")


def _bomb(levels: int, fan: int) -> str:
    lines = [f"l0: &l0 [{', '.join(['x'] * fan)}]"]
    lines += [f"l{k}: &l{k} [{', '.join([f'*l{k - 1}'] * fan)}]" for k in range(1, levels)]
    return "\n".join(lines) + "\n"


def test_an_alias_bomb_is_refused_quickly():
    start = time.perf_counter()
    with pytest.raises(yaml.YAMLError, match="aliases expand to more than"):
        load_yaml_text(_bomb(12, 10))  # 10**12 values once expanded
    assert time.perf_counter() - start < 0.5


def test_aliases_within_the_limit_are_read():
    levels, fan = 4, 10  # 1 + 10 + 100 + 1000 + ... values, under the limit
    assert sum(fan**k for k in range(1, levels + 1)) < MAX_YAML_VALUES
    data = load_yaml_text(_bomb(levels, fan))
    assert len(data[f"l{levels - 1}"]) == fan


def test_recursion_is_refused():
    with pytest.raises(yaml.YAMLError, match="refers to the value that contains it"):
        load_yaml_text("a: &a {b: *a}\n")


def test_an_oversized_file_is_refused(tmp_path):
    from dynsim._io.yaml_reader import MAX_YAML_BYTES

    path = tmp_path / "big.yaml"
    path.write_text("# " + "x" * MAX_YAML_BYTES + "\n")
    with pytest.raises(SpecError, match="expected a YAML file of at most"):
        read_yaml(path)
