"""Where `hsagait trace` and `hsagait goto` write their pose log and plot (beside the other run
outputs, in config files.logs_dir, and said), and how the plot is titled (issue 33)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli import run
from tests.trace.fakerig import CLEAN, fake_command_rigs

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def fake(monkeypatch: pytest.MonkeyPatch, tmp_path: Path):  # type: ignore[no-untyped-def]
    return fake_command_rigs(monkeypatch, tmp_path, dict(CLEAN, forward=(0.002, 0.0004, 0.002)))


def test_trace_writes_beside_the_other_run_outputs(fake, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    result = run("trace", "letter", "N", "--size", "0.2")
    assert result.exit_code == 0, result.output
    assert not list(tmp_path.glob("trace-*")), "nothing in the working folder"
    assert (tmp_path / "logs" / "trace-N.csv").is_file()
    assert (tmp_path / "logs" / "trace-N.png").read_bytes().startswith(PNG)
    assert (
        "pose log: logs/trace-N.csv" in result.stdout and "plot: logs/trace-N.png" in result.stdout
    )
    assert "created folder logs" in result.stderr


def test_the_logs_folder_is_the_configs(fake, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "lab.yaml").write_text("files:\n  logs_dir: runs/today\n")
    result = run("--config", "lab.yaml", "goto", "0.51", "0.04", "--gaits", "gaits")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "runs" / "today" / "goto.csv").is_file()
    assert (tmp_path / "runs" / "today" / "goto.png").is_file()
    assert not (tmp_path / "goto.csv").exists() and not (tmp_path / "logs").exists()
    assert "pose log: runs/today/goto.csv" in result.stdout
    given = run("trace", "letter", "N", "--size", "0.2", "--log", "mine.csv", "--plot", "m.png")
    assert given.exit_code == 0, given.output
    assert (tmp_path / "mine.csv").is_file() and (tmp_path / "m.png").is_file()


def test_the_goto_plot_is_titled_once(
    fake, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:  # type: ignore[no-untyped-def]
    from hsagait.cli import trace as cli_trace

    titles: list[str] = []
    real = cli_trace.plot_trace

    def plot(*args, **kwargs):  # type: ignore[no-untyped-def]
        titles.append(args[3])
        return real(*args, **kwargs)

    monkeypatch.setattr(cli_trace, "plot_trace", plot)
    assert run("goto", "0.51", "0.04", "--gaits", "gaits").exit_code == 0
    assert run("trace", "letter", "N", "--size", "0.2").exit_code == 0
    assert titles[0].startswith("goto: "), titles[0]
    assert titles[1].startswith("N, closed loop"), titles[1]


def test_a_refused_output_leaves_no_folder_behind(fake, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    result = run("trace", "letter", "N", "--size", "0.2", "--plot", "v.txt")
    assert result.exit_code == 1 and "must end in .png" in result.stderr
    assert not (tmp_path / "logs").exists() and "created folder" not in result.stderr
    (tmp_path / "far.csv").write_text("0,0\n2,0\n")
    assert run("trace", "path", "far.csv", "--place", "center").exit_code == 1
    assert not (tmp_path / "logs").exists()


def test_the_trace_plot_legend_is_not_clipped(fake, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from tests.test_figures import clipped_edges

    assert run("trace", "letter", "N", "--size", "0.2").exit_code == 0
    assert clipped_edges((tmp_path / "logs" / "trace-N.png").read_bytes()) == []
