"""`hsagait play` of a gait whose folder cannot be written (issue 33.8): it says what could
not be written, plays all the same, says the run's online data was not stored and why, and
exits 0 (it exited 1, without a word about --ignore-online)."""

from __future__ import annotations

import errno
import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.cli import run
from tests.trace.fakerig import fake_command_rigs


@pytest.fixture
def read_only(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[Path]]:
    """Folders appended to the list are read only (chmod 555; for root, which writes through
    the mode bits, creating a file or folder in them fails as the kernel fails it for a user)."""
    folders: list[Path] = []

    def inside(path: object) -> bool:
        target = Path(os.fsdecode(path)).absolute()  # type: ignore[arg-type]
        return any(target.parent == f.absolute() for f in folders)

    real_open, real_mkdir = os.open, os.mkdir

    def guarded_open(path, flags, *args, **kwargs):  # type: ignore[no-untyped-def]
        if flags & os.O_CREAT and inside(path):
            raise PermissionError(errno.EACCES, "Permission denied", os.fsdecode(path))
        return real_open(path, flags, *args, **kwargs)

    def guarded_mkdir(path, *args, **kwargs):  # type: ignore[no-untyped-def]
        if inside(path):
            raise PermissionError(errno.EACCES, "Permission denied", os.fsdecode(path))
        return real_mkdir(path, *args, **kwargs)

    if os.geteuid() == 0:
        monkeypatch.setattr(os, "open", guarded_open)
        monkeypatch.setattr(os, "mkdir", guarded_mkdir)
    yield folders
    for folder in folders:
        folder.chmod(0o755)


def test_play_in_a_read_only_gait_folder_plays_and_says_what_was_not_stored(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, read_only: list[Path]
) -> None:
    fake_command_rigs(monkeypatch, tmp_path)
    folder = tmp_path / "gaits"
    before = (folder / "forward.yaml").read_bytes()
    folder.chmod(0o555)
    read_only.append(folder)
    result = run("play", "gaits/forward.yaml", "--cycles", "3")
    assert result.exit_code == 0, result.output
    lines = result.stderr.splitlines()
    warned = [ln for ln in lines if ln.startswith("warning: gaits/forward.yaml")]
    assert len(warned) == 1 and "folder gaits is not writable" in warned[0], result.stderr
    assert "playing forward all the same" in warned[0] and "--ignore-online" in warned[0]
    assert any(
        ln.startswith("online data of this run not stored: gaits/forward.yaml: folder gaits")
        for ln in lines
    ), result.stderr
    assert "error" not in result.stderr and "Traceback" not in result.output
    assert "forward: 3 cycles" in result.stdout  # the velocity table
    assert (folder / "forward.yaml").read_bytes() == before
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        p.name for p in folder.iterdir() if not p.name.startswith(".")
    )  # no lock or temp file left


def test_play_of_a_shipped_gait_whose_copy_cannot_be_made_plays_it(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """The gaits folder cannot be created (nobody, root included, creates one in /proc): the
    shipped gait is played as it is."""
    fake_command_rigs(monkeypatch, tmp_path)
    (tmp_path / "ro.yaml").write_text("files:\n  gaits_dir: /proc/hsagait-gaits\n")
    result = run("--config", "ro.yaml", "play", "forward", "--cycles", "3")
    assert result.exit_code == 0, result.output
    assert result.stderr.startswith(
        "warning: /proc/hsagait-gaits/forward.yaml: folder /proc is not writable"
    ), result.stderr
    assert "online data of this run not stored" in result.stderr
    assert "forward: 3 cycles" in result.stdout


def test_measure_of_a_shipped_gait_whose_copy_cannot_be_made_says_how_before_moving(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    rigs = fake_command_rigs(monkeypatch, tmp_path)
    (tmp_path / "ro.yaml").write_text("files:\n  gaits_dir: /proc/hsagait-gaits\n")
    result = run("--config", "ro.yaml", "measure", "forward", "-n", "2", "-r", "2")
    assert result.exit_code == 1, result.output
    assert "folder /proc is not writable" in result.stderr
    assert "nothing was measured (to measure without storing, use --no-store)" in result.stderr
    assert not rigs  # refused before a rig was built
