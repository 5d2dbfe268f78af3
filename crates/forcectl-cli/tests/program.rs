//! The RRL subset: the two example programs parse and check into the steps
//! they mean, and malformed programs are refused with the line and column
//! of the fault and what was expected.

use std::path::PathBuf;

use forcectl_cli::program::{
    Action, Axis, CellInfo, Command, DEG, ErrorKind, Goal, MM, ProgramError, Target, Task, Until, check, parse,
};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/programs")
}

fn riko() -> CellInfo {
    CellInfo {
        robot: "riko106".into(),
        cell: "deburr".into(),
        channels: 3,
        locations: vec![1],
        signals: vec![0],
        max_force: 150.0,
        max_torque: 10.0,
    }
}

fn ur3() -> CellInfo {
    CellInfo {
        robot: "ur3".into(),
        cell: "polish".into(),
        channels: 6,
        locations: vec![1],
        signals: vec![],
        max_force: 50.0,
        max_torque: 5.0,
    }
}

fn compile(source: &str, cell: &CellInfo) -> Result<Task, ProgramError> {
    check(&parse(source)?, cell)
}

/// The error of `source` against the RIKO cell, which must exist.
fn error(source: &str) -> ProgramError {
    match compile(source, &riko()) {
        Ok(t) => panic!("accepted:\n{source}\n{t:?}"),
        Err(e) => e,
    }
}

#[test]
fn fig8_deburring_program_parses_verbatim() {
    let source = std::fs::read_to_string(models().join("deburring.rrl")).unwrap();
    let program = parse(&source).unwrap();
    // 15 numbered lines, 6 of them comments.
    let lines: Vec<usize> = program.statements.iter().map(|s| s.line).collect();
    assert_eq!(lines, [4, 5, 6, 8, 9, 11, 13, 14, 15]);
    let s = &program.statements;
    assert_eq!(s[0].command, Command::MaxSpeed { translational: 1.0, rotational: 40.0 * DEG });
    assert_eq!(s[1].command, Command::Speed { fraction: 0.5 });
    assert_eq!(s[6].command, Command::ForceTrack { values: [10.0, 70.0, 0.0, 0.0, 0.0, 0.0], until: Until::Signal(0) });
    // The statement starts after the line number: "13 FTRACK" has FTRACK at column 4.
    assert_eq!((s[6].line, s[6].column), (13, 4));

    let task = check(&program, &riko()).unwrap();
    let kinds: Vec<&str> = task.steps.iter().map(|s| s.keyword).collect();
    assert_eq!(kinds, ["TCP", "APPRO", "CALIBRATE FS", "FTRACK", "DEPART", "HOME"]);
    let Action::SetTool { index: 1, pose } = task.steps[0].action else { panic!("{:?}", task.steps[0]) };
    assert_eq!(pose.translation, [0.0, 350.0 * MM, 0.0]);
    // SPEED = 50 % of MAXSP = 1000 mm/s, 40 deg/s.
    let Action::Move { target, speed } = task.steps[1].action else { panic!() };
    assert_eq!(target, Target::Location { location: 1, offset: [0.0, -10.0 * MM, 0.0] });
    assert!((speed.translational - 0.5).abs() < 1e-15 && (speed.rotational - 20.0 * DEG).abs() < 1e-15);
    let (_, track) = task.tracks().next().unwrap();
    assert_eq!(track.selection, [0, 1, 0, 0, 2, 3]);
    assert_eq!(track.normal, Axis::Y);
    assert_eq!(track.normal_force(), 70.0);
    // 10 mm/s along x, 70 N along y, zero torque about pitch and yaw, roll and z held.
    assert_eq!(
        track.goals,
        [
            Goal::Speed(10.0 * MM),
            Goal::Force(70.0),
            Goal::Speed(0.0),
            Goal::Speed(0.0),
            Goal::Force(0.0),
            Goal::Force(0.0)
        ]
    );
    assert_eq!(track.until, Until::Signal(0));
    let Action::Move { target, .. } = task.steps[4].action else { panic!() };
    assert_eq!(target, Target::Relative { offset: [0.0, -10.0 * MM, 0.0] });
    assert!(matches!(task.steps[5].action, Action::Move { target: Target::Home, .. }));
}

#[test]
fn polishing_program_parses() {
    let source = std::fs::read_to_string(models().join("polishing.rrl")).unwrap();
    let task = compile(&source, &ur3()).unwrap();
    let tracks: Vec<_> = task.tracks().map(|(s, t)| (s.line, *t)).collect();
    assert_eq!(tracks.len(), 2);
    for ((_, t), (force, speed)) in tracks.iter().zip([(5.0, 10.0), (10.0, -10.0)]) {
        assert_eq!(t.selection, [0, 0, -3, 0, 0, 0]);
        assert_eq!(t.normal, Axis::Z);
        assert_eq!(t.normal_force(), force);
        assert_eq!(t.goals[1], Goal::Speed(speed * MM));
        assert_eq!(t.until, Until::Time(20.0));
    }
    // SPEED = 20 % of 250 mm/s.
    let Action::Move { speed, .. } = task.steps[0].action else { panic!() };
    assert!((speed.translational - 0.05).abs() < 1e-15);
    // The same program on the RIKO's three-channel sensor: channel 3 exists, but
    // the UR3's locations/limits differ; against a two-channel sensor FSEL fails.
    let two = CellInfo { channels: 2, ..ur3() };
    let e = compile(&source, &two).unwrap_err();
    assert!(matches!(e.kind, ErrorKind::NoSuchChannel { found: -3, channels: 2, .. }), "{e}");
    assert_eq!(e.column, 10);
}

#[test]
fn comments_labels_and_case() {
    let src = "  * a comment\n\n10 maxsp = 100 10 * trailing\n20HOME\nhome*no blank before the comment\n";
    // "20HOME" is no label: it starts like a number and is not one.
    let e = parse(src).unwrap_err();
    assert_eq!((e.line, e.column), (4, 1));
    assert!(matches!(e.kind, ErrorKind::BadNumber { ref text } if text == "20HOME"), "{e}");
    let p = parse(&src.replace("20HOME", "20 HOME")).unwrap();
    assert_eq!(p.statements.len(), 3);
    assert_eq!(p.statements[2].command, Command::Home);
    assert_eq!(p.statements[0].command, Command::MaxSpeed { translational: 0.1, rotational: 10.0 * DEG });
    // Only comments: nothing to run.
    assert!(matches!(parse("* nothing\n*\n").unwrap_err().kind, ErrorKind::Empty));
}

/// The ten malformed programs of the subset's specification, each refused
/// at its line and column with the kind of error it is.
#[test]
fn malformed_programs_report_line_and_column() {
    let head = "MAXSP = 1000 40\nTCP 1 = 0 350 0 0 0 0\nAPPRO TO 1 FOR 0 -10 0\n";
    // (program, line, column, check of the kind)
    type Kind = fn(&ErrorKind) -> bool;
    let cases: [(&str, String, usize, usize, Kind); 10] = [
        ("unknown command", format!("{head}FTRAK 10 70 0 0 0 0 UNTIL SIG 0\n"), 4, 1, |k| {
            matches!(k, ErrorKind::UnknownCommand { suggestion: Some("FTRACK"), .. })
        }),
        (
            "wrong argument count (too few, before UNTIL)",
            format!("{head}FSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 UNTIL SIG 0\n"),
            5,
            20,
            |k| matches!(k, ErrorKind::MissingArguments { command: "FTRACK", expected: 6, found: 5, .. }),
        ),
        (
            "bad number",
            format!("{head}FSEL 0 1 0 0 2 3\nFTRACK 10.0.0 70 0 0 0 0 UNTIL SIG 0\n"),
            5,
            8,
            |k| matches!(k, ErrorKind::BadNumber { text } if text == "10.0.0"),
        ),
        ("FTRACK before FSEL", format!("{head}CALIBRATE FS\n  FTRACK 10 70 0 0 0 0 UNTIL SIG 0\n"), 5, 3, |k| {
            matches!(k, ErrorKind::FtrackBeforeFsel)
        }),
        ("missing UNTIL", format!("{head}FSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 0   * forever?\n"), 5, 21, |k| {
            matches!(k, ErrorKind::MissingUntil)
        }),
        (
            "bad UNTIL target",
            format!("{head}FSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 0 UNTIL FORCE 80\n"),
            5,
            28,
            |k| matches!(k, ErrorKind::BadUntil { found } if found == "'FORCE'"),
        ),
        ("duplicate FSEL channel", format!("{head}FSEL 0 1 0 0 2 -1\n"), 4, 16, |k| {
            matches!(k, ErrorKind::DuplicateChannel { channel: 1, first: Axis::Y, again: Axis::Yaw })
        }),
        (
            "TCP index out of range",
            "MAXSP = 1000 40\nTCP 9 = 0 350 0 0 0 0\n".into(),
            2,
            5,
            |k| matches!(k, ErrorKind::OutOfRange { what: "the tool number", range, .. } if range == "1 to 8"),
        ),
        (
            "negative speed",
            "MAXSP = 1000 -40\n".into(),
            1,
            14,
            |k| matches!(k, ErrorKind::OutOfRange { what: "the MAXSP rotational speed (deg/s)", range, .. } if range == "> 0"),
        ),
        (
            "trailing garbage",
            format!("{head}CALIBRATE FS NOW\n"),
            4,
            14,
            |k| matches!(k, ErrorKind::Expected { found, .. } if found == "'NOW'"),
        ),
    ];
    for (name, source, line, column, kind) in cases {
        let e = error(&source);
        assert_eq!((e.line, e.column), (line, column), "{name}: {e}");
        assert!(kind(&e.kind), "{name}: {e}");
        // Every message says what was expected or what to do.
        let text = e.to_string();
        assert!(text.starts_with(&format!("line {line}, column {column}: ")), "{text}");
        assert!(
            ["expected", "must", "takes", "add", "each channel"].iter().any(|w| text.contains(w)),
            "{name}: {text}"
        );
    }
}

#[test]
fn more_argument_count_errors() {
    // Too few at the end of the line: the column just after the last value.
    let e = error("MAXSP = 1000\n");
    assert_eq!((e.line, e.column), (1, 13));
    assert!(matches!(e.kind, ErrorKind::MissingArguments { command: "MAXSP", expected: 2, found: 1, .. }));
    // Too many: at the first extra value.
    let e = error("MAXSP = 1000 40\nFSEL 0 1 0 0 2 3 0\n");
    assert_eq!((e.line, e.column), (2, 18));
    assert!(matches!(e.kind, ErrorKind::ExtraArgument { command: "FSEL", expected: 6, .. }), "{e}");
    let e = error("MAXSP = 1000 40\nFSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 0 0 UNTIL SIG 0\n");
    assert_eq!((e.line, e.column), (3, 22));
    assert!(matches!(e.kind, ErrorKind::ExtraArgument { command: "FTRACK", .. }), "{e}");
    let e = error("MAXSP 1000 40\n");
    assert_eq!((e.line, e.column), (1, 7));
    assert!(matches!(e.kind, ErrorKind::Expected { .. }), "{e}");
    let e = error("MAXSP = 1000 40\nDEPART 0 -10 0\n");
    assert_eq!((e.line, e.column), (2, 8));
    let e = error("MAXSP = 1000 40\nFSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 0 UNTIL SIG\n");
    assert_eq!((e.line, e.column), (3, 31));
}

#[test]
fn value_errors() {
    let cases: [(&str, usize, usize); 9] = [
        ("SPEED = 150\n", 1, 9),
        ("SPEED = 0\n", 1, 9),
        ("MAXSP = 0 40\n", 1, 9),
        ("MAXSP = 1000 40\nAPPRO TO 100\n", 2, 10),
        ("MAXSP = 1000 40\nAPPRO TO 1.5\n", 2, 10),
        ("FSEL 0 1 0 0 2 7\n", 1, 16),
        ("FSEL 0 1.5 0 0 2 3\n", 1, 8),
        ("MAXSP = 1000 40\nFSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 0 UNTIL SIG 16\n", 3, 32),
        ("MAXSP = 1000 40\nFSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 0 UNTIL TIME -1\n", 3, 33),
    ];
    for (source, line, column) in cases {
        let e = error(source);
        assert_eq!((e.line, e.column), (line, column), "{source}: {e}");
    }
    let e = error("MAXSP = 1000 40 ; limits\n");
    assert_eq!((e.line, e.column), (1, 17));
    assert!(matches!(e.kind, ErrorKind::UnexpectedCharacter { found: ';' }));
    let e = error("MAXSP = 1e999 40\n");
    assert!(matches!(e.kind, ErrorKind::BadNumber { .. }), "an infinite number is bad: {e}");
    let e = error("42\nMAXSP = 1000 40\n= 3\n");
    assert_eq!((e.line, e.column), (3, 1));
    assert!(matches!(e.kind, ErrorKind::ExpectedCommand { .. }));
}

#[test]
fn checker_rules() {
    let fsel = "MAXSP = 1000 40\nFSEL 0 1 0 0 2 3\n";
    // A motion before MAXSP.
    let e = error("SPEED = 10\nHOME\n");
    assert_eq!((e.line, e.column), (2, 1));
    assert!(matches!(e.kind, ErrorKind::MotionBeforeMaxsp { command: "HOME" }));
    // A force written on a position axis: with FSEL making y a position axis,
    // 70 on y is a speed, above MAXSP's 50 mm/s.
    let e = error("MAXSP = 50 40\nFSEL 1 0 0 0 2 3\nFTRACK 0 70 0 0 0 0 UNTIL SIG 0\n");
    assert_eq!((e.line, e.column), (3, 10));
    assert!(matches!(e.kind, ErrorKind::SpeedOnPositionAxis { axis: Axis::Y, fsel_line: 2, .. }), "{e}");
    let e = error(&format!("{fsel}FTRACK 10 70 0 0 0 45 UNTIL SIG 0\n"));
    assert_eq!((e.line, e.column), (3, 20));
    assert!(matches!(e.kind, ErrorKind::ForceOnForceAxis { axis: Axis::Yaw, limit: 10.0, .. }), "{e}");
    let e = error(&format!("{fsel}FTRACK 10 700 0 0 0 0 UNTIL SIG 0\n"));
    assert!(matches!(e.kind, ErrorKind::ForceOnForceAxis { axis: Axis::Y, limit: 150.0, .. }), "{e}");
    // No contact normal, and two.
    let e = error(&format!("{fsel}FTRACK 10 0 0 0 0 0 UNTIL SIG 0\n"));
    assert!(matches!(&e.kind, ErrorKind::ContactNormal { pressing } if pressing.is_empty()), "{e}");
    let e = compile("MAXSP = 1000 40\nFSEL 0 1 3 0 0 0\nFTRACK 0 20 5 0 0 0 UNTIL TIME 1\n", &ur3()).unwrap_err();
    assert!(matches!(&e.kind, ErrorKind::ContactNormal { pressing } if pressing == &[Axis::Y, Axis::Z]), "{e}");
    // CALIBRATE FS right after an FTRACK, then fine after a DEPART.
    let tail = "FTRACK 10 70 0 0 0 0 UNTIL SIG 0\nCALIBRATE FS\n";
    let e = error(&format!("{fsel}{tail}"));
    assert_eq!((e.line, e.column), (4, 1));
    assert!(matches!(e.kind, ErrorKind::CalibrateInContact { ftrack_line: 3 }), "{e}");
    compile(&format!("{fsel}FTRACK 10 70 0 0 0 0 UNTIL SIG 0\nDEPART FOR 0 -10 0\nCALIBRATE FS\n"), &riko()).unwrap();
    // Locations and signals the cell does not have; a channel the sensor lacks.
    let e = error("MAXSP = 1000 40\nAPPRO TO 2 FOR 0 -10 0\n");
    assert_eq!((e.line, e.column), (2, 10));
    assert!(matches!(&e.kind, ErrorKind::UnknownLocation { location: 2, known, .. } if known == &[1]), "{e}");
    let e = error(&format!("{fsel}FTRACK 10 70 0 0 0 0 UNTIL SIG 3\n"));
    assert_eq!((e.line, e.column), (3, 32));
    assert!(matches!(e.kind, ErrorKind::UnknownSignal { signal: 3, .. }), "{e}");
    let e = error("FSEL 0 1 0 0 2 4\n");
    assert_eq!((e.line, e.column), (1, 16));
    assert!(matches!(e.kind, ErrorKind::NoSuchChannel { found: 4, channels: 3, .. }), "{e}");
}

#[test]
fn rendered_error_points_at_the_column() {
    let src = "MAXSP = 1000 40\nFSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 0 UNTIL FORCE 80\n";
    let e = error(src);
    let text = e.render("bad.rrl", src);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("bad.rrl:3:28: expected SIG or TIME after UNTIL"), "{text}");
    assert_eq!(lines[2], "3 | FTRACK 10 70 0 0 0 0 UNTIL FORCE 80");
    // The caret sits under column 28 of the source line.
    let caret = lines[3].find('^').unwrap() - "  | ".len();
    assert_eq!(caret + 1, 28, "{text}");
}
