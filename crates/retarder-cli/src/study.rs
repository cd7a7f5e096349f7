//! `retarder study`: list and run the named studies.

use crate::{EXIT_INPUT, EXIT_RUN};
use std::path::PathBuf;

/// Lists, runs one, or runs all studies.
pub fn run(name: Option<&str>, list: bool, all: bool, out: Option<PathBuf>) -> Result<(), u8> {
    let studies = retarder_studies::all();
    if all && name.is_some() {
        eprintln!("error: give either a study name or --all, not both");
        return Err(EXIT_INPUT);
    }
    if list || (name.is_none() && !all) {
        let w = studies.iter().map(|s| s.name.len()).max().unwrap_or(0);
        for s in &studies {
            outln!("{:<w$}  {}", s.name, s.description);
        }
        if !list {
            eprintln!("error: give a study name, --all or --list");
            return Err(EXIT_INPUT);
        }
        return Ok(());
    }
    let names: Vec<&str> = if all {
        studies.iter().map(|s| s.name).collect()
    } else {
        let n = name.unwrap_or_default();
        if !studies.iter().any(|s| s.name == n) {
            eprintln!("error: no study named '{n}'; `retarder study --list` shows them");
            return Err(EXIT_INPUT);
        }
        vec![n]
    };
    let root = out.clone().unwrap_or_else(|| PathBuf::from("out").join("studies"));
    // One study: --out is its folder; --all: --out holds one folder per study.
    let dir_of = |n: &str| match (&out, all) {
        (Some(o), false) => o.clone(),
        _ => root.join(n),
    };
    for n in &names {
        crate::check_out(&dir_of(n), &[])?;
    }
    for n in names {
        let dir = dir_of(n);
        match retarder_studies::run(n, &dir) {
            Ok(o) => {
                outln!("{n}: wrote {}", o.dir.display());
                for line in crate::table::findings_lines(&o.findings) {
                    outln!("{line}");
                }
            }
            Err(e) => {
                eprintln!("error: {e:#}");
                return Err(EXIT_RUN);
            }
        }
    }
    Ok(())
}
