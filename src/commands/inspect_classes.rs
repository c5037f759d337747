//! `gearsweep inspect` of a sweep file: the response classes as the file
//! recorded them and as this build's rule (src/analysis/classify.rs)
//! derives them again from the same records — the kept Poincaré points, the
//! recorded ranges and the LLE with its error — so a change of the rule can
//! be counted on a committed record without integrating anything.

use std::collections::BTreeMap;
use std::path::Path;

use prost::Message;
use serde_json::json;

use gearsweep::output::schema::MemberSummary;
use gearsweep::output::sweep_read::sweep_file_of;
use gearsweep::sweep::records::class_label;

use crate::commands::out::outln;

/// Tallies of the classes, as recorded and as re-derived, and the moves
/// between them.
#[derive(Default)]
pub struct ClassTallies {
    pub recorded: BTreeMap<String, u64>,
    pub rederived: BTreeMap<String, u64>,
    /// (recorded, re-derived) → members, for the members that moved.
    pub moves: BTreeMap<(String, String), u64>,
}

/// The tallies of a sweep file's members; None when `bytes` is not a sweep
/// file with its configuration (a run file, say).
pub fn tallies(bytes: &[u8], path: &Path) -> Option<ClassTallies> {
    let file = sweep_file_of(bytes, path).ok()?;
    let config = file.config?;
    let mut recorded_labels: BTreeMap<u64, String> = BTreeMap::new();
    for message in mcap::MessageStream::new(bytes).ok()? {
        let message = message.ok()?;
        if message.channel.topic == "/sweep/member" {
            let m = MemberSummary::decode(&message.data[..]).ok()?;
            let label = if m.asymmetric && !m.diverged {
                format!("{} (asymmetric)", m.class)
            } else {
                m.class.clone()
            };
            recorded_labels.insert(m.index, label);
        }
    }
    if recorded_labels.is_empty() {
        return None;
    }
    let mut t = ClassTallies::default();
    for record in &file.records {
        let metrics = record.metrics(config.run.poincare_tolerance, &config.analysis);
        let now = class_label(metrics.class, metrics.symmetric);
        let before = recorded_labels
            .get(&record.spec.index)
            .cloned()
            .unwrap_or_else(|| "(none)".to_string());
        *t.recorded.entry(before.clone()).or_insert(0) += 1;
        *t.rederived.entry(now.clone()).or_insert(0) += 1;
        if before != now {
            *t.moves.entry((before, now)).or_insert(0) += 1;
        }
    }
    Some(t)
}

fn joined(tally: &BTreeMap<String, u64>) -> String {
    tally
        .iter()
        .map(|(class, n)| format!("{class} {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Prints the tallies of a sweep file and puts them into `doc` as
/// `classes` (docs/OUTPUT.md); nothing for another file.
pub fn print(bytes: &[u8], path: &Path, doc: &mut serde_json::Map<String, serde_json::Value>) {
    let Some(t) = tallies(bytes, path) else {
        return;
    };
    let moved: u64 = t.moves.values().sum();
    outln!("  response classes as recorded: {}", joined(&t.recorded));
    outln!(
        "  re-derived by this build's rule from the same records ({moved} member(s) move): {}",
        joined(&t.rederived)
    );
    let mut moves: Vec<(&(String, String), &u64)> = t.moves.iter().collect();
    moves.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
    for ((before, now), n) in &moves {
        outln!("    {before} → {now}: {n}");
    }
    doc.insert(
        "classes".into(),
        json!({
            "recorded": t.recorded,
            "rederived": t.rederived,
            "moved": moved,
            "moves": moves
                .iter()
                .map(|((before, now), n)| json!({"recorded": before, "rederived": now, "members": n}))
                .collect::<Vec<_>>(),
        }),
    );
}
