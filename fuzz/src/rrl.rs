//! The RRL parser and checker of `forcectl run` (`forcectl_cli::program`)
//! under arbitrary source text.
//!
//! The input is decoded into a program text one of three ways (the first
//! byte chooses): the remaining bytes as UTF-8 (invalid sequences replaced),
//! which finds what the lexer does with anything; each byte picking a
//! token from [`TOKENS`] (the subset's commands and keywords in several
//! cases, numbers on and over every range boundary, separators, comments,
//! line numbers, non-ASCII text), which exercises the statement grammar's
//! errors; or whole statements from [`TEMPLATES`] with values picked by the
//! bytes (after a MAXSP or not), which parse often and reach the checker's
//! rules.
//!
//! Claims, for any text:
//!
//! 1. `parse` and `check` never panic, and give the same answer twice.
//! 2. An error points into the text: its line is a line of the text (or the
//!    one after the last, for a missing token at the end) and its column is
//!    on that line or one past its end; `render` shows that line with a
//!    caret at that column.
//! 3. A parsed program obeys the documented value ranges: one statement per
//!    line, lines increasing, value columns increasing and on the line;
//!    every number finite; MAXSP speeds > 0; SPEED in (0, 1]; tool 1–8;
//!    location 1–99; input 0–15; FTRACK time > 0; FSEL entries in −6..=6
//!    with no channel twice.
//! 4. Commands and keywords are case-blind: the text in ASCII upper case
//!    parses to the same program, or fails at the same place.
//! 5. A checked task obeys the checker's rules against the cell it was
//!    checked for (three sensor channels as the deburring cell, six as a
//!    six-axis wrist sensor): every FSEL channel exists; every FTRACK has
//!    exactly one translational force axis with a non-zero force, its
//!    normal; speeds on position axes within MAXSP; forces and torques
//!    within the cell's limits; free-motion speeds SPEED × MAXSP; every
//!    APPRO location taught; every UNTIL SIG input raised by the cell.

use forcectl_cli::program::{
    Action, CellInfo, Command, Goal, Program, ProgramError, Target, Task, Until, check, parse,
};

/// What byte-picked programs are made of.
pub const TOKENS: [&str; 96] = [
    // Commands, in the cases a program might use.
    "MAXSP",
    "SPEED",
    "TCP",
    "APPRO",
    "DEPART",
    "CALIBRATE",
    "FSEL",
    "FTRACK",
    "HOME",
    "maxsp",
    "ftrack",
    "Fsel",
    "MAXSPEED",
    "FTRAK",
    "HOM",
    // Keywords.
    "=",
    "TO",
    "FOR",
    "FS",
    "UNTIL",
    "SIG",
    "TIME",
    "to",
    "until",
    "fs",
    // Numbers: zero, signs, decimals, exponents, the range boundaries
    // (tool 8/9, location 99/100, input 15/16, FSEL 6/7, SPEED 100/101),
    // non-integers where integers belong, overflow, words Rust would parse.
    "0",
    "1",
    "2",
    "3",
    "-1",
    "-3",
    "6",
    "-6",
    "7",
    "8",
    "9",
    "10",
    "-10",
    "15",
    "16",
    "70",
    "70.0",
    ".5",
    "-.5",
    "1e3",
    "1E-3",
    "99",
    "100",
    "101",
    "255",
    "256",
    "65536",
    "1.5",
    "-0",
    "0.0",
    "1e308",
    "1e309",
    "-1e309",
    "inf",
    "NaN",
    "1_0",
    "0x10",
    "+5",
    "5.",
    "1e",
    "--1",
    "12.5.1",
    // Separators and layout.
    " ",
    " ",
    " ",
    " ",
    "\t",
    "\n",
    "\n",
    "\n",
    "\r\n",
    ",",
    ";",
    // Comments and line numbers.
    "*",
    "* a comment",
    "*FTRACK 0 0 0 0 0 0",
    "13 ",
    "0013 ",
    // Anything else.
    "x",
    "ü",
    "→",
    "\u{0}",
    "APPRO TO 1",
    "FSEL 0 3 0 0 0 0",
    "FTRACK 0 70 0 0 0 0 UNTIL TIME 1",
    "MAXSP = 100 40",
    "CALIBRATE FS",
    "DEPART FOR 0 -10 0",
    "TCP 1 = 0 0 350 0 0 0",
    "UNTIL SIG 0",
    "SPEED = 50",
];

/// Statement templates: `#` is a value, `%` an FSEL entry.
const TEMPLATES: [&str; 12] = [
    "MAXSP = # #",
    "SPEED = #",
    "TCP # = # # # # # #",
    "APPRO TO #",
    "APPRO TO # FOR # # #",
    "DEPART FOR # # #",
    "CALIBRATE FS",
    "FSEL % % % % % %",
    "FTRACK # # # # # # UNTIL SIG #",
    "FTRACK # # # # # # UNTIL TIME #",
    "HOME",
    "* a comment line",
];

/// Values of statement-built programs: mostly small and plausible, so that
/// checked tasks come out often; the range boundaries now and then.
const VALUES: [&str; 16] =
    ["0", "0", "0", "0", "1", "-1", "3", "-3", "5", "10", "-10", "70", "0.5", "15", "100", "250"];

/// FSEL entries: mostly position control, then each channel with both signs.
const ENTRIES: [&str; 16] = ["0", "0", "0", "0", "0", "0", "1", "-1", "2", "-2", "3", "-3", "4", "5", "-6", "7"];

/// Decodes `data` into program text (see the module docs): the first byte
/// chooses raw text, a token soup or statements built from [`TEMPLATES`]
/// whose values come from the following bytes (a byte above 240 puts a
/// token of [`TOKENS`] in the value's place instead).
pub fn source(data: &[u8]) -> String {
    let Some((mode, rest)) = data.split_first() else { return String::new() };
    match mode % 4 {
        0 => String::from_utf8_lossy(rest).into_owned(),
        1 => rest.iter().map(|b| TOKENS[usize::from(*b) % TOKENS.len()]).collect(),
        _ => {
            let mut bytes = rest.iter().copied();
            // Mode 2 starts with a MAXSP, so that motions are not refused
            // for the lack of one; mode 3 leaves that to the bytes.
            let mut s = String::from(if mode % 4 == 2 { "MAXSP = 250 30\n" } else { "" });
            while let Some(b) = bytes.next() {
                for c in TEMPLATES[usize::from(b) % TEMPLATES.len()].chars() {
                    let pool: &[&str] = match c {
                        '#' => &VALUES,
                        '%' => &ENTRIES,
                        _ => {
                            s.push(c);
                            continue;
                        }
                    };
                    let v = bytes.next().unwrap_or(0);
                    s.push_str(if v > 240 {
                        TOKENS[usize::from(v) % TOKENS.len()]
                    } else {
                        pool[usize::from(v) % pool.len()]
                    });
                }
                s.push('\n');
            }
            s
        }
    }
}

/// The two cells programs are checked against.
pub fn cells() -> [CellInfo; 2] {
    [
        CellInfo {
            robot: "riko106".into(),
            cell: "deburr".into(),
            channels: 3,
            locations: vec![1],
            signals: vec![0],
            max_force: 150.0,
            max_torque: 10.0,
        },
        CellInfo {
            robot: "ur3".into(),
            cell: "six-axis".into(),
            channels: 6,
            locations: vec![1, 2, 99],
            signals: vec![0, 15],
            max_force: 50.0,
            max_torque: 5.0,
        },
    ]
}

/// Runs every claim on the text `data` decodes to.
pub fn run(data: &[u8]) {
    claims(&source(data));
}

/// Every claim of the module docs on `text`.
pub fn claims(text: &str) {
    let parsed = parse(text);
    assert_eq!(parsed, parse(text), "parse is not deterministic on {text:?}");
    let upper = parse(&text.to_ascii_uppercase());
    match &parsed {
        Err(e) => {
            points_into(e, text);
            let u = upper.as_ref().expect_err("the upper-case text parsed where the text did not");
            assert_eq!((u.line, u.column), (e.line, e.column), "upper case fails elsewhere: {e} / {u}");
        }
        Ok(program) => {
            in_range(program, text);
            assert_eq!(upper.as_ref().ok(), Some(program), "upper case parses differently");
            for cell in cells() {
                let task = check(program, &cell);
                assert_eq!(task, check(program, &cell), "check is not deterministic");
                match task {
                    Err(e) => points_into(&e, text),
                    Ok(task) => obeys(&task, program, &cell),
                }
            }
        }
    }
}

/// Claim 2.
fn points_into(e: &ProgramError, text: &str) {
    let lines: Vec<&str> = text.lines().collect();
    assert!(e.line >= 1 && e.line <= lines.len() + 1, "{e}: line outside the {} lines of {text:?}", lines.len());
    let len = lines.get(e.line - 1).map_or(0, |l| l.chars().count());
    assert!(e.column >= 1 && e.column <= len + 1, "{e}: column outside the line's {len} characters in {text:?}");
    let shown = e.render("p.rrl", text);
    let head = format!("p.rrl:{}:{}: ", e.line, e.column);
    assert!(shown.starts_with(&head), "render does not start with {head:?}: {shown:?}");
    let caret = shown.lines().last().unwrap_or("");
    assert!(caret.ends_with('^'), "render has no caret: {shown:?}");
}

/// Claim 3.
fn in_range(p: &Program, text: &str) {
    let lines: Vec<&str> = text.lines().collect();
    let mut last_line = 0;
    for s in &p.statements {
        assert!(s.line > last_line, "line {} after line {last_line}: one statement per line", s.line);
        last_line = s.line;
        let len = lines.get(s.line - 1).map_or(0, |l| l.chars().count());
        assert!(s.column >= 1 && s.column <= len, "statement column {} on a line of {len}", s.column);
        let mut last_col = s.column;
        for c in &s.value_columns {
            assert!(*c > last_col && *c <= len, "value column {c} after {last_col} on a line of {len}");
            last_col = *c;
        }
        let finite = |v: &[f64]| assert!(v.iter().all(|x| x.is_finite()), "{:?}: a value is not finite", s.command);
        match s.command {
            Command::MaxSpeed { translational, rotational } => {
                finite(&[translational, rotational]);
                assert!(translational > 0.0 && rotational > 0.0, "{:?}", s.command);
            }
            Command::Speed { fraction } => assert!(fraction > 0.0 && fraction <= 1.0, "{:?}", s.command),
            Command::Tcp { index, pose } => {
                assert!((1..=8).contains(&index), "{:?}", s.command);
                finite(&pose.translation);
                finite(&pose.rpy);
            }
            Command::Approach { location, offset } => {
                assert!((1..=99).contains(&location), "{:?}", s.command);
                finite(&offset);
            }
            Command::Depart { offset } => finite(&offset),
            Command::ForceSelect { selection } => {
                assert!(selection.iter().all(|e| (-6..=6).contains(e)), "{:?}", s.command);
                let mut used = [false; 7];
                for e in selection.iter().filter(|e| **e != 0) {
                    let k = usize::from(e.unsigned_abs());
                    assert!(!used[k], "{:?}: channel {k} twice", s.command);
                    used[k] = true;
                }
            }
            Command::ForceTrack { values, until } => {
                finite(&values);
                match until {
                    Until::Signal(n) => assert!(n <= 15, "{:?}", s.command),
                    Until::Time(t) => assert!(t.is_finite() && t > 0.0, "{:?}", s.command),
                }
            }
            Command::CalibrateFs | Command::Home => {}
        }
    }
}

/// Claim 5.
fn obeys(task: &Task, p: &Program, cell: &CellInfo) {
    // Relative tolerance of the unit conversions (mm → m, deg → rad).
    let within = |v: f64, limit: f64| v.abs() <= limit * (1.0 + 1e-12);
    // MAXSP and SPEED in force at a line: the last ones written before it.
    let in_force = |line: usize| {
        let mut maxsp = None;
        let mut fraction = 1.0;
        for s in p.statements.iter().take_while(|s| s.line < line) {
            match s.command {
                Command::MaxSpeed { translational, rotational } => maxsp = Some((translational, rotational)),
                Command::Speed { fraction: f } => fraction = f,
                _ => {}
            }
        }
        (maxsp.expect("a motion before MAXSP was checked"), fraction)
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    for step in &task.steps {
        match step.action {
            Action::Move { target, speed } => {
                let ((v, w), k) = in_force(step.line);
                assert!(
                    close(speed.translational, k * v) && close(speed.rotational, k * w),
                    "{step:?}: not SPEED × MAXSP"
                );
                if let Target::Location { location, .. } = target {
                    assert!(cell.locations.contains(&location), "{step:?}: location {location} not taught");
                }
            }
            Action::Track(t) => {
                let ((v, w), _) = in_force(step.line);
                assert!(t.limits.translational == v && t.limits.rotational == w, "{step:?}: limits are not MAXSP");
                for e in t.selection.iter().filter(|e| **e != 0) {
                    assert!(usize::from(e.unsigned_abs()) <= cell.channels, "{step:?}: channel {e}");
                }
                let normals: Vec<usize> = (0..3)
                    .filter(|i| matches!(t.goals[*i], Goal::Force(f) if f != 0.0) && t.selection[*i] != 0)
                    .collect();
                assert_eq!(normals.len(), 1, "{step:?}: {normals:?} contact normals");
                assert_eq!(t.normal.index(), normals[0], "{step:?}");
                assert!(t.normal_force() != 0.0, "{step:?}");
                for (i, goal) in t.goals.iter().enumerate() {
                    let rotational = i >= 3;
                    let forced = t.selection[i] != 0;
                    match *goal {
                        Goal::Speed(v) => {
                            assert!(!forced, "{step:?}: a speed on force axis {i}");
                            let limit = if rotational { t.limits.rotational } else { t.limits.translational };
                            assert!(within(v, limit), "{step:?}: speed {v} over MAXSP {limit}");
                        }
                        Goal::Force(f) => {
                            assert!(forced, "{step:?}: a force on position axis {i}");
                            let limit = if rotational { cell.max_torque } else { cell.max_force };
                            assert!(within(f, limit), "{step:?}: force {f} over {limit}");
                        }
                    }
                }
                if let Until::Signal(n) = t.until {
                    assert!(cell.signals.contains(&n), "{step:?}: input {n} never raised");
                }
            }
            Action::SetTool { .. } | Action::Calibrate => {}
        }
    }
}
