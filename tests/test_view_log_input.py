"""`hsagait view LOG --save FILE.rrd` reads (and refuses) the log before it opens the
recording: a value that is not a number names its row, an empty pose log is refused, and
neither leaves a recording behind (issue 33 item 20's property test found all three)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli import one_line_error, run


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "t,x,y,theta\n0.0,0.45,0.0,0.0\n1.0,abc,0.0,0.0\n",
            r"bad\.csv row 3: x 'abc' is not a number",
        ),
        ("t,x,y,theta\n", r"bad\.csv: no poses to replay"),
        ("", r"bad\.csv: no poses to replay"),
    ],
)
def test_a_bad_pose_log_is_refused_before_the_recording_opens(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, text: str, message: str
) -> None:
    monkeypatch.chdir(tmp_path)
    Path("bad.csv").write_text(text)
    one_line_error(run("view", "bad.csv", "--save", "x.rrd"), message)
    assert not Path("x.rrd").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.csv"]
