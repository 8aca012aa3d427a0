"""The options `hsagait search` and `hsagait refine` share (help texts and defaults)."""

from __future__ import annotations

import typer

from hsagait.reward import PRESETS
from hsagait.search.settings import default_of

REWARD_OPTION = typer.Option(
    None,
    "--reward",
    "-r",
    help=f"Reward preset: {', '.join(PRESETS)}, or 'all' (the six in turn).",
)
COEF_OPTION = typer.Option(
    None,
    "--coef",
    help="Custom coefficients 'a=1,e=-0.1' (overriding --reward's) or a YAML file of a..f.",
)
ROUNDS_OPTION = typer.Option(
    None,
    "--rounds",
    help="Robot time in rounds of Algorithm 1 (196 evaluations each): --method paper chains "
    f"refinement rounds; the model runs one search per round and races the results (default: "
    f"{default_of('rounds')}).",
)
CYCLES_OPTION = typer.Option(
    None,
    "--cycles",
    help="Gait cycles per evaluation (default: config search.cycles_rotation for turn "
    "presets, search.cycles_translation otherwise).",
)
SETTLE_OPTION = typer.Option(
    None, "--settle", help="Seconds to wait before each pose measurement (default: config)."
)
LOG_OPTION = typer.Option(None, "--log", help="Search log to write (default: logs/...jsonl).")
GAITS_DIR_OPTION = typer.Option(
    None, "--gaits-dir", help="Folder for gait files (default: config files.gaits_dir, gaits)."
)
LOGS_DIR_OPTION = typer.Option(
    None, "--logs-dir", help="Folder for default log names (default: config files.logs_dir, logs)."
)
MEASURE_CYCLES_OPTION = typer.Option(
    None,
    "--measure-cycles",
    help="Cycles per run when re-measuring the final gait (default: "
    f"{default_of('measure_cycles')}).",
)
MEASURE_REPEATS_OPTION = typer.Option(
    None,
    "--measure-repeats",
    help=f"Runs when re-measuring the final gait (default: {default_of('measure_repeats')}).",
)
REPLACE = "Write the new gait even over a better one (same reward) already there (else kept)."
REPLACE_OPTION = typer.Option(False, "--replace", help=REPLACE)
METHOD_OPTION = typer.Option(
    None,
    "--method",
    help="model (default): a model of the reward proposes gaits for half the budget, then "
    "the best is refined one leg step at a time; paper: Algorithm 1 exactly.",
)
METHOD_SEED_OPTION = typer.Option(
    None, "--method-seed", help=f"The model's random seed (default: {default_of('method_seed')})."
)
BUDGET_OPTION = typer.Option(
    None,
    "--budget",
    help="Robot time of the search: evaluations (196) or seconds of motion (176s, 3m); "
    "the model stops sooner once settled (default: --rounds x 196 evaluations, as "
    "Algorithm 1).",
)
