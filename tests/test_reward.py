"""Reward: the paper's six presets, custom coefficients, refusals."""

from __future__ import annotations

from pathlib import Path

import pytest

from hsagait.errors import SearchError
from hsagait.reward import PRESETS, Reward, preset, resolve_reward, reward_from_dict


def test_presets_are_the_papers_table() -> None:
    table = {
        "forward": (1, 0, 0, 0, -0.1, -0.1),
        "backward": (-1, 0, 0, 0, -0.1, -0.1),
        "left": (0, 1, 0, -0.1, 0, -0.1),
        "right": (0, -1, 0, -0.1, 0, -0.1),
        "turn-left": (0, 0, 1, -0.1, -0.1, 0),
        "turn-right": (0, 0, -1, -0.1, -0.1, 0),
    }
    assert tuple(table) == PRESETS
    for name, row in table.items():
        assert tuple(preset(name).coefficients.values()) == row


def test_value_is_the_reward_formula() -> None:
    r = Reward("x", a=1, b=2, c=3, d=-0.5, e=-0.25, f=-0.125)
    vx, vy, vth = 0.2, -0.1, 0.05
    expected = 0.2 + 2 * -0.1 + 3 * 0.05 - 0.5 * 0.2 - 0.25 * 0.1 - 0.125 * 0.05
    assert r.value(vx, vy, vth) == pytest.approx(expected)
    # SI velocities are converted to body lengths (0.15 m) per cycle; theta stays radians.
    assert preset("forward").of_velocity((0.015, 0.0015, 0.02), 0.15) == pytest.approx(
        0.1 - 0.1 * 0.01 - 0.1 * 0.02
    )


def test_rotation_presets_are_detected() -> None:
    assert [preset(p).rotation for p in PRESETS] == [False, False, False, False, True, True]


def test_unknown_preset_suggests() -> None:
    with pytest.raises(SearchError, match="unknown preset 'fowrard' \\(did you mean 'forward'"):
        preset("fowrard")


def test_coef_text_custom_and_over_a_preset() -> None:
    r = resolve_reward(None, "a=1, e=-0.1")
    assert r.name == "custom"
    assert r.coefficients == {"a": 1, "b": 0, "c": 0, "d": 0, "e": -0.1, "f": 0}
    r = resolve_reward("forward", "e=-0.3")
    assert r.coefficients == {"a": 1, "b": 0, "c": 0, "d": 0, "e": -0.3, "f": -0.1}
    assert r.name == "forward+custom"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("a=1,g=2", "unknown coefficient 'g'.*allowed: a, b, c, d, e, f"),
        ("a=1,e", "malformed 'e'; expected name=value with names a, b, c, d, e, f"),
        ("a=one", "malformed 'a=one': 'one' is not a number"),
        ("=3", "malformed '=3'"),
        ("a=inf", "must be a finite number"),
    ],
)
def test_malformed_coef_is_refused(text: str, message: str) -> None:
    with pytest.raises(SearchError, match=message):
        resolve_reward(None, text)


def test_coef_yaml_file(tmp_path: Path) -> None:
    flat = tmp_path / "flat.yaml"
    flat.write_text("a: 2\nf: -0.5\n")
    assert resolve_reward(None, str(flat)).coefficients["a"] == 2
    nested = tmp_path / "nested.yaml"
    nested.write_text("preset: sprint\ncoefficients: {a: 3, e: -1}\n")
    r = resolve_reward(None, str(nested))
    assert (r.name, r.a, r.e) == ("sprint", 3, -1)
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: 1\nz: 2\n")
    with pytest.raises(SearchError, match="unknown coefficient 'z'"):
        resolve_reward(None, str(bad))
    with pytest.raises(SearchError, match="file not found"):
        resolve_reward(None, str(tmp_path / "missing.yaml"))


def test_no_reward_at_all_is_refused() -> None:
    with pytest.raises(SearchError, match="no reward given"):
        resolve_reward(None, None)


def test_round_trip_through_dict() -> None:
    r = preset("turn-right")
    back = reward_from_dict(r.to_dict(), "x")
    assert back == r and back.same_as(r)
    with pytest.raises(SearchError, match="field 'reward'"):
        reward_from_dict({"preset": "x"}, "gait.yaml")


def test_a_coefficient_given_twice_is_refused() -> None:
    with pytest.raises(SearchError, match=r"coefficient 'a' given twice in 'a=1,a=2'"):
        resolve_reward(None, "a=1,a=2")
    with pytest.raises(SearchError, match=r"coefficient 'e' given twice"):
        resolve_reward("forward", "e=-0.2, e=-0.3")


def test_coefficients_print_compactly() -> None:
    assert preset("forward").compact == "a=1 e=-0.1 f=-0.1"
    assert preset("turn-right").describe() == "'turn-right' (c=-1 d=-0.1 e=-0.1)"
    assert Reward("custom").compact == "all zero"
