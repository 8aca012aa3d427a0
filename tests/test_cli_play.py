from __future__ import annotations

import pytest
import yaml

from hsagait import __version__
from tests.cli import one_line_error, run
from tests.conftest import SHIPPED


def test_version_and_help():
    assert run("--version").stdout.strip() == f"hsagait {__version__}"
    result = run("--help")
    assert result.exit_code == 0
    for command in ("play", "gaits"):
        assert command in result.stdout
    assert run("play", "--help").exit_code == 0


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (("play", "missing.yaml"), r"missing.yaml: file not found"),
        (("play", "GAIT", "--cycles", "0"), r"--cycles: value 0 must be a whole number >= 1"),
        (
            ("play", "GAIT", "--step-delay", "-0.1"),
            r"--step-delay: value -0.1 s is outside \[0.005, 10\]",
        ),
        (("play", "GAIT", "--step-delay", "inf"), r"--step-delay: value inf s is outside"),
        (("play", "GAIT", "--step-delay", "nan"), r"--step-delay: value nan s is outside"),
        (("play", "GAIT", "--seed", "-1"), r"--seed: value -1 is outside \[0, 1000000\]"),
        (("play", "GAIT", "--seed", "300000000"), r"--seed: value 300000000 is outside"),
        (("play", "GAIT", "--robot", "robo"), r"--robot: unknown robot 'robo'; allowed"),
        (("play", "GAIT", "--robot", "hsabt"), r"did you mean 'hsabot'"),
        (("--config", "nope.yaml", "play", "GAIT"), r"nope.yaml: file not found"),
        (("gaits", "no-such-folder"), r"no-such-folder: not a folder"),
    ],
)
def test_bad_input_gives_one_line(repo, tmp_path, monkeypatch, args, pattern):
    monkeypatch.chdir(tmp_path)
    gait = str(SHIPPED / "handcrafted.yaml")
    one_line_error(run(*[gait if a == "GAIT" else a for a in args]), pattern)


def test_bad_gait_file_names_the_field(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump({"format": 1, "steps": [[0.5] * 15]}))
    one_line_error(run("play", "bad.yaml"), r"bad.yaml: field 'steps\[0\]': expected 16 servo")


def test_gaits_lists_the_library(repo, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run("gaits", str(SHIPPED))
    assert result.exit_code == 0, result.output
    assert "handcrafted" in result.stdout
    assert "raw 11" in result.stdout
    (tmp_path / "empty").mkdir()
    assert "no gait files" in run("gaits", "empty").stdout


def test_python_dash_m_runs_the_cli():
    import subprocess
    import sys

    result = subprocess.run(
        [sys.executable, "-m", "hsagait", "--version"], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0 and result.stdout.strip() == f"hsagait {__version__}"


def test_play_on_the_simulator_prints_a_velocity_table(repo_gaits, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "hsagait.yaml").write_text("sim: {pose: truth, seed: 1}\n")
    result = run("play", str(repo_gaits / "handcrafted.yaml"), "--cycles", "2")
    assert result.exit_code == 0, result.output
    assert "handcrafted: 2 cycles at 0.1 s/step on sim" in result.stdout
    row = next(ln for ln in result.stdout.splitlines() if ln.startswith("│ handcrafted"))
    x_bl, _, _, x_mm, _ = (float(c) for c in row.strip("│ ").split("│")[1:6])
    # The hand-crafted gait walks forward on the simulated robot, at mm/s.
    assert x_bl > 0 and 0.3 < x_mm < 30
    assert x_mm == pytest.approx(1000 * x_bl * 0.15 / (11 * 0.1), rel=0.02)


def test_sigterm_unwinds_like_ctrl_c(repo_gaits, tmp_path):
    """SIGTERM during a run ends it through the normal clean-up path (servos parked)."""
    import signal
    import subprocess
    import sys

    (tmp_path / "hsagait.yaml").write_text("sim: {pose: truth, realtime: true}\n")
    proc = subprocess.Popen(
        [sys.executable, "-m", "hsagait", "play", str(repo_gaits / "handcrafted.yaml")],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stderr is not None
    started = proc.stderr.readline()  # printed once the rig is up and the gait starts
    assert started.startswith("playing handcrafted: 10 cycles"), started
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=20)
    assert proc.returncode == 143, err
    assert "Traceback" not in err
    assert "interrupted by SIGTERM: stopped, robot left safe" in err


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (("--bogus",), r"No such option: --bogus .*\(see 'hsagait --help'\)"),
        (("play",), r"Missing argument 'gait_file'.*\(see 'hsagait play --help'\)"),
        (("play", "g.yaml", "--cycles", "x"), r"Invalid value for '--cycles'"),
        (("nosuch",), r"No such command 'nosuch'"),
    ],
)
def test_usage_errors_are_one_line_too(args, pattern):
    one_line_error(run(*args), pattern, exit_code=2)


def test_simulator_note_only_when_nothing_chose_the_robot(repo_gaits, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    gait = str(repo_gaits / "handcrafted.yaml")
    default = run("play", gait, "--cycles", "1")
    assert default.exit_code == 0 and "note: no robot configured" in default.stderr
    chosen = run("play", gait, "--cycles", "1", "--robot", "sim")
    assert chosen.exit_code == 0 and "note:" not in chosen.stderr


def test_gaits_lists_the_good_files_and_names_the_broken_one(repo, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "handcrafted.yaml").write_text((SHIPPED / "handcrafted.yaml").read_text())
    (tmp_path / "lib" / "broken.yaml").write_text("format: 1\nsteps: [[0.5]]\n")
    result = run("gaits", "lib")
    assert result.exit_code == 1
    assert "handcrafted" in result.stdout and "INVALID" in result.stdout
    assert result.stderr.strip().startswith("error: lib/broken.yaml: field 'steps[0]'")
