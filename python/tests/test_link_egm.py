"""forcectl drive against an ABB EGM robot played with the generated
messages of abb-robot-client (PyPI, its egm_pb2), a peer written
elsewhere: the test sends EgmRobot messages built by egm_pb2 and decodes
every EgmSensor answer with it. The played robot goes where it is told."""

import math
import socket

from abb_robot_client._egm_protobuf import egm_pb2

from link_peers import free_port, start_drive

CYCLES = 120
LIMIT_MM = 12.0


def robot_message(seq, pos, quat):
    m = egm_pb2.EgmRobot()
    m.header.seqno = seq
    m.header.tm = seq * 12
    m.header.mtype = egm_pb2.EgmHeader.MSGTYPE_DATA
    c = m.feedBack.cartesian
    c.pos.x, c.pos.y, c.pos.z = pos
    c.orient.u0, c.orient.u1, c.orient.u2, c.orient.u3 = quat
    m.feedBack.joints.joints.extend([0.0, -30.0, 60.0, 0.0, 60.0, 0.0])
    m.motorState.state = egm_pb2.EgmMotorState.MOTORS_ON
    m.mciState.state = egm_pb2.EgmMCIState.MCI_RUNNING
    m.rapidExecState.state = egm_pb2.EgmRapidCtrlExecState.RAPID_RUNNING
    m.measuredForce.force.extend([0.0] * 6)
    return m.SerializeToString()


def follow(s):
    """The played robot goes where the answer tells it."""
    p, q = s.planned.cartesian.pos, s.planned.cartesian.orient
    return (p.x, p.y, p.z), (q.u0, q.u1, q.u2, q.u3)


def test_egm_answers_decode_with_abb_robot_client():
    answers = exchange([], egm_pb2.EgmSensor.FromString, follow=follow)
    seqnos = [s.header.seqno for _, s in answers]
    assert seqnos == list(range(seqnos[0], seqnos[0] + len(seqnos)))
    for seq, s in answers:
        assert s.header.mtype == egm_pb2.EgmHeader.MSGTYPE_CORRECTION
        assert s.header.tm == seq  # the robot's seqno, echoed
        q = s.planned.cartesian.orient
        assert math.isclose(q.u0**2 + q.u1**2 + q.u2**2 + q.u3**2, 1.0, abs_tol=1e-9)
    steps = []
    for (_, a), (_, b) in zip(answers, answers[1:]):
        pa, pb = a.planned.cartesian.pos, b.planned.cartesian.pos
        steps.append(math.dist((pa.x, pa.y, pa.z), (pb.x, pb.y, pb.z)))
    assert max(steps) > 0.1  # the program's APPRO moves the flange
    assert max(steps) <= LIMIT_MM + 1e-9
    # After the last cycle the driver answers with zero corrections: the last pose, held.
    tail = [(a.planned.cartesian.pos.x, a.planned.cartesian.pos.y, a.planned.cartesian.pos.z) for _, a in answers[CYCLES:]]
    assert len(tail) >= 10 and all(t == tail[0] for t in tail)


def exchange(extra, decode, follow=None, cycles=CYCLES):
    """Plays the robot for ``forcectl drive`` with ``extra`` arguments; the
    answers decoded by ``decode``, the robot moved by ``follow(answer)``
    (``(pos, quat)``) or standing."""
    robot_port, drive_port = free_port(), free_port()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", robot_port))
    sock.settimeout(0.2)
    drive = start_drive("egm", drive_port, robot_port, ["--max-cycles", str(cycles), *extra])
    pos, quat = (600.0, 0.0, 700.0), (0.0, 1.0, 0.0, 0.0)
    answers = []
    try:
        for seq in range(cycles + 40):
            sock.sendto(robot_message(seq, pos, quat), ("127.0.0.1", drive_port))
            try:
                data, _ = sock.recvfrom(4096)
            except socket.timeout:
                if seq < 50:
                    continue
                break
            answers.append((seq, decode(data)))
            if follow is not None:
                pos, quat = follow(answers[-1][1])
        out, err = drive.communicate(timeout=30)
    finally:
        sock.close()
        if drive.poll() is None:
            drive.kill()
    assert drive.returncode == 0, out + err
    assert f"cycles {cycles}," in out, out
    assert len(answers) >= cycles
    return answers


def test_egm_path_corrections_decode_with_abb_robot_client():
    answers = exchange(["--correction", "path"], egm_pb2.EgmSensorPathCorr.FromString)
    for seq, s in answers:
        assert s.header.mtype == egm_pb2.EgmHeader.MSGTYPE_PATH_CORRECTION
        assert s.header.tm == seq
        assert s.HasField("pathCorr")
    seqnos = [s.header.seqno for _, s in answers]
    assert seqnos == list(range(seqnos[0], seqnos[0] + len(seqnos)))
    offsets = [(s.pathCorr.pos.x, s.pathCorr.pos.y, s.pathCorr.pos.z) for _, s in answers]
    # The first answer: at most one step from the pose where the run started.
    assert math.dist(offsets[0], (0.0, 0.0, 0.0)) <= LIMIT_MM
    steps = [math.dist(a, b) for a, b in zip(offsets, offsets[1:])]
    assert max(steps) > 0.1  # the program's APPRO moves the flange
    assert max(steps) <= LIMIT_MM + 1e-9
    # After the last cycle: the last offset, held.
    tail = offsets[CYCLES:]
    assert len(tail) >= 10 and all(t == tail[0] for t in tail)


def test_egm_joint_guidance_decodes_with_abb_robot_client():
    answers = exchange(["--correction", "joint"], egm_pb2.EgmSensor.FromString)
    start = [0.0, -30.0, 60.0, 0.0, 60.0, 0.0]  # robot_message's joints, deg
    joints = []
    for seq, s in answers:
        assert s.header.mtype == egm_pb2.EgmHeader.MSGTYPE_CORRECTION
        assert not s.planned.HasField("cartesian")
        joints.append(list(s.planned.joints.joints))
    assert all(len(j) == 6 for j in joints)
    # The first answer starts from the robot's joints (the first step is small).
    assert all(math.isclose(a, b, abs_tol=0.01) for a, b in zip(joints[0], start))
    assert max(max(abs(a - b) for a, b in zip(j, start)) for j in joints) > 0.01
    tail = joints[CYCLES:]
    assert len(tail) >= 10 and all(t == tail[0] for t in tail)
