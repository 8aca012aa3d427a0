"""The plot of a search log (``hsagait plot LOG.jsonl``): every evaluation's reward,
coloured by the leg Algorithm 1 was varying or by the method's phase, the best so far, the
gaits evaluated more than once with their mean and spread, where the model's attempts and
race begin, and the chosen pair per leg."""

from __future__ import annotations

import itertools
import json
import statistics
from pathlib import Path

from hsagait.errors import SearchError
from hsagait.figures import PNG, pyplot, save_png
from hsagait.search.log import DoneRecord, SearchLog
from hsagait.search.methods import RACE

COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def default_plot_path(log: Path) -> Path:
    """``logs/search-….jsonl`` -> ``logs/search-….png``."""
    return Path(log).with_suffix(PNG)


def plot_search(log: SearchLog, path: Path) -> Path | None:
    """Draw ``log`` to ``path`` (PNG); return where the previous file was kept."""
    path = Path(path)
    if path.suffix.lower() != PNG:
        raise SearchError(f"{path}: a plot must end in {PNG}")
    evaluations = log.evaluations
    if not evaluations:
        raise SearchError(f"{log.path}: no evaluations to plot yet")
    h = log.header
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9.5, 5.2))
    try:
        by_group: dict[str, tuple[list[int], list[float]]] = {}
        for ev in evaluations:
            group = f"leg {ev.leg}" if ev.phase == "tree" and ev.leg else ev.phase
            xs, ys = by_group.setdefault(group, ([], []))
            xs.append(ev.n)
            ys.append(ev.reward)
        for k, (group, (xs, ys)) in enumerate(by_group.items()):
            ax.plot(xs, ys, ".", color=COLOURS[k % len(COLOURS)], ms=4, label=group)
        best, running = [], -float("inf")
        for ev in evaluations:
            value = ev.best_reward if ev.best_reward is not None else max(running, ev.reward)
            running = max(running, value)
            best.append(value)
        # Algorithm 1 keeps its best single reward; the model method its best gait's mean
        # (the best measured twice once there is one), which can fall as it is measured again
        model = any(ev.phase != "tree" for ev in evaluations)
        label = "best gait's mean so far" if model else "best so far"
        ax.step([ev.n for ev in evaluations], best, "k-", where="post", lw=1.2, label=label)
        starts = [b for a, b in itertools.pairwise(evaluations) if a.round != b.round]
        if model and starts:  # the model's restarts: where each attempt, and the race, begins
            for ev in starts:
                ax.axvline(ev.n - 0.5, color="0.6", ls=":", lw=1)
            for ev in (evaluations[0], *starts):
                where = "race" if ev.phase == RACE else f"attempt {ev.round + 1}"
                ax.text(ev.n, 1.0, f" {where}", transform=ax.get_xaxis_transform(),
                        fontsize=7, va="top", color="0.4")  # fmt: skip
        repeats: dict[str, list[tuple[int, float]]] = {}
        for ev in evaluations:
            repeats.setdefault(json.dumps(ev.pairs, sort_keys=True), []).append((ev.n, ev.reward))
        first = True
        for runs in repeats.values():
            if len(runs) < 2:
                continue
            rewards = [r for _, r in runs]
            ax.errorbar(
                runs[-1][0], statistics.fmean(rewards), yerr=statistics.stdev(rewards),
                fmt="s", color="0.3", ms=5, capsize=3,
                label="gaits measured again: mean ± sd" if first else None,
            )  # fmt: skip
            first = False
        done = next((r for r in log.records if isinstance(r, DoneRecord)), None)
        chosen = done.pairs if done is not None else evaluations[-1].best_pairs
        if chosen:
            text = "\n".join(f"{leg}: {a} > {b}" for leg, (a, b) in chosen.items())
            title = "chosen" if done is not None else "best so far"
            ax.text(
                1.02, 0.02, f"{title}\n{text}", transform=ax.transAxes, fontsize=8,
                va="bottom", family="monospace",
            )  # fmt: skip
        ax.set_xlabel("evaluation")
        ax.set_ylabel(f"reward ({h.reward.name})")
        ax.set_title(
            f"{h.command} {h.reward.describe()}, method {h.method}: {len(evaluations)} "
            f"evaluations of {h.cycles} cycle(s) at {h.step_delay:g} s/step",
            fontsize=10,
        )
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        return save_png(fig, path, SearchError)
    finally:
        plt.close(fig)
