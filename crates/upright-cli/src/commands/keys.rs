//! `upright keys`: every scenario key, from the registry (`upright::files::keys`).

use crate::args::KeysArgs;
use crate::error::{CliError, CliResult};
use upright::files::keys::{markdown_table, KEYS};

/// Runs the command.
pub fn run(args: &KeysArgs) -> CliResult {
    if args.markdown {
        out!("{}", markdown_table())?;
        return Ok(());
    }
    let wanted = args
        .section
        .as_deref()
        .map(|s| if s == "top" { "" } else { s });
    if let Some(w) = wanted {
        if !KEYS
            .iter()
            .any(|k| k.section() == w || k.section().starts_with(&format!("{w}.")))
        {
            let mut sections: Vec<&str> = KEYS
                .iter()
                .map(|k| k.section().split('.').next().unwrap_or(""))
                .filter(|s| !s.is_empty())
                .collect();
            sections.dedup();
            return Err(CliError::Input(format!(
                "--section {w}: no such section\n  fix: use top, or one of: {}",
                sections.join(", ")
            )));
        }
    }
    for k in KEYS {
        let section = k.section();
        if let Some(w) = wanted {
            if !(section == w || section.starts_with(&format!("{w}."))) {
                continue;
            }
        }
        let mut line = format!("{:<44} {}", k.name, k.ty.describe());
        if !k.unit.is_empty() {
            line.push_str(&format!(" [{}]", k.unit));
        }
        if let Some(r) = k.range {
            line.push_str(&format!(", {}", r.describe()));
        }
        if !k.kinds.is_empty() && k.leaf() != "kind" {
            line.push_str(&format!(" (kind {})", k.kinds.join(", ")));
        }
        outln!("{line}")?;
        outln!("    {}", k.help)?;
        if !k.default.is_empty() {
            let source = if k.source.is_empty() {
                String::new()
            } else {
                format!(" — {}", k.source)
            };
            outln!("    default: {}{source}", k.default)?;
        }
    }
    Ok(())
}
