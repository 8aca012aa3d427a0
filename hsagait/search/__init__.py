"""The gait search as a library.

- :mod:`~hsagait.search.algorithm`: Algorithm 1 and refinement rounds, pure functions of an
  ``evaluate(pairs)`` callable (no robot, log or screen);
- :mod:`~hsagait.search.settings`: a search's settings, one typed object
  (:class:`SearchSettings`, each default once) and the ones the user gave
  (:class:`RunSettings`); the plan and the log header are derived from it;
- :mod:`~hsagait.search.methods`: the methods by name (the model search and its restarts as
  objects of named parts, Algorithm 1) and the robot-time budget;
  :mod:`~hsagait.search.hints`: the model's first guesses (the searched gaits beside the
  output for its reward, and the robot's mirror images of the others);
- :mod:`~hsagait.search.plan`: what to search (new, refine, resume, the six presets), the
  defaults from the config or gait and every rule a resume must keep, checked before the
  robot moves;
- :mod:`~hsagait.search.log`: the JSON-lines search log as typed records, written and read
  in one place (format 2; format 1 read, and resumed where it still can be);
- :mod:`~hsagait.search.evaluator`: ``evaluate(pairs)`` on a rig (workspace pauses, resume
  from the log) and the final re-measurement;
- :mod:`~hsagait.search.run`: the search on a rig, logged, and the preset loop;
  :mod:`~hsagait.search.publish`: its result written (the gait file, or the better gait
  there kept).

A new search method plugs in beside :func:`~hsagait.search.algorithm.search`: a function of
the same ``evaluate`` callable, chosen in the plan and run by :func:`run_search`.
"""

from hsagait.search.algorithm import (
    RoundEvent,
    RoundResult,
    SearchEvent,
    SearchResult,
    candidate_order,
    evaluations_per_round,
    search,
    tree_search,
)
from hsagait.search.log import SearchLog, read_log
from hsagait.search.plan import SearchPlan, new_plans, refine_plan, resume_plan
from hsagait.search.run import KeptExisting, SearchOutcome, lock_outputs, run_presets, run_search
from hsagait.search.settings import RunSettings, SearchSettings

__all__ = [
    "KeptExisting",
    "RoundEvent",
    "RoundResult",
    "RunSettings",
    "SearchEvent",
    "SearchLog",
    "SearchOutcome",
    "SearchPlan",
    "SearchResult",
    "SearchSettings",
    "candidate_order",
    "evaluations_per_round",
    "lock_outputs",
    "new_plans",
    "read_log",
    "refine_plan",
    "resume_plan",
    "run_presets",
    "run_search",
    "search",
    "tree_search",
]
