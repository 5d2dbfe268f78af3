"""forcectl drive against the KUKA RSI robot emulator of rsipi (PyPI), a
peer written elsewhere: rsipi's EchoServer plays the robot (it owns the IPOC
clock, checks every <Sen> answer's SENTYPE and IPOC echo, counts faulty
packets and applies RKorr as a relative correction), forcectl drive runs
Nemec & Zlajpah's deburring program against it. Loopback only: the EchoServer's
socket, which binds every interface, is bound to 127.0.0.1 here."""

import re
import socket
import xml.etree.ElementTree as ET
from importlib import resources

import pytest

from link_peers import NetFtSensor, free_port, start_drive

from RSIPI import rsi_echo_server  # noqa: E402  (a missing peer fails the test)

CYCLES = 120
LIMIT_MM = 12.0  # 1000 mm/s times 12 ms, forcectl drive's default step limit


class LoopbackSocket(socket.socket):
    """A socket whose wildcard binds go to 127.0.0.1 and rsipi's port 50000 to ``ROBOT_PORT``."""

    robot_port = 0

    def bind(self, address):
        host, port = address
        if host in ("", "0.0.0.0"):
            host = "127.0.0.1"
        if port == 50000:
            port = LoopbackSocket.robot_port
        return super().bind((host, port))


def config(tmp_path, drive_port):
    full = resources.files("RSIPI").joinpath("contexts/RSI_EthernetConfig_Full.xml").read_text()
    text = re.sub(r"<IP_NUMBER>.*?</IP_NUMBER>", "<IP_NUMBER>127.0.0.1</IP_NUMBER>", full)
    text = re.sub(r"<PORT>.*?</PORT>", f"<PORT>{drive_port}</PORT>", text)
    text = re.sub(r"<SENTYPE>.*?</SENTYPE>", "<SENTYPE>forcectl</SENTYPE>", text)
    path = tmp_path / "RSI_EthernetConfig.xml"
    path.write_text(text)
    return path


def run(tmp_path, monkeypatch, dry_run):
    drive_port, robot_port = free_port(), free_port()
    LoopbackSocket.robot_port = robot_port
    monkeypatch.setattr(rsi_echo_server.socket, "socket", LoopbackSocket)
    server = rsi_echo_server.EchoServer(str(config(tmp_path, drive_port)), delay_ms=12, mode="relative")
    accepted = []
    original = server.process_reply

    def recording(xml_string):
        ok = original(xml_string)
        if ok:
            k = ET.fromstring(xml_string).find("RKorr")
            accepted.append([float(k.get(a)) for a in "XYZABC"])
        return ok

    server.process_reply = recording
    start = dict(server.state["RIst"])
    with NetFtSensor() as sensor:
        # rsipi's robot has no kinematics: its AIPos stay zero, the RIKO 106's
        # stretched, singular pose, where forcectl's posture guard stops at
        # the first step. The exchange is what is checked here.
        extra = ["--sensor", f"netft://{sensor.addr[0]}:{sensor.addr[1]}", "--max-cycles", str(CYCLES),
                 "--no-posture-guard"]
        drive = start_drive("rsi", drive_port, robot_port, extra + (["--dry-run"] if dry_run else []))
        server.start()
        try:
            out, err = drive.communicate(timeout=60)
        finally:
            server.stop()
    assert drive.returncode == 0, out + err
    return out, server, start, accepted


def test_rsipi_accepts_every_answer_of_a_dry_run(tmp_path, monkeypatch):
    out, server, start, accepted = run(tmp_path, monkeypatch, dry_run=True)
    assert f"cycles {CYCLES}," in out, out
    assert server.faulty_packets == 0
    assert len(accepted) >= CYCLES
    assert all(k == [0.0] * 6 for k in accepted)
    assert server.state["RIst"] == start


def test_rsipi_applies_the_corrections(tmp_path, monkeypatch):
    out, server, start, accepted = run(tmp_path, monkeypatch, dry_run=False)
    assert server.faulty_packets == 0
    assert len(accepted) >= CYCLES
    steps = [sum(v * v for v in k[:3]) ** 0.5 for k in accepted]
    # The APPRO of the program moves the flange: corrections, none above the limit.
    assert max(steps) > 0.1
    assert max(steps) <= LIMIT_MM + 1e-6
    # rsipi's RIst is the start plus the sum of the accepted corrections.
    for i, axis in enumerate("XYZ"):
        total = sum(k[i] for k in accepted)
        assert server.state["RIst"][axis] == pytest.approx(start[axis] + total, abs=1e-6)
