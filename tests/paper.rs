//! The reproduction report's qualitative verdicts are a regression test: a
//! reduced Fig. 4 (2000–8000 rpm in the paper's 20 rpm steps, 301 speeds,
//! 903 members) must still find every trend of Fig. 4 that the committed
//! results/paper/numbers.json calls reproduced or the same trend, so a change
//! that breaks one fails here. (A narrower step would step over narrow
//! features: at 40 rpm the improved model's back-contact window at 3540 rpm
//! falls between two speeds.)

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn gearsweep(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gearsweep"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("the binary runs")
}

fn claims(path: &Path) -> Vec<Value> {
    let text =
        std::fs::read_to_string(path).unwrap_or_else(|_| panic!("{} missing", path.display()));
    serde_json::from_str(&text).expect("numbers.json is JSON")
}

#[test]
fn reduced_fig4_keeps_the_reports_trend_verdicts() {
    let devices = gearsweep(&["devices"]);
    if String::from_utf8_lossy(&devices.stdout).contains("no GPU adapter") {
        assert!(
            std::env::var("GEARSWEEP_REQUIRE_GPU").is_err(),
            "GEARSWEEP_REQUIRE_GPU is set but no adapter is found"
        );
        eprintln!("skipped: no GPU adapter (the reduced Fig. 4 takes minutes on the CPU)");
        return;
    }
    let committed =
        claims(&Path::new(env!("CARGO_MANIFEST_DIR")).join("results/paper/numbers.json"));
    let out = std::env::temp_dir().join(format!("gearsweep-paper-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = gearsweep(&[
        "paper",
        "--fig",
        "4",
        "--speed-step",
        "20",
        "--speed-max",
        "8000",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(
        run.status.success(),
        "{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    let reduced = claims(&out.join("numbers.json"));
    let mut compared = 0;
    let holds = |c: &Value| c["verdict"] == "reproduced" || c["verdict"] == "same_trend";
    for claim in committed
        .iter()
        .filter(|c| c["kind"] == "trend" && holds(c))
    {
        let id = claim["id"].as_str().expect("id");
        let Some(ours) = reduced.iter().find(|c| c["id"] == claim["id"]) else {
            continue; // Figs. 5–7: not part of the reduced run
        };
        assert!(
            holds(ours),
            "{id}: {} — committed: {} ({}), reduced: {} ({})",
            claim["statement"],
            claim["ours"],
            claim["verdict"],
            ours["ours"],
            ours["verdict"]
        );
        compared += 1;
    }
    assert!(compared >= 2, "only {compared} trend claims compared");
}
