"""What hsagait reads as YAML (hsagait.fileio): the numbers a person writes are numbers
(``step_delay: 1e-1`` was refused as text), and an oversized file is refused before it is
read (a 4.6 MB gait took 46 s and 818 MB to be refused)."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest

from hsagait.config import load_config
from hsagait.config.loading import write_config_file
from hsagait.errors import ConfigError, GaitError, HsagaitError
from hsagait.fileio import MAX_YAML_BYTES, dump_yaml, load_yaml_text, read_yaml, set_yaml_key
from hsagait.gait import load_gait
from tests.cli import one_line_error, run
from tests.conftest import SHIPPED


@pytest.mark.parametrize(
    ("text", "number"),
    [
        ("1e-1", 0.1), ("1E3", 1000.0), (".5", 0.5), ("+2", 2), ("-.5", -0.5), ("+.5", 0.5),
        ("1.5e3", 1500.0), ("1.0e+3", 1000.0), ("2.5E-2", 0.025), ("-1e-3", -0.001),
        ("5.", 5.0), ("0.1", 0.1), ("-7", -7), ("1_000", 1000), (".inf", math.inf),
        ("-.inf", -math.inf),
    ],
)  # fmt: skip
def test_the_numbers_a_person_writes_are_numbers(text: str, number: float) -> None:
    value = load_yaml_text(f"x: {text}\n")["x"]
    assert isinstance(value, (int, float)) and not isinstance(value, bool)
    assert value == number


@pytest.mark.parametrize("text", ["1e", "e3", "1.2.3", "1e3x", "1-2", "+", ".", "-e1", "1e-"])
def test_text_that_is_no_number_stays_text(text: str) -> None:
    assert load_yaml_text(f"x: {text}\n")["x"] == text


@pytest.mark.parametrize("text", ["1e3", "1E-2", "+.5", ".5", "1.0e3"])
def test_a_text_that_looks_like_a_number_is_written_quoted(text: str) -> None:
    data = {"name": text, "small": 1e-10, "big": 1.5e300}
    assert load_yaml_text(dump_yaml(data)) == data


def _gait_with(tmp_path: Path, old: str, new: str) -> Path:
    text = (SHIPPED / "forward.yaml").read_text()
    assert old in text
    path = tmp_path / "forward.yaml"
    path.write_text(text.replace(old, new))
    return path


def test_a_gait_with_step_delay_1e_1_loads(tmp_path: Path, config) -> None:  # type: ignore[no-untyped-def]
    path = _gait_with(tmp_path, "\nstep_delay: 0.1\n", "\nstep_delay: 1e-1\n")
    assert load_gait(path, config).step_delay == pytest.approx(0.1)


def test_a_config_with_numbers_in_exponent_form_loads(tmp_path: Path) -> None:
    path = tmp_path / "hsagait.yaml"
    path.write_text("step_delay: 1E-1\ntravel_limit: .75\n")
    config = load_config(path)
    assert config.step_delay == pytest.approx(0.1)


def _oversized(path: Path, size: int) -> Path:
    """A gait file of ``size`` bytes: a real gait, then a long list (valid YAML)."""
    head = (SHIPPED / "forward.yaml").read_text() + "extra:\n"
    row = "  - [0.001, 0.002, 3]\n"
    path.write_text(head + row * ((size - len(head)) // len(row) + 1))
    return path


def test_an_oversized_gait_is_refused_at_once_naming_file_size_and_limit(
    tmp_path: Path,
    config,  # type: ignore[no-untyped-def]
) -> None:
    path = _oversized(tmp_path / "big.yaml", 4_600_000)
    started = time.perf_counter()
    with pytest.raises(GaitError) as refused:
        load_gait(path, config)
    assert time.perf_counter() - started < 0.5
    assert str(refused.value) == (
        f"{path}: 4.6 MB, larger than any file hsagait reads as YAML (limit 200 kB); is it the "
        "right file?"
    )


def test_an_oversized_config_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "hsagait.yaml"
    path.write_text("# a comment\n" * (MAX_YAML_BYTES // 12 + 1))
    with pytest.raises(ConfigError, match=r"hsagait\.yaml: 200 kB, larger than any file"):
        load_config(path)


def test_a_file_without_a_size_is_read_up_to_the_limit_only() -> None:
    with pytest.raises(HsagaitError, match=r"/dev/zero: more than 200 kB, larger than any"):
        read_yaml(Path("/dev/zero"), HsagaitError)


def test_a_file_at_the_limit_is_read(tmp_path: Path) -> None:
    path = tmp_path / "limit.yaml"
    line = "# " + "x" * 97 + "\n"
    path.write_text("a: 1\n" + line * ((MAX_YAML_BYTES - 5) // len(line)))
    assert path.stat().st_size <= MAX_YAML_BYTES
    assert read_yaml(path, HsagaitError) == {"a": 1}


def test_play_of_an_oversized_gait_is_one_line(tmp_path: Path) -> None:
    path = _oversized(tmp_path / "big.yaml", 1_000_000)
    one_line_error(run("play", str(path), "--cycles", "1"), r"big\.yaml: 1\.0 MB, larger than")


def test_a_key_set_in_a_file_with_an_unindented_list_keeps_every_other_line() -> None:
    """PyYAML writes a list under a key unindented (`steps:` then `- [...]` lines, as every
    gait file hsagait writes): setting another key keeps every line, comments included,
    instead of writing the document out anew."""
    text = (
        "format: 1\n# units\nsteps:\n- [1.0, 0.0]\n-\n  - 2.0\nvelocity: {mean: [1.0, 2.0]}\n"
        "end: 1\n"
    )
    changed = set_yaml_key(text, "online", {"cycles": 3}, after=("velocity",))
    assert changed == text.replace("end: 1\n", "online: {cycles: 3}\nend: 1\n")
    with pytest.raises(ValueError, match="not a mapping"):
        set_yaml_key("- 1\n- 2\n", "x", 1)


def test_a_config_update_refuses_an_oversized_file_it_would_rewrite(tmp_path: Path) -> None:
    """write_config_file reads the existing file to keep its comments: through the limit too."""
    path = tmp_path / "hsagait.yaml"
    path.write_text("robot: sim\n" + "# a comment\n" * (MAX_YAML_BYTES // 12 + 1))
    before = path.read_bytes()
    with pytest.raises(ConfigError, match=r"hsagait\.yaml: 200 kB, larger than any file"):
        write_config_file(path, {"robot": "sim", "step_delay": 0.2})
    assert path.read_bytes() == before
