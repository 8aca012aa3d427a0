"""The shipped gait library (package data, read only) and the user's gaits folder in front of
it (hsagait/library.py): lookup, override, copies on write, and the README in a fresh clone."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

from hsagait.config import RobotConfig, load_config
from hsagait.errors import GaitError
from hsagait.gait import gait_files, load_gait, save_gait
from hsagait.library import (
    Located,
    is_shipped,
    library_files,
    locate,
    shipped_folder,
    shipped_gait,
    take,
    user_copy,
)
from hsagait.reward import PRESETS
from tests.cli import one_line_error, run
from tests.conftest import REPO, SHIPPED

QUICK = ("--budget", "6", "--cycles", "1", "--measure-cycles", "1", "--measure-repeats", "1")


def _shipped_bytes() -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in SHIPPED.glob("*.yaml")}


def test_the_shipped_library_is_package_data_found_through_importlib_resources(
    config: RobotConfig,
) -> None:
    assert shipped_folder() == Path(str(resources.files("hsagait") / "data" / "gaits"))
    names = {p.stem for p in gait_files(shipped_folder())}
    assert {*PRESETS, "handcrafted"} <= names
    assert len([n for n in names if "-robust" in n]) == 16
    for name in names:
        path = shipped_gait(name)
        assert path is not None and is_shipped(path)
        gait = load_gait(path, config, online=False)
        # The search logs are not shipped: no gait names one.
        assert "log" not in gait.provenance and gait.online is None
    assert shipped_gait("nope") is None
    assert not is_shipped(REPO / "gaits" / "forward.yaml")


def test_a_users_gait_replaces_the_shipped_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, config: RobotConfig
) -> None:
    monkeypatch.chdir(tmp_path)
    # a fresh folder: the shipped gait, by path in the gaits folder or by name
    for named in (Path("gaits/forward.yaml"), Path("forward")):
        found = locate(named, config)
        assert found == Located(SHIPPED / "forward.yaml", Path("gaits/forward.yaml"))
        assert found.shipped
    files, line = library_files(Path("gaits"), config, ("forward", "left"))
    assert files == {"forward": SHIPPED / "forward.yaml", "left": SHIPPED / "left.yaml"}
    assert line == f"gaits lacks all: using the shipped library's ({SHIPPED})"
    # the user's own gait wins
    own = load_gait(SHIPPED / "left.yaml", config).with_(name="forward")
    (tmp_path / "gaits").mkdir()
    save_gait(own, tmp_path / "gaits" / "forward.yaml")
    for named in (Path("gaits/forward.yaml"), Path("forward")):
        assert locate(named, config) == Located(
            Path("gaits/forward.yaml"), Path("gaits/forward.yaml")
        )
    files, line = library_files(Path("gaits"), config, ("forward", "left"))
    assert files == {"forward": Path("gaits/forward.yaml"), "left": SHIPPED / "left.yaml"}
    assert line == f"gaits lacks left: using the shipped library's ({SHIPPED})"
    # another folder is read as it is; so is a file of another folder
    assert library_files(Path("other"), config, ("left",)) == (
        {"left": Path("other/left.yaml")},
        None,
    )
    assert not locate(Path("other/left.yaml"), config).shipped
    # the configured gaits folder is the one that falls back
    (tmp_path / "hsagait.yaml").write_text("files:\n  gaits_dir: mine\n")
    configured = load_config()
    assert configured.files.gaits_dir == Path("mine")
    assert configured.files.logs_dir == Path("logs")
    assert locate(Path("mine/forward.yaml"), configured).shipped
    assert not locate(Path("gaits/forward.yaml"), configured).shipped


def test_a_shipped_gait_is_copied_before_it_is_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, config: RobotConfig
) -> None:
    monkeypatch.chdir(tmp_path)
    before = _shipped_bytes()
    found = locate(Path("handcrafted"), config)
    assert take(found, config, write=False) == (found.path, [found.note()])
    assert not (tmp_path / "gaits").exists()
    path, lines = take(found, config, write=True)
    assert path == Path("gaits/handcrafted.yaml")
    assert lines == ["gaits/handcrafted.yaml: copied from the shipped library (folder gaits "
                     "created); written there"]  # fmt: skip
    assert path.read_bytes() == before["handcrafted.yaml"]
    assert not locate(Path("handcrafted"), config).shipped  # the copy from now on
    # a shipped file named by its path, whose copy exists: refused, neither overwritten
    explicit = locate(SHIPPED / "handcrafted.yaml", config)
    assert explicit.shipped
    with pytest.raises(GaitError, match=r"read only, and its copy gaits/handcrafted.yaml exists"):
        user_copy(explicit, config)
    assert _shipped_bytes() == before


def test_play_of_a_shipped_gait_writes_its_copy_and_leaves_the_package_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    before = _shipped_bytes()
    watched = run("play", "gaits/handcrafted.yaml", "--cycles", "2", "--ignore-online")
    assert watched.exit_code == 0, watched.output
    assert f"using the shipped gait {SHIPPED / 'handcrafted.yaml'}" in watched.stderr
    assert not (tmp_path / "gaits").exists()  # nothing to write: no copy
    result = run("play", "gaits/handcrafted.yaml", "--cycles", "2")
    assert result.exit_code == 0, result.output
    assert "gaits/handcrafted.yaml: copied from the shipped library" in result.stderr
    copy = load_gait(tmp_path / "gaits" / "handcrafted.yaml", load_config(search_cwd=False))
    assert copy.online is not None and copy.online.interleaved is not None
    walked = copy.online.interleaved.cycles
    again = run("play", "handcrafted", "--cycles", "2")  # by name: the copy now
    assert again.exit_code == 0, again.output
    assert "shipped" not in again.stderr
    copy = load_gait(tmp_path / "gaits" / "handcrafted.yaml", load_config(search_cwd=False))
    assert copy.online is not None and copy.online.interleaved is not None
    assert copy.online.interleaved.cycles > walked
    assert _shipped_bytes() == before
    refused = run("play", str(SHIPPED / "handcrafted.yaml"))  # the package file by its path
    assert refused.exit_code == 1
    assert "read only, and its copy gaits/handcrafted.yaml exists already" in refused.stderr


def test_measure_stores_into_the_copy_and_the_listing_says_what_is_shipped(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    before = _shipped_bytes()
    listed = run("gaits")
    assert listed.exit_code == 0, listed.output
    assert f"gaits holds no gait yet: listing the shipped library's ({SHIPPED})" in listed.stderr
    assert "│ turn-right-robust3 " in listed.stdout
    result = run("measure", "gaits/left.yaml", "-n", "2", "-r", "2")
    assert result.exit_code == 0, result.output
    assert "gaits/left.yaml: copied from the shipped library" in result.stderr
    assert "stored in gaits/left.yaml" in result.stdout
    listed = run("gaits")
    assert "gaits holds 1 gait(s), listed first; the 22 after them are" in listed.stderr
    assert _shipped_bytes() == before


def test_search_writes_the_configured_folders(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "hsagait.yaml").write_text("files:\n  gaits_dir: my/gaits\n  logs_dir: my/logs\n")
    result = run("search", "--reward", "forward", *QUICK)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "my" / "gaits" / "forward.yaml").is_file()
    assert len(list((tmp_path / "my" / "logs").glob("search-forward-*.jsonl"))) == 1
    assert not (tmp_path / "gaits").exists() and not (tmp_path / "logs").exists()


def test_refine_of_a_shipped_gait_refines_its_copy(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    before = _shipped_bytes()
    # refused before anything is copied: no folder, no copy
    one_line_error(run("refine", "gaits/handcrafted.yaml", *QUICK), r"raw steps")
    assert not (tmp_path / "gaits").exists()
    result = run("refine", "gaits/forward-robust.yaml", *QUICK)
    assert result.exit_code == 0, result.output
    assert "gaits/forward-robust.yaml: copied from the shipped library" in result.stderr
    assert (tmp_path / "gaits" / "forward-robust.yaml").read_bytes() != before[
        "forward-robust.yaml"
    ]
    assert _shipped_bytes() == before


@pytest.mark.slow
def test_readme_quick_start_in_a_fresh_clone_leaves_the_checkout_clean(tmp_path: Path) -> None:
    """README's quick start, `hsagait search --reward forward`, then the first line of its
    session, `hsagait play gaits/handcrafted.yaml`, in a fresh clone of this repository: they
    write the user's gaits and logs, which git does not track, and nothing else (git status
    stays empty). The quick start's `pip install -e .` needs the network, which a test does
    not have: the clone's code is run through PYTHONPATH instead (the committed state, as a
    clone has it)."""
    if not (REPO / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout: nothing to clone")
    clone = tmp_path / "clone"
    subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True, timeout=60)
    script = Path(sys.executable).with_name("hsagait")
    command = [str(script)] if script.is_file() else [sys.executable, "-m", "hsagait"]
    env = {**os.environ, "PYTHONPATH": str(clone), "COLUMNS": "200"}

    def hsagait(*args: str) -> subprocess.CompletedProcess[str]:
        done = subprocess.run(
            [*command, *args], cwd=clone, env=env, capture_output=True, text=True, timeout=120
        )
        assert done.returncode == 0, done.stdout + done.stderr
        return done

    hsagait("search", "--reward", "forward")
    assert (clone / "gaits" / "forward.yaml").is_file()
    (log,) = (clone / "logs").glob("search-forward-*.jsonl")
    # the clone's own code and shipped library gave the hints
    header = json.loads(log.read_text().splitlines()[0])
    assert f"{clone}/hsagait/data/gaits/forward-robust.yaml" in header["hint_sources"]
    played = hsagait("play", "gaits/handcrafted.yaml")
    assert "gaits/handcrafted.yaml: copied from the shipped library" in played.stderr
    assert (clone / "gaits" / "handcrafted.yaml").is_file()
    status = subprocess.run(
        ["git", "status", "--porcelain"], cwd=clone, capture_output=True, text=True, check=True
    )
    assert status.stdout == ""
