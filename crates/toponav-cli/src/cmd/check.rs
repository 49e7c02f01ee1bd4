//! `toponav check DIR...`: output folders against the output contract.

use crate::exit::bad;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use toponav_eval::contract::{check_folder, CONTRACT_FILES};

/// Arguments of `toponav check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Folders written by `toponav run`, `eval` or `bench` (each checked for
    /// results.json, scale.json, bench.json, episode.json, topomap.json).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Print only the files that breach the contract.
    #[arg(long)]
    pub quiet: bool,
}

/// Checks each folder; exit status 2 names every breach.
pub fn run(a: CheckArgs) -> Result<()> {
    let mut breaches = Vec::new();
    for dir in &a.dirs {
        if !dir.is_dir() {
            breaches.push(format!("{}: not a folder", dir.display()));
            continue;
        }
        for v in check_folder(dir) {
            if v.holds() && !a.quiet {
                println!("{}: ok", v.path.display());
            }
            for n in v.notes.iter().filter(|_| !a.quiet) {
                println!("{}: note: {n}", v.path.display());
            }
            for p in &v.problems {
                println!("{}: {p}", v.path.display());
                breaches.push(format!("{}: {p}", v.path.display()));
            }
        }
    }
    match breaches.len() {
        0 => Ok(()),
        1 => Err(bad(breaches.remove(0))),
        n => Err(bad(format!(
            "{n} breaches of the output contract (files checked: {}); the first: {}",
            CONTRACT_FILES.join(", "),
            breaches[0]
        ))),
    }
}
