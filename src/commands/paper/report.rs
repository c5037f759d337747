//! `REPRODUCTION.md` from the claims and the runtimes, and `runtimes.json`.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;

use gearsweep::model::Config;
use gearsweep::output::run_file::now_utc;
use gearsweep::paper::calibrate::set_of;
use gearsweep::paper::{Claim, Verdict};

use crate::commands::command_line;

/// Seconds per figure of each backend that ran into one directory.
pub(super) type Runtimes = BTreeMap<String, BTreeMap<String, f64>>;

/// Runtimes of every backend that ran into this directory (s per figure).
pub(super) fn update_runtimes(
    out: &Path,
    backend: &str,
    seconds: &BTreeMap<String, f64>,
) -> Result<Runtimes> {
    let path = out.join("runtimes.json");
    let mut all: Runtimes = gearsweep::output::reader::read_text(&path)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    all.insert(backend.to_string(), seconds.clone());
    gearsweep::output::plot::write_text(&path, &serde_json::to_string_pretty(&all)?)?;
    Ok(all)
}

fn git_commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".to_string())
}

/// Whether `c` is one of the paper's conclusions (not a figure's statement).
pub(super) fn is_conclusion(c: &Claim) -> bool {
    c.figure.starts_with("conclusion")
}

/// What a REPRODUCTION.md is of, beyond this run's claims.
pub(super) struct Edition {
    /// The `--config` file: its name, and, when its header labels it
    /// FITTED, the figures its search scored ("4" or "4-7",
    /// `gearsweep::paper::calibrate::figures_of_header`).
    pub config: Option<(String, Option<&'static str>)>,
    /// The claims of the `--baseline` run (the defaults'), set beside.
    pub baseline: Option<Vec<Claim>>,
    /// Markdown of the `--calibration` directory's tables.
    pub calibration: String,
    /// Where the runs start and how the shadow starts ([`subspace`]).
    pub subspace: String,
    /// Whether the configuration keeps Table 1 ([`table1`]).
    pub table1: String,
    /// Whether the report gives every statement a cause (the third
    /// edition: the defaults' run with `--fig all`).
    pub causes: bool,
}

/// The report's sentence on Table 1: none when the configuration keeps its
/// printed values, else the "contradicts Table 1" label
/// (gearsweep::paper::table1).
pub(super) fn table1(config: &gearsweep::model::Config) -> String {
    if gearsweep::paper::table1::departures(config).is_empty() {
        String::new()
    } else {
        format!(
            "**Table 1:** {}. ",
            gearsweep::paper::table1::provenance_label(config)
        )
    }
}

/// The report's sentence on the symmetric subspace: the `[start]` offsets
/// and the shadow's direction of `config` (docs/MODEL.md, "Off the
/// symmetric subspace").
pub(super) fn subspace(config: &gearsweep::model::Config) -> String {
    let moved: Vec<String> = config
        .start
        .named()
        .iter()
        .filter(|(_, value, _)| *value != 0.0)
        .map(|(name, value, _)| format!("`{name}` = {value}"))
        .collect();
    let start = if moved.is_empty() {
        "Every run starts on the symmetric subspace x2 = −x1, y2 = −y1 (no `[start]` offset)"
            .to_string()
    } else {
        format!(
            "Every run starts off the symmetric subspace x2 = −x1, y2 = −y1 by {}",
            moved.join(", ")
        )
    };
    let shadow = match config.analysis.lyapunov_shadow {
        gearsweep::model::params::ShadowDirection::Full => {
            "the Lyapunov shadow starts along r and the common mode (`analysis.lyapunov_shadow = \"full\"`)"
        }
        gearsweep::model::params::ShadowDirection::Symmetric => {
            "the Lyapunov shadow starts along r alone (`analysis.lyapunov_shadow = \"symmetric\"`)"
        }
    };
    format!("{start}, and {shadow}; docs/MODEL.md, \"Off the symmetric subspace\", says why and what it changes. ")
}

impl Edition {
    /// The figures the search behind a FITTED `--config` scored ("4" for
    /// any other file: its statements of Figs. 5–7 were never fitted).
    fn figures(&self) -> &'static str {
        match &self.config {
            Some((_, Some(figures))) => figures,
            _ => "4",
        }
    }

    fn heading(&self) -> String {
        match &self.config {
            Some((name, _)) => format!("`{name}`"),
            None => "defaults".to_string(),
        }
    }
}

fn provenance(edition: &Edition) -> String {
    match &edition.config {
        None => format!(
            "Every value comes from the defaults of docs/MODEL.md; nothing is tuned per figure. {}",
            edition.subspace
        ),
        Some((name, fitted)) => format!(
            "Every value comes from `{name}` over the defaults of docs/MODEL.md; nothing is tuned per figure. {}{}{}{}",
            edition.subspace,
            edition.table1,
            match fitted {
                Some("4-7") => "That configuration is **FITTED**: `gearsweep calibrate` chose it for its score on the fit set of the Figs. 4–7 statements (its header says how), so a reproduced *fit* statement shows only that the fit worked; the *held-out* statements are the prediction. ",
                Some(_) => "That configuration is **FITTED**: `gearsweep calibrate` chose it for its score on the fit set of the Fig. 4 statements (its header says how), so a reproduced *fit* statement shows only that the fit worked; the *held-out* statements are the prediction, and *not scored* ones (Figs. 5–7) were never seen by the search. ",
                None => "",
            },
            if edition.baseline.is_some() {
                "The *defaults* column is the `--baseline` run of the documented defaults (its own REPRODUCTION.md says how it was made). "
            } else {
                ""
            }
        ),
    }
}

/// Text of `REPRODUCTION.md`, from the claims and the runtimes.
pub(super) fn report(
    claims: &[Claim],
    runtimes: &Runtimes,
    backend: &str,
    speed_step: f64,
    edition: &Edition,
    orbit_column: &std::collections::BTreeMap<String, String>,
) -> String {
    let mut s = String::new();
    s.push_str("# Reproducing Yu, Wang & Ren: what `gearsweep paper` finds\n\n");
    if edition.causes {
        s.push_str("*Third edition: every statement with a cause (\"A cause for every statement\" below): reproduced, multistable over initial states off the symmetric subspace, reproduced under a labelled fit, the same trend, or not reproduced for want of a definition, for a structural reason, or unexplained.*\n\n");
    }
    if edition.baseline.is_some() {
        s.push_str("*Second edition: the defaults and a calibrated configuration side by side, with the calibration's fit/held-out split, the readings × statements screening and each statement's robustness over initial states.*\n\n");
    }
    s.push_str(&format!(
        "Generated by `{}` at commit {} on {} (UTC), Fig. 4 on the {backend} backend with {speed_step} rpm steps, Figs. 5–7 on the CPU reference (f64). \
{}\
Numbers are in `numbers.json`; plots and one MCAP per figure in `fig4/` … `fig7/` \
(the MCAP files, 28–31 MB each, are not committed: this command rebuilds them). \
Verdicts: *reproduced* (a number within the stated tolerance, or a relation that holds), \
*same trend* (the direction agrees, the value does not), *not reproduced*. \
Speeds count as reproduced within two speed steps; chaos means an LLE above {} per mesh period \
(docs/MODEL.md, \"Analyses of a sweep\").\n\n",
        command_line().replace('\n', " "),
        git_commit(),
        now_utc(),
        provenance(edition),
        Config::default().analysis.chaos_lle_per_cycle
    ));
    let table = |title: &str, filter: &dyn Fn(&Claim) -> bool| match &edition.baseline {
        Some(baseline) => two_columns(
            title,
            claims,
            (baseline, edition.figures()),
            &edition.heading(),
            filter,
        ),
        None => section(title, claims, filter, orbit_column),
    };
    s.push_str(&table(
        "The paper's quantitative statements",
        &|c: &Claim| !is_conclusion(c),
    ));
    s.push_str(&table("The paper's conclusions", &is_conclusion));
    s.push_str(&conclusion_rows(claims));
    let counts = [
        Verdict::Reproduced,
        Verdict::SameTrend,
        Verdict::NotReproduced,
    ]
    .map(|v| (v, claims.iter().filter(|c| c.verdict == v).count()));
    s.push_str(&format!(
        "In all{}: {} reproduced, {} same trend, {} not reproduced, of {} statements.\n\n",
        if edition.baseline.is_some() {
            format!(" with {}", edition.heading())
        } else {
            String::new()
        },
        counts[0].1,
        counts[1].1,
        counts[2].1,
        claims.len()
    ));
    if let Some(baseline) = &edition.baseline {
        s.push_str(&split_counts(
            claims,
            (baseline, edition.figures()),
            &edition.heading(),
        ));
    }
    s.push_str(&edition.calibration);
    s.push_str(WHY_THE_NUMBERS_DIFFER);
    s.push_str(&runtime_table(runtimes));
    s
}

/// One table of the claims that `filter` keeps, numbered from 1; with
/// `orbit_column`, a last column of what the period-1 orbits say (issue 24).
fn section(
    title: &str,
    claims: &[Claim],
    filter: &dyn Fn(&Claim) -> bool,
    orbit_column: &std::collections::BTreeMap<String, String>,
) -> String {
    let with_orbits = claims
        .iter()
        .filter(|c| filter(c))
        .any(|c| orbit_column.contains_key(&c.id));
    let mut t =
        format!("## {title}\n\n| # | statement | paper | ours | verdict | why it differs |");
    t.push_str(if with_orbits {
        " the period-1 orbit, continued |\n|---|---|---|---|---|---|---|\n"
    } else {
        "\n|---|---|---|---|---|---|\n"
    });
    for (n, c) in claims.iter().filter(|c| filter(c)).enumerate() {
        let place = if is_conclusion(c) {
            c.figure.clone()
        } else {
            format!("Fig. {}", c.figure)
        };
        t.push_str(&format!(
            "| {} | {} ({place}) | {} | {} | **{}** | {} |",
            n + 1,
            c.statement,
            c.paper,
            c.ours,
            c.verdict.text(),
            c.reason
        ));
        if with_orbits {
            let said = orbit_column.get(&c.id).map_or("", String::as_str);
            t.push_str(&format!(" {said} |"));
        }
        t.push('\n');
    }
    t.push('\n');
    t
}

/// One table of the claims that `filter` keeps, this run's beside the
/// baseline's, with each statement's set in the calibration.
fn two_columns(
    title: &str,
    claims: &[Claim],
    (baseline, figures): (&[Claim], &str),
    heading: &str,
    filter: &dyn Fn(&Claim) -> bool,
) -> String {
    let mut t = format!("## {title}\n\n| # | statement | set | paper | defaults | verdict | {heading} | verdict | why {heading} differs |\n|---|---|---|---|---|---|---|---|---|\n");
    for (n, c) in claims.iter().filter(|c| filter(c)).enumerate() {
        let place = if is_conclusion(c) {
            c.figure.clone()
        } else {
            format!("Fig. {}", c.figure)
        };
        let (ours, verdict) = baseline
            .iter()
            .find(|b| b.id == c.id)
            .map_or(("–", "–"), |b| (b.ours.as_str(), b.verdict.text()));
        t.push_str(&format!(
            "| {} | {} ({place}) | {} | {} | {ours} | {verdict} | {} | **{}** | {} |\n",
            n + 1,
            c.statement,
            set_of(&c.id, figures),
            c.paper,
            c.ours,
            c.verdict.text(),
            c.reason
        ));
    }
    t.push('\n');
    t
}

/// Reproduced statements per set of the calibration, baseline against this run.
fn split_counts(claims: &[Claim], (baseline, figures): (&[Claim], &str), heading: &str) -> String {
    let mut t = format!("| set | statements | reproduced (defaults) | reproduced ({heading}) |\n|---|---|---|---|\n");
    let sets: &[&str] = if figures == "4-7" {
        &["fit", "held out"]
    } else {
        &["fit", "held out", "not scored"]
    };
    for &set in sets {
        let in_set = |c: &&Claim| set_of(&c.id, figures) == set;
        let reproduced = |of: &[Claim]| {
            of.iter()
                .filter(in_set)
                .filter(|c| c.verdict == Verdict::Reproduced)
                .count()
        };
        t.push_str(&format!(
            "| {set} | {} | {} | {} |\n",
            claims.iter().filter(in_set).count(),
            reproduced(baseline),
            reproduced(claims)
        ));
    }
    t.push('\n');
    t
}

/// The statements above that the conclusions also rest on, by their row.
fn conclusion_rows(claims: &[Claim]) -> String {
    let figures: Vec<&Claim> = claims.iter().filter(|c| !is_conclusion(c)).collect();
    let row = |id: &str| -> String {
        figures
            .iter()
            .position(|c| c.id == id)
            .map(|i| format!("{} ({})", i + 1, figures[i].verdict.text()))
            .unwrap_or_else(|| "-".to_string())
    };
    format!(
        "Conclusion 1 is a modelling statement; its checkable part is that the pressure angle varies \
only where it is modelled: statement {}. Conclusion 2 also rests on statements {} (DTE amplitude), \
{} (LDMF), {} (100 % tooth-surface meshing of the improved model) and {} (earlier back meshing); \
conclusion 3 on statements {} and {} (Figs. 6–7).\n\n",
        row("fig5.traditional_alpha_constant"),
        row("fig4.dte.dynamic_geometry_raises"),
        row("fig4.ldmf.friction_raises"),
        row("fig4.full_surface.improved"),
        row("fig4.first_back.earlier_with_dynamic_geometry"),
        row("fig6.poincare_disperse"),
        row("fig7.regular_to_chaotic"),
    )
}

const WHY_THE_NUMBERS_DIFFER: &str = "## Why the numbers differ\n\n\
The paper does not give the static transmission error amplitude A_e, the shape of the \
stiffness variation, the friction law and its lubricant, the face width, the addendum, \
the Weierstrass–Mandelbrot frequency range and argument, the initial state or the length \
of the transient; docs/MODEL.md lists the values used here, with their sources, and the \
printing errors corrected. The chaos onsets, the back-contact speeds and the multi-period \
windows are bifurcation points of a multistable system: they move with each of those values \
(see \"Values the paper leaves out\" below) and, near them, with the initial state. The paper's Figs. 6–7 \
\"amplitudes\" are read as peak-to-peak values, and its Lyapunov exponents carry no unit: ours \
are given per second and per mesh period. Its classification of Fig. 5 (quasi-periodic, \
chaotic, multi-cycle) is by eye; ours is the rule of docs/MODEL.md.\n\n";

fn runtime_table(runtimes: &Runtimes) -> String {
    let mut s = String::from("## Runtime\n\n| backend | figure | seconds |\n|---|---|---|\n");
    for (b, figures) in runtimes {
        for (figure, secs) in figures {
            s.push_str(&format!("| {b} | {figure} | {secs:.1} |\n"));
        }
    }
    s.push_str("\n(each backend's row is from its own `gearsweep paper` run into this directory; Figs. 5–7 always run on the CPU reference)\n\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use gearsweep::paper::statements::Kind;

    #[test]
    fn a_configuration_off_table_1_is_labelled_in_the_report() {
        let mut config = gearsweep::model::Config::default();
        assert_eq!(table1(&config), "");
        config.gear.inertia_2_kg_m2 = 0.002;
        assert_eq!(
            table1(&config),
            "**Table 1:** contradicts Table 1: gear.inertia_2_kg_m2 = 0.002 (printed 0.1 kg m²). "
        );
    }

    fn claim(id: &str, figure: &str, ours: &str, verdict: Verdict) -> Claim {
        Claim {
            id: id.into(),
            figure: figure.into(),
            kind: Kind::Value,
            statement: format!("statement {id}"),
            paper: "paper".into(),
            ours: ours.into(),
            verdict,
            reason: String::new(),
        }
    }

    #[test]
    fn the_second_edition_sets_each_statement_beside_the_baseline_with_its_set() {
        let ids = [
            ("fig4.onset.traditional", "4"),
            ("fig4.onset.improved", "4"),
            ("fig5.traditional_alpha_constant", "5"),
        ];
        let baseline: Vec<Claim> = ids
            .iter()
            .map(|(id, f)| claim(id, f, "base", Verdict::NotReproduced))
            .collect();
        let ours: Vec<Claim> = ids
            .iter()
            .map(|(id, f)| claim(id, f, "ours", Verdict::Reproduced))
            .collect();
        let table = two_columns("T", &ours, (&baseline, "4"), "`c.toml`", &|_| true);
        assert!(
            table.contains("| defaults | verdict | `c.toml` | verdict |"),
            "{table}"
        );
        assert!(
            table.contains("| 1 | statement fig4.onset.traditional (Fig. 4) | fit | paper | base | not reproduced | ours | **reproduced** |"),
            "{table}"
        );
        assert!(table.contains("(Fig. 4) | held out |"), "{table}");
        assert!(table.contains("(Fig. 5) | not scored |"), "{table}");
        let counts = split_counts(&ours, (&baseline, "4"), "`c.toml`");
        assert!(counts.contains("| fit | 1 | 0 | 1 |"), "{counts}");
        assert!(counts.contains("| held out | 1 | 0 | 1 |"), "{counts}");
        assert!(counts.contains("| not scored | 1 | 0 | 1 |"), "{counts}");
    }
}
