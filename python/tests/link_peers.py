"""Shared pieces of the robot-link cross-checks: the forcectl binary, free
loopback ports, a minimal ATI Net F/T RDT sensor (36-byte records of zero
force, after the START request) and running ``forcectl drive``."""

import os
import socket
import struct
import subprocess
import threading
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROGRAM = ROOT / "models" / "programs" / "deburring.rrl"


def forcectl_bin():
    path = os.environ.get("FORCECTL_BIN", str(ROOT / "target" / "debug" / "forcectl"))
    assert Path(path).is_file(), f"no forcectl binary at {path}: run cargo build -p forcectl-cli (or set FORCECTL_BIN)"
    return path


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class NetFtSensor:
    """Streams zero-force RDT records every 4 ms to whoever sent START, on 127.0.0.1."""

    def __init__(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.004)
        self.addr = self.sock.getsockname()
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        peer, seq = None, 0
        for _ in range(20000):  # at most 80 s
            if not self.running:
                break
            try:
                data, frm = self.sock.recvfrom(64)
                header, command, _ = struct.unpack(">HHI", data)
                if header == 0x1234 and command == 2:
                    peer = frm
                elif command == 0:
                    peer = None
            except (socket.timeout, struct.error):
                pass
            if peer is not None:
                self.sock.sendto(struct.pack(">III6i", seq, seq, 0, 0, 0, 0, 0, 0, 0), peer)
                seq += 1

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.running = False
        self.thread.join(5)
        self.sock.close()


def start_drive(robot, listen, robot_addr, extra):
    cmd = [forcectl_bin(), "drive", "--robot", robot, "--model", "riko", "--period-ms", "12",
           "--listen", f"127.0.0.1:{listen}", "--robot-addr", f"127.0.0.1:{robot_addr}",
           "--program", str(PROGRAM), *extra]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
