//! The registry of paper claims that `forcectl reproduce` runs.
//!
//! A claim is one function: it runs its scenarios, writes its artifacts
//! (plots, traces, logs) through the [`Context`] it is given, and returns
//! the rows of the table. Each row carries the paper's words with their
//! location, the criterion derived from them, our figure and the verdict;
//! the verdict is computed by a judging function of the claim's module
//! from measured values, so that the tests (`can_fail`) can run the same
//! function on a variant with the mechanism of the claim switched off and
//! see the verdict change. Each paper has a module with its list of claims
//! ([`nemec1994::CLAIMS`]: Nemec & Zlajpah 1994, [`perez_ubeda2020::CLAIMS`]:
//! Pérez-Ubeda et al. 2020); [`registry`] chains the lists.

#[cfg(test)]
mod can_fail;
pub(crate) mod nemec1994;
pub(crate) mod perez_ubeda2020;

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use forcectl_sim::trace::Trace;

use crate::error::CliError;

/// One claim of a paper.
pub(crate) struct Claim {
    /// Stable identifier, `<paper>.<what>`.
    pub(crate) id: &'static str,
    /// What it checks, for the progress line.
    pub(crate) title: &'static str,
    /// Runs it.
    pub(crate) run: fn(&mut Context) -> Result<Vec<Row>, CliError>,
}

/// Every claim implemented, in the order of the table.
pub(crate) fn registry() -> Vec<&'static Claim> {
    nemec1994::CLAIMS.iter().chain(perez_ubeda2020::CLAIMS.iter()).collect()
}

/// The verdict of a row.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Ours agrees with the paper (within the tolerance the row states).
    Pass,
    /// Ours differs; the reason in one line.
    Differs(String),
    /// The run the row judges gave no measurement (it faulted, or never
    /// reached the part of the task the claim is about): not a comparison,
    /// so neither PASS nor DIFFERS. The reason in one line.
    NotMeasured(String),
}

impl Verdict {
    /// `PASS` or `DIFFERS: <reason>`.
    pub(crate) fn text(&self) -> String {
        match self {
            Verdict::Pass => "PASS".into(),
            Verdict::Differs(why) => format!("DIFFERS: {why}"),
            Verdict::NotMeasured(why) => format!("NOT MEASURED: {why}"),
        }
    }

    /// PASS if `ok`, else DIFFERS with `why`.
    pub(crate) fn check(ok: bool, why: impl Into<String>) -> Self {
        if ok { Verdict::Pass } else { Verdict::Differs(why.into()) }
    }

    /// The verdict of a run that measured nothing, with why.
    pub(crate) fn not_measured(why: impl Into<String>) -> Self {
        Verdict::NotMeasured(why.into())
    }
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Row {
    /// The claim's identifier.
    pub(crate) id: &'static str,
    /// What is claimed.
    pub(crate) claim: String,
    /// The paper's words or figure, with their location.
    pub(crate) paper: String,
    /// The pass criterion derived from them.
    pub(crate) criterion: String,
    /// Ours.
    pub(crate) ours: String,
    /// The verdict.
    pub(crate) verdict: Verdict,
}

impl Row {
    pub(crate) fn new(
        id: &'static str,
        claim: impl Into<String>,
        paper: impl Into<String>,
        criterion: impl Into<String>,
        ours: impl Into<String>,
        verdict: Verdict,
    ) -> Self {
        Self { id, claim: claim.into(), paper: paper.into(), criterion: criterion.into(), ours: ours.into(), verdict }
    }
}

/// Where a claim writes its files (inside the staging folder), and the list
/// of what was written.
pub(crate) struct Context {
    dir: PathBuf,
    written: Vec<PathBuf>,
    cache: nemec1994::Cache,
}

impl Context {
    pub(crate) fn new(dir: &Path) -> Self {
        Self { dir: dir.to_path_buf(), written: Vec::new(), cache: nemec1994::Cache::default() }
    }

    /// The path of `rel` in the output folder, its folder created.
    pub(crate) fn path(&mut self, rel: &str) -> Result<PathBuf, CliError> {
        let p = self.dir.join(rel);
        if let Some(parent) = p.parent() {
            fs::create_dir_all(parent).map_err(CliError::io("create the folder", parent))?;
        }
        self.written.push(PathBuf::from(rel));
        Ok(p)
    }

    /// Writes `bytes` to `rel`.
    pub(crate) fn write(&mut self, rel: &str, bytes: &[u8]) -> Result<(), CliError> {
        let p = self.path(rel)?;
        fs::write(&p, bytes).map_err(CliError::io("write", p))
    }

    /// Writes a trace as CSV to `rel`.
    pub(crate) fn trace(&mut self, rel: &str, trace: &Trace) -> Result<(), CliError> {
        self.write(rel, trace.to_csv().as_bytes())
    }

    /// The files written so far, relative to the output folder.
    pub(crate) fn written(&self) -> &[PathBuf] {
        &self.written
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// Column widths of the plain-text table (claim, paper, criterion, ours,
/// verdict).
const WIDTHS: [usize; 5] = [30, 34, 34, 40, 34];

/// `text` broken into lines of at most `width` characters at spaces (a
/// longer word gets a line of its own).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    lines.push(line);
    lines
}

/// The table as plain text in wrapped columns (what stdout shows), a blank
/// line between claims.
pub(crate) fn table_text(rows: &[Row]) -> String {
    let mut s = String::new();
    let emit = |s: &mut String, cells: [&str; 5]| {
        let wrapped: Vec<Vec<String>> = cells.iter().zip(WIDTHS).map(|(c, w)| wrap(c, w)).collect();
        let n = wrapped.iter().map(Vec::len).max().unwrap_or(1);
        for k in 0..n {
            let mut line = String::new();
            for (i, w) in WIDTHS.iter().enumerate() {
                let cell = wrapped[i].get(k).map_or("", String::as_str);
                let _ = write!(line, "{cell:<w$}  ");
            }
            let _ = writeln!(s, "{}", line.trim_end());
        }
    };
    emit(&mut s, ["claim", "paper (location)", "criterion", "ours", "verdict"]);
    let _ = writeln!(s, "{}", "=".repeat(WIDTHS.iter().sum::<usize>() + 8));
    let mut last = "";
    for r in rows {
        if !last.is_empty() && last != r.id {
            s.push('\n');
        }
        last = r.id;
        emit(&mut s, [&r.claim, &r.paper, &r.criterion, &r.ours, &r.verdict.text()]);
    }
    s
}

/// `PASS`, `DIFFERS` and `NOT MEASURED` counts of `rows`.
pub(crate) fn counts(rows: &[Row]) -> (usize, usize, usize) {
    let pass = rows.iter().filter(|r| r.verdict == Verdict::Pass).count();
    let unmeasured = rows.iter().filter(|r| matches!(r.verdict, Verdict::NotMeasured(_))).count();
    (pass, rows.len() - pass - unmeasured, unmeasured)
}

/// The table as Markdown.
pub(crate) fn table_markdown(rows: &[Row]) -> String {
    let esc = |s: &str| s.replace('|', "\\|");
    let mut s = String::from("| claim | paper (location) | criterion | ours | verdict |\n|---|---|---|---|---|\n");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            esc(&r.claim),
            esc(&r.paper),
            esc(&r.criterion),
            esc(&r.ours),
            esc(&r.verdict.text())
        );
    }
    s
}

/// The table as CSV: `id,claim,paper,criterion,ours,verdict,reason`.
pub(crate) fn table_csv(rows: &[Row]) -> String {
    let mut s = String::from("id,claim,paper,criterion,ours,verdict,reason\n");
    for r in rows {
        let (v, why) = match &r.verdict {
            Verdict::Pass => ("PASS", ""),
            Verdict::Differs(w) => ("DIFFERS", w.as_str()),
            Verdict::NotMeasured(w) => ("NOT MEASURED", w.as_str()),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{v},{}",
            r.id,
            csv_field(&r.claim),
            csv_field(&r.paper),
            csv_field(&r.criterion),
            csv_field(&r.ours),
            csv_field(why)
        );
    }
    s
}
