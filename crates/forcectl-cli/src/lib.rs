//! # forcectl-cli — the task programs of the `forcectl` binary
//!
//! The library half of the `forcectl` binary: [`program`], the RRL subset
//! that `forcectl run` executes (lexer, parser, checker; Nemec & Zlajpah 1994 Fig. 8).
//! The binary's commands (`design`, `reproduce`, `run`) live in `main.rs`.

pub mod program;
