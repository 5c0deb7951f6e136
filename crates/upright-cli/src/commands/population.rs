//! `upright population`: Monte-Carlo passengers, one row each, and a summary of
//! who loses balance by group (share with a 95 % Wilson interval, foot-off
//! quantiles). Rows stream like `upright sweep`'s (crate::batch).

use crate::args::PopulationArgs;
use crate::batch::{
    exit_if_interrupted, load_base, pool, push_case, push_outcome_fields, stream_rows, Tally,
};
use crate::error::{CliError, CliResult};
use crate::load::load_population;
use crate::output::atomic::write_atomic;
use crate::output::csv::field;
use crate::output::csv::row;
use crate::output::numbers::{num, push_display, push_num};
use anyhow::Context;
use upright::batch::{GroupSummary, Summary, PERSON_COLUMNS, QUANTILES};
use upright::Facing;

/// The summary as CSV.
pub fn summary_csv(lines: &[GroupSummary]) -> String {
    let mut header: Vec<String> = [
        "group",
        "n",
        "lost",
        "invalid",
        "share_lost",
        "ci95_low",
        "ci95_high",
    ]
    .map(String::from)
    .to_vec();
    for q in QUANTILES {
        header.push(format!("foot_off_q{:02}_s", (q * 100.0).round() as u32));
    }
    let mut out = row(header);
    for l in lines {
        let mut fields = vec![
            l.group.clone(),
            l.n.to_string(),
            l.lost.to_string(),
            l.invalid.to_string(),
            num(l.share_lost),
            num(l.ci_95.0),
            num(l.ci_95.1),
        ];
        fields.extend(
            l.foot_off_quantiles_s
                .iter()
                .map(|q| q.map(num).unwrap_or_default()),
        );
        out.push_str(&row(fields));
    }
    out
}

/// The summary for people.
pub fn summary_text(lines: &[GroupSummary]) -> String {
    let mut out = format!(
        "{:<14} {:>9} {:>9} {:>22} {:>26}\n",
        "group", "n", "lost", "share lost (95% CI)", "foot-off q05/q50/q95 [s]"
    );
    // A group whose every case was invalid has no share: "-", never "NaN%".
    let pct = |x: f64| {
        if x.is_finite() {
            format!("{:.1}", 100.0 * x)
        } else {
            "-".to_string()
        }
    };
    for l in lines {
        let q = |i: usize| l.foot_off_quantiles_s[i].map_or("-".to_string(), |t| format!("{t:.3}"));
        out.push_str(&format!(
            "{:<14} {:>9} {:>9} {:>6}% ({:>5}–{:>5}%) {:>26}\n",
            l.group,
            l.n,
            l.lost,
            pct(l.share_lost),
            pct(l.ci_95.0),
            pct(l.ci_95.1),
            format!("{}/{}/{}", q(0), q(2), q(4)),
        ));
    }
    out
}

/// Runs the command.
pub fn run(args: &PopulationArgs) -> CliResult {
    if args.n == 0 {
        return Err(CliError::Input(
            "--n 0: no passengers to draw\n  fix: give --n 1 or more, e.g. --n 10000".into(),
        ));
    }
    crate::batch::limits::check_count(
        args.n.into(),
        args.yes,
        &format!("--n {}: the population has", args.n),
        "give a smaller --n",
    )?;
    let pool = pool(args.run.threads)?;
    let loaded = load_base(&args.scenario, &args.run)?;
    let population = load_population(&loaded, &args.group)?;
    if let Some(path) = &args.summary {
        crate::output::atomic::check_file("--summary", path)?;
    }
    let base = &loaded.scenario;
    let names = population.group_names();
    let header = format!(
        "case,{},{}\n",
        PERSON_COLUMNS.join(","),
        upright::batch::outcome_header()
    );
    // Each group's CSV field, quoted once.
    let group_fields: Vec<String> = names.iter().map(|n| field(n)).collect();
    let mut summary = Summary::new(names.clone());
    let mut tally = Tally::default();
    let seed = args.seed;
    let streamed = stream_rows(
        &pool,
        args.n,
        args.run.output.as_deref(),
        &header,
        "population",
        |i, out| {
            let person = population.draw(seed, i);
            out.push(person.scenario(base));
            let values = person.row_values(out.last().expect("just pushed"));
            (Ok(()), (person, values))
        },
        |i, (person, values), r, line| {
            push_case(line, i);
            line.push(',');
            line.push_str(&group_fields[person.group]);
            line.push(',');
            match person.facing {
                Facing::Degrees(d) => push_display(line, d),
                f => line.push_str(&f.name()),
            }
            for v in values {
                line.push(',');
                push_num(line, v);
            }
            line.push(',');
            push_outcome_fields(line, &r);
            line.push('\n');
            (person.group, r)
        },
        |i, (group, r)| {
            tally.add(i, &r);
            summary.add(group, r.as_ref().ok().map(|c| c.foot_off_s()));
        },
    )?;
    tally.report("population", &streamed, pool.current_num_threads());
    let lines = summary.lines();
    let text = summary_text(&lines);
    crate::batch::show_summary(&text, args.run.output.is_some())?;
    if let Some(path) = &args.summary {
        write_atomic(path, summary_csv(&lines).as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    // Built only when written (not for a pipe or /dev/stdout, which get no sidecar):
    // it holds the resolved scenario, every sample of a log.
    let sidecar = args.run.output.as_deref();
    if sidecar.is_some_and(|p| !crate::output::atomic::is_special(p)) {
        crate::output::provenance::write_meta(
            args.run.output.as_deref(),
            &crate::output::provenance::meta(
                "population",
                &loaded,
                args.n,
                streamed.done,
                serde_json::json!({ "seed": seed, "n": args.n, "groups": names }),
            ),
        )?;
    }
    exit_if_interrupted(&streamed, args.n, args.run.output.as_deref())?;
    if let Some(dir) = &args.run.plot {
        let subtitle = format!(
            "{} passengers, seed {}: foot-off time 5/25/50/75/95 % (box) and share lost with its 95 % interval",
            args.n, args.seed
        );
        let written = crate::plot::sweep::write_population(dir, &loaded.name, &subtitle, &lines)
            .with_context(|| format!("writing figures to {}", dir.display()))?;
        errln!("wrote {} figures to {}", written.len(), dir.display());
    }
    Ok(())
}
