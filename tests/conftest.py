from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

# Fixed terminal width for rich tables in CLI tests (read when hsagait.cli is first imported).
os.environ.setdefault("HSAGAIT_WIDTH", "200")

from hsagait.config import RobotConfig, load_config
from hsagait.library import shipped_folder

REPO = Path(__file__).resolve().parents[1]
SHIPPED = shipped_folder()  # the shipped gait library (package data)


@pytest.fixture(scope="session")
def config() -> RobotConfig:
    """The packaged default config (never a ./hsagait.yaml of the developer's)."""
    return load_config(search_cwd=False)


@pytest.fixture
def repo() -> Path:
    """The repository root (for firmware/ and the checkout's own files)."""
    return REPO


@pytest.fixture
def repo_gaits(tmp_path: Path) -> Path:
    """A copy of the shipped gait library in the test's own folder (a command that plays a
    gait there writes its online estimate there)."""
    folder = tmp_path / "repo-gaits"
    folder.mkdir()
    for path in sorted(SHIPPED.glob("*.yaml")):
        (folder / path.name).write_bytes(path.read_bytes())
    return folder


@pytest.fixture(scope="session", autouse=True)
def _repository_gaits_untouched() -> Iterator[None]:
    """No test may change the shipped gait library or the checkout's gaits/ (a command run
    on them would update the gaits' online estimates): compared before and after each
    worker's tests."""
    folders = (SHIPPED, REPO / "gaits")

    def files() -> dict[Path, bytes]:
        return {p: p.read_bytes() for f in folders for p in f.iterdir() if p.is_file()}

    before = files()
    yield
    after = files()
    changed = sorted(str(n) for n in before.keys() | after.keys() if before.get(n) != after.get(n))
    assert not changed, f"tests changed the shipped library or the checkout's gaits/: {changed}"


@pytest.fixture(scope="session")
def device_binary(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The host build of the firmware core + fake PCA9685, with ASan and UBSan (the servo link
    tests and the virtual robot's)."""
    from hsagait.hardware.virtual import build_virtual_device

    return build_virtual_device(tmp_path_factory.mktemp("virtual-servo"), sanitize=True)
