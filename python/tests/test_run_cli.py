"""``forcectl run`` writes a log the official ``mcap`` package reads (with the
checks of crates/forcectl-log/tests/read_with_mcap.py), with the message
counts the run's summary prints, and forcectl.read_log reads the same.

Runs the ``forcectl`` binary of the Cargo build (``FORCECTL_BIN``, which
``scripts/test`` sets to the binary its ``cargo test`` built; else the newer
of ``target/release/forcectl`` and ``target/debug/forcectl``); skipped when
none is built."""

import importlib.util
import os
import pathlib
import subprocess
from typing import Dict, Optional

import pytest

import forcectl

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary() -> Optional[pathlib.Path]:
    env = os.environ.get("FORCECTL_BIN")
    if env:
        return pathlib.Path(env)
    built = [p for p in (ROOT / "target" / b / "forcectl" for b in ("release", "debug")) if p.is_file()]
    return max(built, key=lambda p: p.stat().st_mtime, default=None)


def _mcap_checker():  # type: ignore[no-untyped-def]
    path = ROOT / "crates" / "forcectl-log" / "tests" / "read_with_mcap.py"
    spec = importlib.util.spec_from_file_location("read_with_mcap", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _summary_counts(stdout: str) -> Dict[str, int]:
    line = next(line for line in stdout.splitlines() if line.strip().startswith("log "))
    counts, dropped = line.split(": ", 1)[1].split("; dropped ")
    assert dropped.strip() == "0", line
    return {topic: int(n) for topic, n in (c.split(" ") for c in counts.split(", "))}


def test_forcectl_run_log_reads_with_the_mcap_package(tmp_path: pathlib.Path) -> None:
    binary = _binary()
    if binary is None:
        pytest.skip("no forcectl binary built (cargo build -p forcectl-cli)")
    path = tmp_path / "deburr.mcap"
    program = ROOT / "models" / "programs" / "deburring.rrl"
    done = subprocess.run(
        [str(binary), "run", str(program), "--mcap", str(path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    expected = _summary_counts(done.stdout)
    ticks = int(done.stdout.split(" ticks,")[0].rsplit(" ", 1)[1])
    assert all(expected[t] == ticks for t in ("/force", "/pose", "/joints", "/controller"))
    assert _mcap_checker().check(str(path), expected) == expected
    log = forcectl.read_log(path)
    assert log.counts() == expected and not log.truncated
    assert "tracking" in list(log.events.text)
