//! The period-1 orbits' column of REPRODUCTION.md (issue 24): each model's
//! period-1 orbit at 2500 rpm, continued both ways over Fig. 4's speed range
//! on the CPU reference (`gearsweep::sweep::orbits`, the defaults of
//! `gearsweep orbits --continue`), and what its changes of stability and its
//! grazings say about the landmark statements: the chaos onsets, the end of
//! 100 % tooth-surface meshing and the first back contact.

use std::collections::BTreeMap;

use anyhow::Result;

use gearsweep::backend::cpu::CpuBackend;
use gearsweep::model::{Config, Variant};
use gearsweep::sweep::orbits::{
    self, Afterwards, BranchEvent, ContinuationOptions, ShootingOptions,
};

/// The speed the branches start from, rpm (the period-1 orbit exists there
/// in every model at the defaults: results/orbits).
const START_RPM: f64 = 2500.0;

/// Statement id → what the period-1 orbit of its model says, for the
/// onsets, full-meshing and first-back-contact statements of Fig. 4.
pub fn orbit_column(base: &Config, range_rpm: (f64, f64)) -> Result<BTreeMap<String, String>> {
    let models = [Variant::Traditional, Variant::Compared, Variant::Improved];
    let configs: Vec<Config> = models
        .iter()
        .map(|&model| {
            let mut c = base.clone();
            c.run.model = model;
            c.run.speed_rpm = START_RPM;
            c
        })
        .collect();
    let then = Afterwards {
        continuation: Some(ContinuationOptions {
            range_rpm,
            ..ContinuationOptions::default()
        }),
        ..Afterwards::default()
    };
    let report = orbits::run(
        &mut CpuBackend,
        &configs,
        &ShootingOptions::default(),
        &then,
        &|_| {},
    )?;
    let mut column = BTreeMap::new();
    for model in models {
        let mut events: Vec<&BranchEvent> = report
            .branches
            .iter()
            .filter(|b| b.model == model.name() && b.period == 1)
            .flat_map(|b| &b.events)
            .collect();
        events.sort_by(|a, b| a.speed_rpm.total_cmp(&b.speed_rpm));
        let name = model.name();
        column.insert(format!("fig4.onset.{name}"), stability_changes(&events));
        let full = grazing(&events, "100 % tooth-surface meshing").map_or_else(
            || "full meshing nowhere on the branch".to_string(),
            |text| format!("full meshing below {text}"),
        );
        let full_id = match model {
            Variant::Traditional => "fig4.full_surface.traditional_never".to_string(),
            _ => format!("fig4.full_surface.{name}"),
        };
        column.insert(full_id, full);
        let back = grazing(&events, "back contact").map_or_else(
            || "no back contact on the branch".to_string(),
            |text| format!("back contact from {text}"),
        );
        column.insert(format!("fig4.first_back.{name}"), back);
    }
    Ok(column)
}

/// The branch's changes of stability in ascending speed ("period doubling
/// at 2924.06 rpm, …"), or that there are none.
/// The two directions of a branch meet where it started and may both see
/// an event near there: one of a kind within 0.5 rpm is the same event.
fn stability_changes(events: &[&BranchEvent]) -> String {
    let mut seen: Vec<(&str, f64)> = Vec::new();
    for e in events
        .iter()
        .filter(|e| !e.kind.starts_with("grazing") && !e.kind.starts_with("discontinuity"))
    {
        let kind = short_kind(&e.kind);
        if !seen
            .iter()
            .any(|(k, v)| *k == kind && (v - e.speed_rpm).abs() < 0.5)
        {
            seen.push((kind, e.speed_rpm));
        }
    }
    let changes: Vec<String> = seen
        .iter()
        .map(|(kind, speed)| format!("{kind} at {speed:.2} rpm"))
        .collect();
    if changes.is_empty() {
        "the period-1 orbit keeps its stability over the range".to_string()
    } else {
        format!("period-1 orbit: {}", changes.join(", "))
    }
}

/// "period doubling (−1) (located to 0.01 rpm)" → "period doubling".
fn short_kind(kind: &str) -> &str {
    kind.split(" (").next().unwrap_or(kind)
}

/// The lowest grazing of `contact` on the branch: "2200.34 rpm", or "about
/// 2226 rpm (not located)" where bisection found no orbit in between.
fn grazing(events: &[&BranchEvent], contact: &str) -> Option<String> {
    let prefix = format!("grazing: {contact},");
    events
        .iter()
        .find(|e| e.kind.starts_with(&prefix))
        .map(|e| match e.kind.contains("not located") {
            true => format!("about {:.0} rpm (not located)", e.speed_rpm),
            false => format!("{:.2} rpm", e.speed_rpm),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn event(kind: &str, speed_rpm: f64) -> BranchEvent {
        BranchEvent {
            kind: kind.to_string(),
            speed_rpm,
            between: (0, 1),
        }
    }

    #[test]
    fn the_column_names_the_changes_of_stability_and_the_lowest_grazing() {
        let events = [
            event(
                "grazing: 100 % tooth-surface meshing, present below (located to 0.01 rpm)",
                2200.343,
            ),
            event("period doubling (−1) (located to 0.01 rpm)", 2997.668),
            event(
                "discontinuity of the map (a stage crosses a contact switch): stepped across",
                3100.0,
            ),
            event(
                "Neimark–Sacker (complex pair) (located to 0.01 rpm)",
                11290.659,
            ),
            event(
                "grazing: bearing x1 on its race at every step, present above (not located: …)",
                11307.4,
            ),
        ];
        let refs: Vec<&BranchEvent> = events.iter().collect();
        assert_eq!(
            stability_changes(&refs),
            "period-1 orbit: period doubling at 2997.67 rpm, Neimark–Sacker at 11290.66 rpm"
        );
        assert_eq!(
            grazing(&refs, "100 % tooth-surface meshing").as_deref(),
            Some("2200.34 rpm")
        );
        assert_eq!(grazing(&refs, "back contact"), None);
        let unlocated = [event(
            "grazing: back contact, present above (not located: no orbit)",
            6040.4,
        )];
        let refs: Vec<&BranchEvent> = unlocated.iter().collect();
        assert_eq!(
            grazing(&refs, "back contact").as_deref(),
            Some("about 6040 rpm (not located)")
        );
        assert_eq!(
            stability_changes(&refs),
            "the period-1 orbit keeps its stability over the range"
        );
    }
}
