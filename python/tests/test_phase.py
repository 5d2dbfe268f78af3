"""The task-phase machine from Python: the transitions of Pérez-Ubeda et al. 2020 §5.3 on a
scripted force, the velocity and gain scale of each phase, a refused
command and the configuration errors."""

import pytest

import forcectl


def machine() -> forcectl.PhaseMachine:
    # 10 ms ticks, approach at 2 mm/s, depart 10 mm (Nemec & Zlajpah 1994 Fig. 8).
    return forcectl.PhaseMachine(0.01, 0.002, 0.01)


def test_a_contact_task_goes_through_its_phases() -> None:
    m = machine()
    assert m.phase == "idle"
    assert m.step(0.0, 10.0, "approach") == "approach"
    assert m.event == "idle -> approach (approach command)"
    assert (m.velocity, m.gain_scale, m.path_may_advance) == (0.002, 0.0, False)
    assert m.step(0.9, 10.0) == "approach"  # at or below the 1 N threshold
    assert m.step(1.5, 10.0) == "impact"
    assert m.event == "approach -> impact (contact force above threshold)"
    assert (m.velocity, m.gain_scale) == (0.0, 0.5)
    assert m.step(10.0, 10.0) == "tracking"
    assert (m.gain_scale, m.path_may_advance) == (1.0, True)
    # Three ticks below 0.5 N lose the contact; the re-approach is at half speed.
    assert [m.step(0.2, 10.0) for _ in range(3)] == ["tracking", "tracking", "lost"]
    assert (m.velocity, m.gain_scale) == (0.001, 0.0)
    assert m.step(3.0, 10.0) == "impact"
    # The depart: 10 mm at 2 mm/s in 10 ms ticks is 500 ticks.
    assert m.depart_ticks == 500
    frame = m.run([0.0] * 501, 10.0, ["depart"] + [None] * 500)
    assert frame.phase[0] == "depart" and frame.phase[-2] == "depart" and frame.phase[-1] == "done"
    assert frame.velocity[:500].sum() * 0.01 == pytest.approx(-0.01, abs=1e-12)
    assert frame.event[-1] == "depart -> done (depart distance covered)"
    assert all(e is None for e in frame.event[1:-1])


def test_a_command_the_phase_does_not_accept_is_rejected() -> None:
    m = machine()
    m.step(0.0, 10.0, "approach")
    assert m.step(0.0, 10.0, "approach") == "approach"
    assert m.rejected == "approach"
    assert m.step(float("nan"), 10.0) == "approach"
    assert m.fault == "normal force is not finite"
    assert m.step(0.0, 10.0, "abort") == "idle"
    with pytest.raises(ValueError, match="'approach', 'depart', 'abort' or None"):
        m.step(0.0, 10.0, "press")


def test_refused_configurations() -> None:
    with pytest.raises(forcectl.ConfigError, match=r"PhaseMachine: `loss_threshold` = 2 must be less than `contact_threshold`"):
        forcectl.PhaseMachine(0.01, 0.002, 0.01, loss_threshold=2.0)
    with pytest.raises(forcectl.ConfigError, match=r"`approach_speed` = 0 must be > 0"):
        forcectl.PhaseMachine(0.01, 0.0, 0.01)
    with pytest.raises(forcectl.ConfigError, match=r"`reapproach_speed` = 0.003 must be <= 0.002"):
        forcectl.PhaseMachine(0.01, 0.002, 0.01, reapproach_speed=0.003)
    with pytest.raises(TypeError):
        forcectl.PhaseMachine(0.01, 0.002, 0.01, speed=1.0)  # type: ignore[call-arg]
