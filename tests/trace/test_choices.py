"""The names a trace picks from are str enums: the same string everywhere they show."""

from __future__ import annotations

import pytest

from hsagait.errors import TraceError
from hsagait.trace.controllers import CONTROLLERS, Controller, check_controller
from hsagait.trace.openloop import PLANS, Plan, open_loop_gaits
from hsagait.trace.paths import PLACEMENTS, Placement, check_placement


def test_a_choice_is_its_name() -> None:
    assert f"{Controller.PAPER}" == str(Controller.PAPER) == "paper" == Controller.PAPER
    assert CONTROLLERS == ("predictive", "threshold", "paper")
    assert PLANS == ("primary", "model", "aimed") and PLACEMENTS == ("center", "robot", "table")
    assert check_controller("threshold") is Controller.THRESHOLD
    assert check_placement("robot") is Placement.ROBOT


def test_an_unknown_choice_is_one_line_naming_the_allowed() -> None:
    with pytest.raises(TraceError) as info:
        check_controller("predictiv")
    assert info.value.render({"controller": "--controller"}) == (
        "--controller: unknown controller 'predictiv' (did you mean 'predictive'?); "
        "allowed: 'predictive', 'threshold' or 'paper'"
    )
    with pytest.raises(TraceError, match=r"^plan: unknown plan 'blind'; allowed: 'primary'"):
        Plan.parse("blind", "plan", TraceError)


def test_the_model_plan_needs_all_six_gaits() -> None:
    assert len(open_loop_gaits("model")) == 6
    assert open_loop_gaits("aimed") == open_loop_gaits("primary") != open_loop_gaits("model")
