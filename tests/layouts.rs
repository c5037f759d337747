//! The shipped Foxglove layouts load in current Foxglove: every panel is
//! titled by `foxglovePanelTitle` (current versions read it; `title` is
//! deprecated and kept for older ones and Lichtblick), and the playback's
//! `messageOrder` is one the player takes (`receiveTime`, the MCAP log
//! time, or `headerStamp`; "logTime" is none).

use serde_json::Value;

#[test]
fn the_layouts_use_keys_current_foxglove_reads() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("layouts");
    for name in ["sweep.json", "simulate.json"] {
        let text = std::fs::read_to_string(root.join(name)).expect("layout");
        let layout: Value = serde_json::from_str(&text).expect("JSON");
        let order = layout["playbackConfig"]["messageOrder"]
            .as_str()
            .unwrap_or("");
        assert!(
            ["receiveTime", "headerStamp"].contains(&order),
            "{name}: messageOrder {order:?}"
        );
        let panels = layout["configById"].as_object().expect("configById");
        let mut titled = 0;
        for (id, config) in panels {
            if let Some(title) = config.get("title") {
                assert_eq!(
                    config.get("foxglovePanelTitle"),
                    Some(title),
                    "{name}: {id} has a title but no foxglovePanelTitle"
                );
                titled += 1;
            }
        }
        assert!(titled >= 3, "{name}: {titled} titled panels");
    }
}

/// A panel that plots an LLE field says it needs `--lyapunov`: without it
/// the record holds NaN (no points), which an untitled panel would leave
/// unexplained.
#[test]
fn a_panel_plotting_the_lle_says_it_needs_lyapunov() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("layouts");
    let mut found = 0;
    for name in ["sweep.json", "simulate.json"] {
        let text = std::fs::read_to_string(root.join(name)).expect("layout");
        let layout: Value = serde_json::from_str(&text).expect("JSON");
        for (id, config) in layout["configById"].as_object().expect("configById") {
            let plots_lle = config["paths"].as_array().is_some_and(|paths| {
                paths.iter().any(|p| {
                    p["value"]
                        .as_str()
                        .is_some_and(|v| v.contains(".lyapunov_"))
                })
            });
            if plots_lle {
                found += 1;
                let title = config["foxglovePanelTitle"].as_str().unwrap_or("");
                assert!(
                    title.contains("--lyapunov"),
                    "{name}: {id} is titled {title:?}"
                );
            }
        }
    }
    assert!(found >= 1, "no layout plots the LLE");
}
