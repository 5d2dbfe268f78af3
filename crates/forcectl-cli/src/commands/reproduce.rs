//! `forcectl reproduce`: every paper claim, one table.

use std::time::Instant;

use crate::ReproduceArgs;
use crate::claims::{Context, counts, registry, table_csv, table_markdown, table_text};
use crate::error::CliError;
use crate::output::Staging;

/// Runs `forcectl reproduce`.
pub(crate) fn run(args: &ReproduceArgs) -> Result<(), CliError> {
    let start = Instant::now();
    let staging = Staging::new(&args.out)?;
    let mut ctx = Context::new(staging.dir());
    let claims = registry();
    let mut rows = Vec::new();
    for (i, claim) in claims.iter().enumerate() {
        eprintln!("[{}/{}] {}: {} ...", i + 1, claims.len(), claim.id, claim.title);
        let t = Instant::now();
        let r = (claim.run)(&mut ctx)?;
        eprintln!("      {} rows in {:.2} s", r.len(), t.elapsed().as_secs_f64());
        rows.extend(r);
    }
    ctx.write("claims.md", table_markdown(&rows).as_bytes())?;
    ctx.write("claims.csv", table_csv(&rows).as_bytes())?;
    let files = ctx.written().len();
    let out = staging.commit()?;
    print!("{}", table_text(&rows));
    let (pass, differs, unmeasured) = counts(&rows);
    println!("\n{} rows: {pass} PASS, {differs} DIFFERS, {unmeasured} NOT MEASURED", rows.len());
    eprintln!(
        "{} claims, {} rows ({pass} PASS, {differs} DIFFERS, {unmeasured} NOT MEASURED); {files} files in {} ({:.1} s)",
        claims.len(),
        rows.len(),
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
