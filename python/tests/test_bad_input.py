"""Bad input to the functions that touch files or draw leaves nothing behind
(RELIABILITY.md rows Y…): the error names the problem, no file, folder or
figure appears that was not there before, and what was there is untouched.

The error types and messages of every kind of bad argument are in
``test_errors.py``; these add the wrong destinations and the "nothing left
behind" half."""

import hashlib
import os
import pathlib
from typing import Dict, Tuple

import matplotlib.pyplot as plt
import numpy as np
import pytest

import forcectl
import forcectl.plot


def snapshot(root: pathlib.Path) -> Dict[str, Tuple[str, str]]:
    """Every entry under ``root``: relative path -> (kind, digest of a file)."""
    out: Dict[str, Tuple[str, str]] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames:
            out[os.path.relpath(os.path.join(dirpath, name), root)] = ("dir", "")
        for name in filenames:
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, root)
            if os.path.isfile(path):
                with open(path, "rb") as f:
                    out[rel] = ("file", hashlib.sha256(f.read()).hexdigest())
            else:
                out[rel] = ("other", "")
    return out


@pytest.fixture
def workspace(tmp_path: pathlib.Path) -> pathlib.Path:
    """A folder holding a regular file, an empty folder and a FIFO."""
    (tmp_path / "file.txt").write_text("keep me\n")
    (tmp_path / "folder").mkdir()
    os.mkfifo(tmp_path / "fifo")
    return tmp_path


def test_a_log_writer_on_a_wrong_path_names_it_and_creates_nothing(workspace: pathlib.Path) -> None:
    before = snapshot(workspace)
    for path in (workspace / "folder", workspace / "file.txt" / "run.mcap", workspace / "no" / "such" / "run.mcap"):
        with pytest.raises(forcectl.LogError) as e:
            forcectl.LogWriter(path)
        assert isinstance(e.value, OSError)
        assert (e.value.kind, e.value.path) == ("create", str(path))
        assert str(e.value).startswith(f"cannot create log file {path}: ")
    assert snapshot(workspace) == before


def test_a_log_writer_with_bad_arguments_creates_nothing(tmp_path: pathlib.Path) -> None:
    target = tmp_path / "run.mcap"
    with pytest.raises(TypeError):
        forcectl.LogWriter(target, chunk_bytes="big")  # type: ignore[arg-type]
    with pytest.raises(OverflowError):
        forcectl.LogWriter(target, chunk_bytes=-1)
    with pytest.raises(TypeError):
        forcectl.LogWriter(42)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="unexpected keyword argument 'chunk'"):
        forcectl.LogWriter(target, chunk=10)  # type: ignore[call-arg]
    assert list(tmp_path.iterdir()) == []


def test_a_refused_message_is_not_written_and_the_log_stays_whole(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "run.mcap"
    with forcectl.LogWriter(path) as log:
        log.write_force(0, [1.0])
        with pytest.raises(forcectl.ConfigError, match=r"`measured` = 7 must have at most 6 entries"):
            log.write_force(10_000_000, [0.0] * 7)
        with pytest.raises(forcectl.ConfigError, match=r"`position` = 2 must have 3 entries"):
            log.write_pose(20_000_000, [0.0, 0.0])
        with pytest.raises(ValueError, match=r"`kind` = \"alarm\" must be 'phase', 'fault' or 'message'"):
            log.write_event(30_000_000, "alarm", "x")
        with pytest.raises(TypeError):
            log.write_joints(40_000_000, ["a"])
        log.write_force(50_000_000, [2.0])
    written = path.read_bytes()
    back = forcectl.read_log(path)
    assert not back.truncated
    assert back.counts() == {"/force": 2, "/pose": 0, "/joints": 0, "/controller": 0, "/events": 0}
    assert list(back.force.time_ns) == [0, 50_000_000]
    assert np.array_equal(back.force.measured[:, 0], [1.0, 2.0])
    # After finish nothing more goes in, and the file does not change.
    with pytest.raises(ValueError, match="already finished"):
        log.write_force(60_000_000, [3.0])
    assert path.read_bytes() == written
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]


def test_readers_and_loaders_on_wrong_paths_create_nothing(workspace: pathlib.Path) -> None:
    before = snapshot(workspace)
    for path in (workspace / "folder", workspace / "missing.mcap", workspace / "file.txt" / "x.mcap"):
        with pytest.raises(forcectl.LogError) as e:
            forcectl.read_log(path)
        assert e.value.path == str(path) and str(path) in str(e.value)
    with pytest.raises(forcectl.LogError) as e:
        forcectl.read_log(workspace / "file.txt")
    assert e.value.kind == "read"
    for path in (workspace / "folder", workspace / "missing.toml", workspace / "file.txt" / "x.toml"):
        with pytest.raises(forcectl.ModelError) as m:
            forcectl.load_joint_params(path)
        assert (m.value.kind, m.value.file) == ("io", str(path))
        assert str(m.value).startswith(f"{path}: cannot read:")
    with pytest.raises(forcectl.ModelError) as m:
        forcectl.load_joint_params(workspace / "file.txt")
    assert m.value.kind == "toml" and "file.txt" in str(m.value)
    assert snapshot(workspace) == before


class NotARun:
    """Has a time axis but no force."""

    time = np.linspace(0.0, 1.0, 5)


def test_plots_given_bad_input_leave_no_figure_behind() -> None:
    plt.close("all")
    step = forcectl.step_response(duration=0.2)
    with pytest.raises(AttributeError, match="force"):
        forcectl.plot.force_traces([step, NotARun()])
    with pytest.raises(AttributeError, match="force"):
        forcectl.plot.fixed_vs_adaptive(step, NotARun(), gain={"time": [0.0], "gain": [1.0]})
    with pytest.raises(KeyError):
        forcectl.plot.fixed_vs_adaptive(step, step, gain={"time": [0.0]})
    with pytest.raises(forcectl.ConfigError):
        forcectl.plot.root_locus(zeta=1.5)
    assert plt.get_fignums() == []
    # A figure the caller gave stays the caller's, drawn on or not.
    fig, ax = plt.subplots()
    with pytest.raises(AttributeError):
        forcectl.plot.force_traces([NotARun()], ax=ax)
    assert plt.get_fignums() == [fig.number]
    # And a good call still leaves its figure.
    forcectl.plot.force_traces([step])
    assert len(plt.get_fignums()) == 2
    plt.close("all")
