//! The command line: bad input exits 2 naming the parameter and leaves no file;
//! the MCAP file reads back through an independent reader (Python `mcap` with
//! protobuf decoding through the schema stored in the file).

mod common;

use std::path::Path;
use std::process::Command;

use gearsweep::backend::cpu;
use gearsweep::model::Variant;
use serde_json::Value;

use common::{gearsweep, scratch, text};

fn assert_rejected(args: &[&str], names: &str, out: &Path) {
    let output = gearsweep(args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.code(),
        Some(2),
        "{args:?} must exit 2; stderr: {stderr}"
    );
    assert!(
        stderr.contains(names),
        "{args:?}: stderr must name {names:?}: {stderr}"
    );
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "{args:?}: one line expected: {stderr}"
    );
    assert!(!out.exists(), "{args:?} left {}", out.display());
    let mut partial = out.as_os_str().to_owned();
    partial.push(".partial");
    assert!(
        !Path::new(&partial).exists(),
        "{args:?} left a partial file"
    );
}

#[test]
fn bad_values_exit_2_naming_the_parameter_and_write_nothing() {
    let dir = scratch("bad");
    let out = dir.join("run.mcap");
    let out_s = out.to_str().expect("utf-8 path");
    let plot = dir.join("plots");
    let plot_s = plot.to_str().expect("utf-8 path");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--dim", "2.5"],
            "surface.dim_1 (--dim) = 2.5: allowed 1 < D < 2",
        ),
        (&["--dim", "1.0"], "(--dim) = 1"),
        (&["--ra", "-0.1"], "(--ra) = -0.1"),
        (&["--ra", "NaN"], "(--ra) = NaN"),
        (&["--speed", "0"], "(--speed) = 0: allowed > 0"),
        (&["--speed", "-5"], "(--speed) = -5"),
        (&["--speed", "inf"], "(--speed) = inf"),
        (
            &["--steps-per-cycle", "3"],
            "(--steps-per-cycle) = 3: allowed >= 4",
        ),
        (&["--cycles", "0"], "(--cycles) = 0"),
        (&["--format", "png,eps"], "--format = eps"),
    ];
    for (extra, names) in cases {
        let mut args = vec!["simulate", "--out", out_s, "--plot", plot_s];
        args.extend_from_slice(extra);
        assert_rejected(&args, names, &out);
        assert!(!plot.exists(), "{extra:?} created the plot directory");
    }
}

#[test]
fn bad_config_files_exit_2_and_write_nothing() {
    let dir = scratch("config");
    let out = dir.join("run.mcap");
    let out_s = out.to_str().expect("utf-8 path");
    let write = |name: &str, text: &str| -> String {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("write config");
        path.to_str().expect("utf-8").to_string()
    };
    let unknown = write("unknown.toml", "[mesh]\nstiffnes_mean_n_per_m = 3e8\n");
    assert_rejected(
        &["simulate", "--config", &unknown, "--out", out_s],
        "unknown field `stiffnes_mean_n_per_m`",
        &out,
    );
    let nan = write("nan.toml", "[bearing]\nstiffness_n_per_m = nan\n");
    assert_rejected(
        &["simulate", "--config", &nan, "--out", out_s],
        "bearing.stiffness_n_per_m = NaN",
        &out,
    );
    let negative = write("mass.toml", "[gear]\nmass_2_kg = -1.0\n");
    assert_rejected(
        &["simulate", "--config", &negative, "--out", out_s],
        "gear.mass_2_kg = -1",
        &out,
    );
    let missing = dir.join("missing.toml");
    assert_rejected(
        &[
            "simulate",
            "--config",
            missing.to_str().expect("utf-8"),
            "--out",
            out_s,
        ],
        "cannot read --config",
        &out,
    );
    let no_dir = dir.join("no/such/dir/run.mcap");
    assert_rejected(
        &["simulate", "--out", no_dir.to_str().expect("utf-8")],
        "--out",
        &no_dir,
    );
}

#[test]
fn config_prints_a_default_toml_that_reads_back() {
    let output = gearsweep(&["config"]);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).expect("utf-8");
    let parsed = gearsweep::model::Config::from_toml(&text).expect("printed config parses");
    assert_eq!(parsed, gearsweep::model::Config::default());
    for key in [
        "ste_amplitude_um",
        "wm_argument",
        "viscosity_mpa_s",
        "stiffness_wave",
        "load_sharing",
    ] {
        assert!(text.contains(key), "default config must show {key}");
    }
}

/// A number at `keys`; protobuf's JSON mapping writes 64-bit integers as strings.
fn at(json: &Value, keys: &[&str]) -> f64 {
    let value = keys.iter().fold(json, |v, k| &v[*k]);
    match value {
        Value::Number(n) => n.as_f64().expect("finite"),
        Value::String(s) => s
            .parse()
            .unwrap_or_else(|_| panic!("{keys:?} is not a number: {s}")),
        other => panic!("{keys:?} is not a number: {other}"),
    }
}

/// An independent MCAP reader the tests run on the tool's files: without it
/// a test skips with a notice, unless `required_by` is set in the
/// environment (CI sets it), which makes its absence a failure.
struct Reader {
    program: &'static str,
    /// Relative to the crate root.
    script: &'static str,
    /// Arguments of `program` that succeed when the reader can run.
    probe: &'static [&'static str],
    /// Directory that must exist (installed packages), if any.
    installed: Option<&'static str>,
    required_by: &'static str,
    install: &'static str,
}

/// Python `mcap` with protobuf decoding through the schema in the file.
const PYTHON: Reader = Reader {
    program: "python3",
    script: "tests/readers/read_mcap.py",
    probe: &["-c", "import mcap, mcap_protobuf, google.protobuf"],
    installed: None,
    required_by: "GEARSWEEP_REQUIRE_PYTHON",
    install: "pip install mcap mcap-protobuf-support protobuf",
};

/// npm's @mcap/core (what Foxglove reads with) and protobufjs.
const JAVASCRIPT: Reader = Reader {
    program: "node",
    script: "tests/readers/js/read_mcap.mjs",
    probe: &["--version"],
    installed: Some("tests/readers/js/node_modules/@mcap/core"),
    required_by: "GEARSWEEP_REQUIRE_NODE",
    install: "npm ci --prefix tests/readers/js",
};

impl Reader {
    fn available(&self) -> bool {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        self.installed.is_none_or(|dir| root.join(dir).is_dir())
            && Command::new(self.program)
                .args(self.probe)
                .status()
                .map(|s| s.success())
                .unwrap_or(false)
    }

    fn or_skip(&self) -> bool {
        if self.available() {
            return true;
        }
        assert!(
            std::env::var(self.required_by).is_err(),
            "{} is set but {} cannot run {} ({})",
            self.required_by,
            self.program,
            self.script,
            self.install
        );
        eprintln!(
            "skipped: {} cannot run {} ({})",
            self.program, self.script, self.install
        );
        false
    }

    /// The JSON the reader prints for `path`.
    fn read(&self, path: &Path) -> Value {
        let script = Path::new(env!("CARGO_MANIFEST_DIR")).join(self.script);
        let read = Command::new(self.program)
            .arg(&script)
            .arg(path)
            .output()
            .expect("the reader runs");
        assert!(
            read.status.success(),
            "{} failed: {}",
            self.script,
            String::from_utf8_lossy(&read.stderr)
        );
        serde_json::from_str(&String::from_utf8(read.stdout).expect("utf-8"))
            .expect("the reader prints JSON")
    }
}

/// Value of a `label  value` line of the printed summary.
fn printed(stdout: &str, label: &str) -> f64 {
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with(label))
        .unwrap_or_else(|| panic!("no {label} in {stdout}"));
    line[line.find(label).expect("label") + label.len()..]
        .split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number after {label}: {line}"))
}

#[test]
fn mcap_reads_back_through_an_independent_reader() {
    if !PYTHON.or_skip() {
        return;
    }
    let dir = scratch("mcap");
    let out = dir.join("run.mcap");
    let (transient, cycles) = (60u32, 25u32);
    let output = gearsweep(&[
        "simulate",
        "--model",
        "improved",
        "--speed",
        "7000",
        "--transient",
        &transient.to_string(),
        "--cycles",
        &cycles.to_string(),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let stdout = String::from_utf8_lossy(&output.stdout).to_string();

    let json = PYTHON.read(&out);

    // Counts against what the run printed and the run length.
    let states = (cycles * 128) as f64;
    assert_eq!(at(&json, &["counts", "/gear/state"]), states);
    assert_eq!(at(&json, &["counts", "/gear/poincare"]), cycles as f64);
    assert_eq!(at(&json, &["counts", "/run/summary"]), 1.0);
    assert_eq!(at(&json, &["counts", "/run/spectrum"]), 1.0);
    // 5 mesh orders at a resolution of 1/25: 126 bins.
    assert_eq!(
        json["last"]["/run/spectrum"]["amplitude_um"]
            .as_array()
            .map(|a| a.len()),
        Some(126)
    );
    assert!(
        stdout.contains(&format!("{} /gear/state", states as u64)),
        "{stdout}"
    );
    assert_eq!(json["schemas"]["/gear/state"], "gearsweep.GearState");
    assert_eq!(json["has_summary"], Value::Bool(true));
    assert_eq!(json["log_times_monotonic"], Value::Bool(true));
    assert_eq!(json["attachments"][0], "config.toml");
    assert_eq!(json["metadata"]["provenance"]["backend"], "cpu");
    assert_eq!(json["metadata"]["provenance"]["precision"], "f64");

    // The summary message against the printed summary.
    let summary = |field: &str| at(&json, &["last", "/run/summary", field]);
    assert!((summary("dte_pp_um") - printed(&stdout, "DTE peak-to-peak")).abs() < 1e-4);
    assert!((summary("ldmf") - printed(&stdout, "LDMF (max F_p / F_s)")).abs() < 1e-4);
    assert!(
        (100.0 * summary("surface_share") - printed(&stdout, "tooth-surface contact")).abs() < 1e-4
    );
    assert_eq!(
        summary("poincare_distinct"),
        printed(&stdout, "distinct Poincaré points")
    );

    // First and last state against the same run made in-process.
    let mut config = common::config(Variant::Improved, 7000.0);
    config.run.transient_cycles = transient;
    config.run.recorded_cycles = cycles;
    let trajectory = cpu::simulate::<f64>(&config).expect("bounded");
    let first = trajectory.records.first().expect("records");
    let last = trajectory.records.last().expect("records");
    let state = |which: &str, field: &str| at(&json, &[which, "/gear/state", field]);
    assert_eq!(state("first", "dte_um"), first.dte_um);
    assert_eq!(state("last", "dte_um"), last.dte_um);
    assert_eq!(state("last", "mesh_force_n"), last.mesh_force_n);
    assert_eq!(state("last", "alpha_deg"), last.alpha_rad.to_degrees());
    assert_eq!(state("first", "cycle"), transient as f64);
    assert_eq!(state("last", "step"), 127.0);
}

#[test]
fn sweep_rejects_bad_axes_with_exit_2_and_no_file() {
    let dir = scratch("sweep-bad");
    let out = dir.join("sweep.mcap");
    let out_s = out.to_str().expect("utf-8");
    let cases: &[(&[&str], &str)] = &[
        (&["--speed", "5000:1000:10"], "--speed = 5000:1000:10"),
        (&["--speed", "1000:2000:0"], "--speed = 1000:2000:0"),
        (&["--speed", "1000,abc"], "--speed = 1000,abc"),
        (&["--dim", "1.5:2.5:0.5"], "(--dim) = 2"),
        (&["--ra", "-1"], "(--ra) = -1"),
        (&["--speed", "-100:100:50"], "(--speed) = -100"),
        (&["--poincare", "1000000"], "--poincare = 1000000"),
        (&["--format", "jpeg"], "--format = jpeg"),
    ];
    for (extra, names) in cases {
        let mut args = vec!["sweep", "--backend", "cpu", "--out", out_s];
        args.extend_from_slice(extra);
        assert_rejected(&args, names, &out);
    }
}

#[test]
fn cpu_sweep_file_reads_back_through_the_independent_reader() {
    if !PYTHON.or_skip() {
        return;
    }
    let dir = scratch("sweep-read");
    let out = dir.join("sweep.mcap");
    let output = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--model",
        "all",
        "--speed",
        "3000,8000",
        "--transient",
        "20",
        "--cycles",
        "10",
        "--poincare",
        "4",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let json = PYTHON.read(&out);
    assert_eq!(at(&json, &["counts", "/sweep/member"]), 6.0);
    assert_eq!(at(&json, &["counts", "/sweep/poincare"]), 6.0);
    assert_eq!(json["schemas"]["/sweep/member"], "gearsweep.MemberSummary");
    assert_eq!(json["last"]["/sweep/member"]["model"], "improved");
    assert_eq!(at(&json, &["last", "/sweep/member", "speed_rpm"]), 8000.0);
    assert_eq!(
        json["last"]["/sweep/poincare"]["dte_um"]
            .as_array()
            .map(|a| a.len()),
        Some(4)
    );
    assert_eq!(json["metadata"]["provenance"]["backend"], "cpu");
}

/// The text of every `<text>` element of an SVG as plotters writes it.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|element| {
            let body = element.split_once('>')?.1;
            Some(body.split_once("</text>")?.0.trim().to_string())
        })
        .collect()
}

/// The text of a PDF as svg2pdf writes it, one string per content stream:
/// the glyph codes of its string operands (literal or hex, two bytes each,
/// Identity-H) read in order through the font's `ToUnicode` map.
fn pdf_texts(pdf: &[u8]) -> Vec<String> {
    let streams: Vec<Vec<u8>> = split_after(pdf, b"stream")
        .into_iter()
        .filter_map(|rest| {
            let body = rest.strip_prefix(b"\r\n").or(rest.strip_prefix(b"\n"))?;
            let body = &body[..find(body, b"endstream")?];
            Some(miniz_oxide::inflate::decompress_to_vec_zlib(body).unwrap_or(body.to_vec()))
        })
        .collect();
    let mut unicode: std::collections::BTreeMap<u16, String> = Default::default();
    for cmap in streams.iter().map(|s| String::from_utf8_lossy(s)) {
        for section in cmap.split("beginbfchar").skip(1) {
            let section = section.split("endbfchar").next().unwrap_or("");
            let hex: Vec<u16> = section
                .split(['<', '>'])
                .map(str::trim)
                .filter(|t| !t.is_empty())
                .map(|t| u16::from_str_radix(t, 16).unwrap_or(0))
                .collect();
            for pair in hex.chunks(2) {
                unicode.insert(pair[0], String::from_utf16_lossy(&pair[1..]));
            }
        }
    }
    streams
        .iter()
        .filter(|s| find(s, b" Tf").is_some())
        .map(|content| {
            let codes = pdf_strings(content).concat();
            codes
                .chunks(2)
                .filter_map(|c| unicode.get(&u16::from_be_bytes([c[0], *c.get(1)?])))
                .cloned()
                .collect()
        })
        .collect()
}

/// The bytes of every string operand of a content stream: `(…)` with its
/// escapes (`\ddd`, `\n`, `\(` …) and `<hex>`.
fn pdf_strings(content: &[u8]) -> Vec<Vec<u8>> {
    let mut strings = Vec::new();
    let mut i = 0;
    while i < content.len() {
        match content[i] {
            b'(' => {
                let (mut bytes, mut depth) = (Vec::new(), 1);
                i += 1;
                while i < content.len() {
                    match content[i] {
                        b'\\' if i + 1 < content.len() => {
                            i += 1;
                            let octal = content[i..]
                                .iter()
                                .take(3)
                                .take_while(|b| b.is_ascii_digit());
                            let digits: Vec<u8> = octal.copied().collect();
                            if digits.is_empty() {
                                bytes.push(match content[i] {
                                    b'n' => b'\n',
                                    b'r' => b'\r',
                                    b't' => b'\t',
                                    b'b' => 8,
                                    b'f' => 12,
                                    other => other,
                                });
                            } else {
                                let text = std::str::from_utf8(&digits).expect("ascii");
                                bytes.push(u8::from_str_radix(text, 8).unwrap_or(0));
                                i += digits.len() - 1;
                            }
                        }
                        b'(' => {
                            depth += 1;
                            bytes.push(b'(');
                        }
                        b')' => {
                            depth -= 1;
                            if depth == 0 {
                                break;
                            }
                            bytes.push(b')');
                        }
                        other => bytes.push(other),
                    }
                    i += 1;
                }
                strings.push(bytes);
            }
            b'<' if content.get(i + 1) != Some(&b'<') => {
                let end = i + find(&content[i..], b">").unwrap_or(content.len() - i);
                let hex: String = String::from_utf8_lossy(&content[i + 1..end])
                    .split_whitespace()
                    .collect();
                let bytes = (0..hex.len() / 2)
                    .map(|k| u8::from_str_radix(&hex[2 * k..2 * k + 2], 16).unwrap_or(0))
                    .collect();
                strings.push(bytes);
                i = end;
            }
            _ => {}
        }
        i += 1;
    }
    strings
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// What follows each occurrence of `marker` (not `endstream`'s).
fn split_after<'a>(bytes: &'a [u8], marker: &[u8]) -> Vec<&'a [u8]> {
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(i) = find(&bytes[at..], marker) {
        let start = at + i;
        let is_end = start >= 3 && &bytes[start - 3..start] == b"end";
        at = start + marker.len();
        if !is_end {
            out.push(&bytes[at..]);
        }
    }
    out
}

/// `dir/name.pdf` is a whole PDF (`%PDF-` to `%%EOF`) with an embedded
/// TrueType font whose text, read through the font's `ToUnicode` map, holds
/// every unit of `units`.
fn assert_pdf(dir: &Path, name: &str, units: &[&str]) {
    let pdf = dir.join(format!("{name}.pdf"));
    let bytes = std::fs::read(&pdf).unwrap_or_else(|_| panic!("{} missing", pdf.display()));
    assert!(
        bytes.starts_with(b"%PDF-"),
        "{} is not a PDF",
        pdf.display()
    );
    assert!(
        bytes.trim_ascii_end().ends_with(b"%%EOF"),
        "{} is cut short",
        pdf.display()
    );
    assert!(
        find(&bytes, b"/FontFile2").is_some(),
        "{}: no embedded TrueType font",
        pdf.display()
    );
    let texts = pdf_texts(&bytes);
    for unit in units {
        assert!(
            texts.iter().any(|t| t.contains(unit)),
            "{name}.pdf: no {unit:?} in its text {texts:?}"
        );
    }
}

/// `dir/name.png` is a PNG, `dir/name.svg` an SVG sized in points whose text
/// holds every unit of `units` (the axis descriptions) and no "−0" tick,
/// and `dir/name.pdf` a PDF whose text holds them too.
fn assert_figure(dir: &Path, name: &str, units: &[&str]) {
    assert_pdf(dir, name, units);
    let png = dir.join(format!("{name}.png"));
    let bytes = std::fs::read(&png).unwrap_or_else(|_| panic!("{} missing", png.display()));
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        png.display()
    );
    let svg = dir.join(format!("{name}.svg"));
    let svg_text =
        std::fs::read_to_string(&svg).unwrap_or_else(|_| panic!("{} missing", svg.display()));
    assert!(
        svg_text.starts_with("<svg width=\"") && svg_text.contains("pt\" height=\""),
        "{}: not an SVG sized in points",
        svg.display()
    );
    assert!(
        svg_text.trim_end().ends_with("</svg>"),
        "{} is cut short",
        svg.display()
    );
    let texts = svg_texts(&svg_text);
    for unit in units {
        assert!(
            texts.iter().any(|t| t.contains(unit)),
            "{name}: no label with {unit:?} among {texts:?}"
        );
    }
    let minus_zero = |t: &&String| {
        let digits = t.trim_start_matches(['-', '−']);
        digits.len() < t.len() && !digits.is_empty() && digits.chars().all(|c| c == '0' || c == '.')
    };
    assert!(
        !texts.iter().any(|t| minus_zero(&t)),
        "{name}: a minus-zero tick in {texts:?}"
    );
}

fn sweep_figures(dir: &Path, extra: &[&str]) -> std::path::PathBuf {
    let plots = dir.join("plots");
    let mut args = vec![
        "sweep",
        "--backend",
        "cpu",
        "--check",
        "0",
        "--transient",
        "10",
        "--cycles",
        "8",
        "--format",
        "png,svg,pdf",
        "--plot",
        plots.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(extra);
    let output = gearsweep(&args);
    assert!(output.status.success(), "{}", text(&output));
    plots
}

#[test]
fn sweep_along_one_axis_writes_png_svg_and_pdf_figures_with_units() {
    let dir = scratch("sweep-plot");
    let plots = sweep_figures(
        &dir,
        &["--model", "all", "--speed", "3000:9000:3000", "--lyapunov"],
    );
    assert_figure(
        &plots,
        "bifurcation",
        &["(rpm)", "(µm)", "traditional model", "improved model"],
    );
    assert_figure(&plots, "shares", &["(rpm)", "(%)", "back contact"]);
    assert_figure(&plots, "ldmf", &["(rpm)", "Fₚ / Fₛ"]);
    assert_figure(
        &plots,
        "lyapunov",
        &["(rpm)", "(per mesh period)", "chaos threshold"],
    );
    assert_figure(
        &plots,
        "waterfall_compared",
        &["(rpm)", "(mesh orders)", "(dB re 1 µm)"],
    );
}

#[test]
fn maps_and_ensembles_write_png_svg_and_pdf_figures_with_units() {
    let dir = scratch("map-plot");
    let plots = sweep_figures(
        &dir,
        &["--speed", "3000,6000", "--ra", "0.8,1.6", "--lyapunov"],
    );
    for metric in ["class", "lle", "ldmf", "back_share", "dte_pp", "alpha_pp"] {
        assert_figure(
            &plots,
            &format!("map_improved_{metric}"),
            &["(rpm)", "(µm)"],
        );
        // The cells one image, not a rectangle each.
        let svg =
            std::fs::read_to_string(plots.join(format!("map_improved_{metric}.svg"))).expect("svg");
        assert!(
            svg.contains("<image") && svg.matches("<rect").count() < 20,
            "{metric}"
        );
        let pdf = std::fs::read(plots.join(format!("map_improved_{metric}.pdf"))).expect("pdf");
        assert!(
            find(&pdf, b"/Subtype /Image").is_some(),
            "{metric}: an image XObject"
        );
    }
    let svg = std::fs::read_to_string(plots.join("map_improved_back_share.svg")).expect("svg");
    let texts = svg_texts(&svg).join(" ");
    assert!(
        texts.contains("log") && texts.contains("resolution 1/1024 ="),
        "{texts}"
    );
    let ensemble = scratch("ensemble-plot");
    let plots = sweep_figures(
        &ensemble,
        &["--speed", "3000,6000", "--initial-grid", "-5:5:2,-20:20:2"],
    );
    assert_figure(&plots, "bifurcation_overlay_improved", &["(rpm)", "(µm)"]);
    assert_figure(
        &plots,
        "basins_improved_0",
        &["(µm)", "(µm per mesh period)"],
    );
}

#[test]
fn simulate_writes_png_svg_and_pdf_figures_with_units() {
    let dir = scratch("simulate-plot");
    let plots = dir.join("plots");
    let output = gearsweep(&[
        "simulate",
        "--transient",
        "10",
        "--cycles",
        "20",
        "--format",
        "svg,png,pdf",
        "--size",
        "column",
        "--plot",
        plots.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert_figure(&plots, "dte_history", &["(mesh periods", "(µm)"]);
    assert_figure(&plots, "phase_portrait", &["(µm)", "(m/s)"]);
    assert_figure(&plots, "poincare_map", &["(µm)", "(m/s)"]);
    assert_figure(&plots, "pressure_angle", &["(°)"]);
    assert_figure(&plots, "dte_spectrum", &["(mesh orders)", "(dB re 1 µm)"]);
    // The section figure draws 5000 points (20 recorded, the rest run for
    // it), the spectrum is windowed and says its resolution.
    let svg = std::fs::read_to_string(plots.join("poincare_map.svg")).expect("svg");
    let texts = svg_texts(&svg).join(" ");
    assert!(texts.contains("5000 points"), "{texts}");
    assert!(texts.contains("20 recorded + 4980 more cycles"), "{texts}");
    let svg = std::fs::read_to_string(plots.join("dte_spectrum.svg")).expect("svg");
    assert!(
        svg_texts(&svg)
            .join(" ")
            .contains("Hann window, Δf = fₘ/20"),
        "the spectrum's window and resolution"
    );
}

#[test]
fn no_title_leaves_each_title_to_a_caption_file() {
    let dir = scratch("simulate-no-title");
    let plots = dir.join("plots");
    let output = gearsweep(&[
        "simulate",
        "--transient",
        "10",
        "--cycles",
        "20",
        "--section-points",
        "20",
        "--format",
        "svg",
        "--no-title",
        "--plot",
        plots.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    for name in [
        "dte_history",
        "phase_portrait",
        "poincare_map",
        "pressure_angle",
        "dte_spectrum",
    ] {
        let caption = std::fs::read_to_string(plots.join(format!("{name}.caption.txt")))
            .unwrap_or_else(|e| panic!("{name}.caption.txt: {e}"));
        assert!(
            caption.contains("improved model, 8000"),
            "{name}: {caption}"
        );
        let svg = std::fs::read_to_string(plots.join(format!("{name}.svg"))).expect("svg");
        assert!(
            !svg_texts(&svg).iter().any(|t| t.contains("8000")),
            "{name}: the run's parameters stay out of the figure"
        );
    }
}

#[test]
fn a_grid_of_starts_at_one_speed_draws_no_single_point_figures() {
    let dir = scratch("grid-one-speed");
    let plots = sweep_figures(
        &dir,
        &["--speed", "3000", "--initial-grid", "-5:5:2,-20:20:2"],
    );
    assert!(plots.join("basins_improved_0.png").exists());
    for name in ["bifurcation_overlay_improved", "starts_improved"] {
        assert!(!plots.join(format!("{name}.png")).exists(), "{name} drawn");
    }
}

/// The files of `dir`, by name, with their bytes.
fn files_of(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| {
            let path = entry.expect("directory entry").path();
            let name = path
                .file_name()
                .expect("a name")
                .to_string_lossy()
                .into_owned();
            (name, std::fs::read(&path).expect("readable"))
        })
        .collect()
}

#[test]
fn plot_redraws_a_sweep_files_figures_byte_for_byte() {
    let dir = scratch("replot");
    let sweeps: [(&str, &[&str]); 4] = [
        (
            "axis",
            &["--model", "all", "--speed", "3000:9000:3000", "--lyapunov"],
        ),
        (
            "map",
            &["--speed", "3000,6000", "--ra", "0.8,1.6", "--lyapunov"],
        ),
        (
            "grid",
            &["--speed", "3000,6000", "--initial-grid", "-5:5:2,-20:20:2"],
        ),
        (
            "continuation",
            &["--speed", "3000:4000:500", "--continuation", "both"],
        ),
    ];
    for (name, extra) in sweeps {
        let file = dir.join(format!("{name}.mcap"));
        let (swept, redrawn) = (dir.join(format!("{name}-a")), dir.join(format!("{name}-b")));
        let mut args = vec![
            "sweep",
            "--backend",
            "cpu",
            "--check",
            "0",
            "--transient",
            "10",
        ];
        args.extend_from_slice(&["--cycles", "8", "--size", "column"]);
        args.extend_from_slice(&["--out", file.to_str().expect("utf-8")]);
        args.extend_from_slice(&["--plot", swept.to_str().expect("utf-8")]);
        args.extend_from_slice(extra);
        let output = gearsweep(&args);
        assert!(output.status.success(), "{name}: {}", text(&output));
        let output = gearsweep(&[
            "plot",
            file.to_str().expect("utf-8"),
            "--size",
            "column",
            "--plot",
            redrawn.to_str().expect("utf-8"),
        ]);
        assert!(output.status.success(), "{name}: {}", text(&output));
        let (a, b) = (files_of(&swept), files_of(&redrawn));
        assert!(!a.is_empty(), "{name}: the sweep drew nothing");
        assert_eq!(
            a.keys().collect::<Vec<_>>(),
            b.keys().collect::<Vec<_>>(),
            "{name}: other files"
        );
        for (figure, bytes) in &a {
            assert!(bytes == &b[figure], "{name}: {figure} differs when redrawn");
        }
    }
}

#[test]
fn plot_refuses_a_file_that_is_not_a_whole_sweep_with_exit_2_and_draws_nothing() {
    let dir = scratch("replot-refused");
    let run = dir.join("run.mcap");
    let output = gearsweep(&[
        "simulate",
        "--transient",
        "10",
        "--cycles",
        "8",
        "--out",
        run.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let sweep = dir.join("sweep.mcap");
    let output = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--check",
        "0",
        "--transient",
        "10",
        "--cycles",
        "8",
        "--speed",
        "3000,4000",
        "--out",
        sweep.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let bytes = std::fs::read(&sweep).expect("sweep file");
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write the cut copy");
    let missing = dir.join("missing.mcap");
    for file in [&run, &cut, &missing] {
        let plots = dir.join("plots");
        let path = file.to_str().expect("utf-8");
        let plots_s = plots.to_str().expect("utf-8");
        assert_rejected(&["plot", path, "--plot", plots_s], path, &plots);
    }
}

#[test]
fn inspect_summarises_a_file_and_reports_truncation_and_corruption() {
    let dir = scratch("inspect");
    let out = dir.join("run.mcap");
    let run = gearsweep(&[
        "simulate",
        "--transient",
        "10",
        "--cycles",
        "40",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let ok = gearsweep(&["inspect", out.to_str().expect("utf-8")]);
    let listing = String::from_utf8_lossy(&ok.stdout).to_string();
    assert!(ok.status.success(), "{listing}");
    assert!(
        listing.contains("/gear/state") && listing.contains("5120 messages"),
        "{listing}"
    );
    assert!(
        listing.contains("backend: cpu") && listing.contains("config.toml"),
        "{listing}"
    );

    let bytes = std::fs::read(&out).expect("file");
    let truncated = dir.join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).expect("write");
    let cut = gearsweep(&["inspect", truncated.to_str().expect("utf-8")]);
    assert_eq!(cut.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&cut.stdout).contains("TRUNCATED OR CORRUPT"));

    let mut damaged = bytes.clone();
    damaged[bytes.len() / 3] ^= 0xFF;
    let corrupt = dir.join("corrupt.mcap");
    std::fs::write(&corrupt, &damaged).expect("write");
    let bad = gearsweep(&["inspect", corrupt.to_str().expect("utf-8")]);
    assert_eq!(
        bad.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&bad.stdout)
    );
    assert!(String::from_utf8_lossy(&bad.stdout).contains("TRUNCATED OR CORRUPT"));
}

#[test]
fn inspect_rederives_a_sweep_files_classes_as_the_sweep_recorded_them() {
    // The same build's rule on the same records: no member moves, and the
    // tallies count every member (a file from an older rule would list the
    // moves; results/maps/README.md).
    let dir = scratch("inspect-classes");
    let sweep = dir.join("sweep.mcap");
    let output = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--check",
        "0",
        "--transient",
        "200",
        "--cycles",
        "60",
        "--lyapunov",
        "--speed",
        "2100,3000,8000",
        "--out",
        sweep.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let inspected = gearsweep(&["inspect", "--json", sweep.to_str().expect("utf-8")]);
    assert!(inspected.status.success(), "{}", text(&inspected));
    let doc: Value = serde_json::from_slice(&inspected.stdout).expect("json");
    let classes = &doc["classes"];
    assert_eq!(classes["moved"], 0, "{classes}");
    assert_eq!(classes["recorded"], classes["rederived"], "{classes}");
    let members: u64 = classes["recorded"]
        .as_object()
        .expect("tally")
        .values()
        .map(|n| n.as_u64().expect("count"))
        .sum();
    assert_eq!(members, 3, "{classes}");
    // A run file has no member classes.
    let run = dir.join("run.mcap");
    let simulated = gearsweep(&[
        "simulate",
        "--transient",
        "10",
        "--cycles",
        "10",
        "--out",
        run.to_str().expect("utf-8"),
    ]);
    assert!(simulated.status.success(), "{}", text(&simulated));
    let inspected = gearsweep(&["inspect", "--json", run.to_str().expect("utf-8")]);
    let doc: Value = serde_json::from_slice(&inspected.stdout).expect("json");
    assert!(doc.get("classes").is_none(), "{doc}");
}

#[test]
fn a_value_off_table_1_is_labelled_in_the_provenance_and_the_disc_check_warns() {
    let dir = scratch("table1");
    let config = dir.join("heavier.toml");
    std::fs::write(&config, "[gear]\nmass_1_kg = 1.75\nmass_2_kg = 1.75\n").expect("config");
    let mut table1 = Vec::new();
    for (name, extra) in [("printed", None), ("heavier", Some(&config))] {
        let out = dir.join(format!("{name}.mcap"));
        let mut args = vec![
            "simulate",
            "--transient",
            "10",
            "--cycles",
            "10",
            "--out",
            out.to_str().expect("utf-8"),
        ];
        if let Some(path) = extra {
            args.extend(["--config", path.to_str().expect("utf-8")]);
        }
        let run = gearsweep(&args);
        assert!(run.status.success(), "{}", text(&run));
        let stderr = String::from_utf8_lossy(&run.stderr).to_string();
        // Table 1's J is 55.6 × ½ m r² at 1 kg, 31.7 × at 1.75 kg.
        assert!(stderr.contains("not a solid disc: gear 1"), "{stderr}");
        let inspected = gearsweep(&["inspect", "--json", out.to_str().expect("utf-8")]);
        let doc: Value = serde_json::from_slice(&inspected.stdout).expect("json");
        table1.push(doc["metadata"]["provenance"]["table1"].clone());
        assert_eq!(
            stderr.contains("notice: contradicts Table 1"),
            extra.is_some(),
            "{stderr}"
        );
    }
    assert_eq!(table1[0], "as printed");
    assert_eq!(
        table1[1],
        "contradicts Table 1: gear.mass_1_kg = 1.75 (printed 1 kg), gear.mass_2_kg = 1.75 (printed 1 kg)"
    );
    // A sweep over a Table 1 value says so, and logs its notices in the
    // record: two disc warnings and the label.
    let sweep = dir.join("sweep.mcap");
    let run = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--check",
        "0",
        "--transient",
        "10",
        "--cycles",
        "8",
        "--axis",
        "gear.mass_1_kg=1,2",
        "--out",
        sweep.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let bytes = std::fs::read(&sweep).expect("sweep file");
    let logged: Vec<String> = mcap::MessageStream::new(&bytes)
        .expect("mcap")
        .filter_map(|m| m.ok())
        .filter(|m| m.channel.topic == "/log")
        .map(|m| String::from_utf8_lossy(&m.data).to_string())
        .collect();
    assert_eq!(
        logged
            .iter()
            .filter(|l| l.contains("not a solid disc"))
            .count(),
        2,
        "{logged:?}"
    );
    let inspected = gearsweep(&["inspect", "--json", sweep.to_str().expect("utf-8")]);
    let doc: Value = serde_json::from_slice(&inspected.stdout).expect("json");
    assert_eq!(
        doc["metadata"]["provenance"]["table1"],
        "contradicts Table 1: swept gear.mass_1_kg"
    );
}

/// Channels and message counts as the JavaScript reader lists them.
fn javascript_counts(json: &Value) -> std::collections::BTreeMap<String, f64> {
    json["channels"]
        .as_array()
        .expect("channels")
        .iter()
        .filter(|c| at(c, &["count"]) > 0.0)
        .map(|c| {
            assert_eq!(c["count"], c["decoded"], "every message decodes: {c}");
            (
                c["topic"].as_str().expect("topic").to_string(),
                at(c, &["count"]),
            )
        })
        .collect()
}

fn python_counts(json: &Value) -> std::collections::BTreeMap<String, f64> {
    json["counts"]
        .as_object()
        .expect("counts")
        .iter()
        .map(|(topic, n)| (topic.clone(), n.as_f64().expect("count")))
        .collect()
}

/// A 2D sweep on the CPU backend, read back by both independent readers: the
/// member count, every map's raw values (foxglove.Grid) and a member's
/// Poincaré points equal an in-process run of the same members, the images
/// have one pixel per member, and both readers list the same channels and counts.
#[test]
fn two_axis_sweep_maps_replay_in_independent_readers() {
    use gearsweep::backend::cpu::sweep_member;
    use gearsweep::model::{Config, Variant};
    use gearsweep::sweep::maps::MapMetric;
    use gearsweep::sweep::{jobs, keys, Axis, Grid, RunPlan};

    if !PYTHON.or_skip() {
        return;
    }
    let dir = scratch("map-read");
    let out = dir.join("map.mcap");
    let (speeds, ras) = (vec![3000.0, 5000.0, 8000.0], vec![0.8, 1.6]);
    let output = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "3000,5000,8000",
        "--ra",
        "0.8,1.6",
        "--transient",
        "150",
        "--cycles",
        "40",
        "--poincare",
        "30",
        "--lyapunov",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let json = PYTHON.read(&out);
    assert_eq!(at(&json, &["counts", "/sweep/member"]), 6.0);

    let mut base = Config::default();
    base.run.transient_cycles = 150;
    base.run.recorded_cycles = 40;
    let grid = Grid::new(
        vec![Variant::Improved],
        vec![
            Axis::numbers(keys::SPEED, speeds.clone()),
            Axis::numbers(&keys::RA, ras.clone()),
        ],
        &base,
    )
    .expect("grid");
    let plan = RunPlan::new(&base, 30, 100).with_lyapunov(&base, true);
    let tolerance = base.run.poincare_tolerance;
    for job in jobs(&grid, &base, 0..grid.len()) {
        let record = sweep_member::<f64>(&job, &plan);
        let metrics = record.metrics(tolerance, &base.analysis);
        let ix = speeds
            .iter()
            .position(|&s| s == job.spec.speed_rpm)
            .expect("speed");
        let iy = ras.iter().position(|&r| r == job.spec.ra_um).expect("ra");
        let cell = iy * speeds.len() + ix;
        let expected = [
            (
                MapMetric::Class,
                metrics.class.code(base.analysis.period_limit) as f64,
            ),
            (MapMetric::Lle, metrics.lle_per_second),
            (MapMetric::Ldmf, metrics.ldmf),
            (MapMetric::BackShare, metrics.back_share),
            (MapMetric::DtePp, metrics.dte_pp_um),
            (MapMetric::AlphaPp, metrics.alpha_pp_deg),
        ];
        for (metric, value) in expected {
            let topic = format!("/map/improved/{}/grid", metric.name());
            let grid = &json["grids"][&topic];
            assert_eq!(at(grid, &["column_count"]), 3.0, "{topic}");
            assert_eq!(at(grid, &["rows"]), 2.0, "{topic}");
            assert_eq!(
                grid["values"][cell]
                    .as_f64()
                    .expect("a value in every cell"),
                value,
                "{topic} at member {}",
                job.spec.index
            );
            let image = &json["images"][&format!("/map/improved/{}/image", metric.name())];
            assert_eq!(
                at(image, &["bytes"]),
                18.0,
                "{topic}: rgb8, one pixel per member"
            );
        }
        let points: Vec<f64> = json["members"][&job.spec.index.to_string()]["poincare_dte_um"]
            .as_array()
            .expect("points")
            .iter()
            .map(|v| v.as_f64().expect("number"))
            .collect();
        let own: Vec<f64> = record.poincare.iter().map(|p| p.0).collect();
        assert_eq!(points, own, "Poincaré points of member {}", job.spec.index);
    }
    assert_eq!(json["schemas"]["/map/improved/lle/grid"], "foxglove.Grid");
    assert_eq!(
        json["schemas"]["/map/improved/lle/image"],
        "foxglove.RawImage"
    );
    assert_eq!(json["schemas"]["/log"], "foxglove.Log");

    if JAVASCRIPT.or_skip() {
        let js = JAVASCRIPT.read(&out);
        assert_eq!(javascript_counts(&js), python_counts(&json));
    }
}

/// A 1D sweep puts each member's messages at its swept value in seconds and
/// the first log line at 0 s, so a Plot panel's time axis is the speed; both
/// readers list the same channels and counts for it and for a `simulate` file.
#[test]
fn one_axis_sweep_log_times_are_the_swept_value_and_both_readers_agree() {
    if !PYTHON.or_skip() {
        return;
    }
    let dir = scratch("line-read");
    let out = dir.join("line.mcap");
    let output = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "3000:5000:1000",
        "--transient",
        "20",
        "--cycles",
        "16",
        "--poincare",
        "5",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let json = PYTHON.read(&out);
    assert_eq!(at(&json, &["counts", "/sweep/bifurcation"]), 15.0);
    assert_eq!(at(&json, &["counts", "/sweep/spectrum"]), 3.0);
    for topic in ["/sweep/member", "/sweep/bifurcation"] {
        let range = &json["log_time_range_ns"][topic];
        assert_eq!(range[0].as_f64(), Some(3000e9), "{topic}");
        assert_eq!(range[1].as_f64(), Some(5000e9), "{topic}");
    }
    assert_eq!(json["log_time_range_ns"]["/log"][0].as_f64(), Some(0.0));

    let sim = dir.join("run.mcap");
    let run = gearsweep(&[
        "simulate",
        "--transient",
        "10",
        "--cycles",
        "20",
        "--out",
        sim.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success());
    if JAVASCRIPT.or_skip() {
        for path in [&out, &sim] {
            let js = JAVASCRIPT.read(path);
            let python = PYTHON.read(path);
            assert_eq!(
                javascript_counts(&js),
                python_counts(&python),
                "{}",
                path.display()
            );
            // Both decoded zstd chunks, the default compression.
            assert_eq!(
                js["compression"],
                serde_json::json!(["zstd"]),
                "{}",
                path.display()
            );
            assert_eq!(
                python["compression"],
                serde_json::json!(["zstd"]),
                "{}",
                path.display()
            );
        }
    }
}

#[test]
fn a_huge_string_in_the_configuration_is_cut_on_the_error_line() {
    let dir = scratch("huge_toml");
    let path = dir.join("huge.toml");
    let huge = "x".repeat(10_000_000);
    std::fs::write(&path, format!("[run]\nspeed_rpm = \"{huge}\"\n")).expect("write");
    let out = gearsweep(&["config", "--config", path.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("invalid --config"), "{stderr}");
    assert!(stderr.contains("characters in all"), "{stderr}");
    assert!(
        stderr.contains("expected"),
        "what was expected survives: {stderr}"
    );
    assert!(stderr.len() < 1_000, "{} bytes of error", stderr.len());
}

/// Every message path and image topic of a shipped Foxglove layout, as
/// (topic, field); the field is "" for an image topic.
fn layout_paths(layout: &Value) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for panel in layout["configById"]
        .as_object()
        .expect("configById")
        .values()
    {
        let mut paths: Vec<&str> = panel["paths"]
            .as_array()
            .map(|p| p.iter().filter_map(|p| p["value"].as_str()).collect())
            .unwrap_or_default();
        paths.extend(panel["xAxisPath"]["value"].as_str());
        for path in paths {
            // "/topic{filter}.field" or "/topic.field".
            let (topic, rest) = path.split_at(path.find(['{', '.']).expect("a field"));
            let field = rest.rsplit('.').next().expect("field");
            out.push((topic.to_string(), field.to_string()));
        }
        if let Some(topic) = panel["imageMode"]["imageTopic"].as_str() {
            out.push((topic.to_string(), String::new()));
        }
    }
    out
}

#[test]
fn the_shipped_foxglove_layouts_name_topics_and_fields_the_files_hold() {
    if !PYTHON.or_skip() {
        return;
    }
    let dir = scratch("layouts");
    let files = [
        (
            "along",
            vec![
                "sweep",
                "--model",
                "all",
                "--speed",
                "3000,4000",
                "--lyapunov",
            ],
        ),
        (
            "map",
            vec!["sweep", "--speed", "3000,4000", "--ra", "0.8,1.6"],
        ),
        ("run", vec!["simulate"]),
    ];
    let mut held: Vec<Value> = Vec::new();
    for (name, args) in files {
        let out = dir.join(format!("{name}.mcap"));
        let mut args = args;
        args.extend(["--backend", "cpu", "--transient", "10", "--cycles", "20"]);
        if name == "run" {
            args.retain(|a| *a != "--backend" && *a != "cpu");
        }
        args.extend(["--out", out.to_str().expect("utf-8")]);
        let run = gearsweep(&args);
        assert!(run.status.success(), "{name}: {}", text(&run));
        held.push(PYTHON.read(&out));
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("layouts");
    for (layout, files) in [("sweep.json", &held[..2]), ("simulate.json", &held[2..])] {
        let layout_json: Value =
            serde_json::from_str(&std::fs::read_to_string(root.join(layout)).expect("layout"))
                .expect("the layout is JSON");
        let paths = layout_paths(&layout_json);
        assert!(paths.len() >= 4, "{layout}: {paths:?}");
        for (topic, field) in paths {
            let found = files.iter().any(|file| {
                file["counts"].get(&topic).is_some()
                    && (field.is_empty() || file["first"][&topic].get(&field).is_some())
            });
            assert!(found, "{layout}: {topic} .{field} is in no file it is for");
        }
    }
}

/// stdout of `gearsweep ARGS` as one JSON document (the command succeeded).
fn json_of(args: &[&str]) -> Value {
    let output = gearsweep(args);
    assert!(output.status.success(), "{args:?}: {}", text(&output));
    serde_json::from_slice(&output.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: stdout is not one JSON document ({e}): {}",
            text(&output)
        )
    })
}

#[test]
fn json_puts_one_document_on_stdout_for_every_command_that_has_it() {
    let dir = scratch("json");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    let (a_s, b_s) = (a.to_str().expect("utf-8"), b.to_str().expect("utf-8"));
    let short = ["--transient", "10", "--cycles", "8"];
    let mut simulate = vec!["simulate", "--json"];
    simulate.extend_from_slice(&short);
    let run = json_of(&simulate);
    assert_eq!(run["command"], "simulate");
    assert_eq!(run["recorded_cycles"], 8);
    assert_eq!(run["lyapunov"], "not assessed");
    for out in [a_s, b_s] {
        let mut sweep = vec![
            "sweep",
            "--backend",
            "cpu",
            "--speed",
            "3000,6000",
            "--check",
            "0",
        ];
        sweep.extend_from_slice(&short);
        sweep.extend_from_slice(&["--out", out, "--json"]);
        let swept = json_of(&sweep);
        assert_eq!(swept["members"], 2);
        assert_eq!(swept["files"][0], out);
        // 8 kept Poincaré points resolve periods up to 4 only.
        let classes = swept["classes"].as_object().expect("classes");
        for class in classes.keys() {
            let period = class.strip_prefix("period-").map(|n| n.parse::<u32>());
            assert!(
                period.is_none_or(|n| n.is_ok_and(|n| n <= 4)),
                "{class} from 8 recorded cycles"
            );
        }
    }
    let mut lle = vec![
        "simulate",
        "--json",
        "--model",
        "traditional",
        "--speed",
        "2100",
        "--lyapunov",
    ];
    lle.extend_from_slice(&["--transient", "100", "--cycles", "40"]);
    let estimated = json_of(&lle)["lyapunov"].clone();
    assert_eq!(estimated["cycles"], 40);
    assert_eq!(estimated["blocks"], 10);
    let error = estimated["error_per_cycle"].as_f64().expect("an error");
    assert!(error > 0.0 && error < estimated["per_cycle"].as_f64().expect("an LLE").abs());
    let inspected = json_of(&["inspect", a_s, "--json"]);
    assert_eq!(inspected["verified"], true);
    let member = inspected["channels"]
        .as_array()
        .and_then(|c| c.iter().find(|c| c["topic"] == "/sweep/member"))
        .expect("a /sweep/member channel");
    assert_eq!(member["messages"], 2);
    let compared = json_of(&["compare", a_s, b_s, "--json"]);
    assert_eq!(compared["compared"], 2);
    assert_eq!(compared["agree"], true);
    let bench = json_of(&[
        "bench",
        "--backend",
        "cpu",
        "--members",
        "4",
        "--cycles",
        "4",
        "--json",
    ]);
    assert!(
        bench["results"][0]["member_steps_per_s"]
            .as_f64()
            .expect("a rate")
            > 0.0
    );
}

#[test]
fn quiet_leaves_stdout_empty_and_the_record_written() {
    let dir = scratch("quiet");
    let out = dir.join("run.mcap");
    let output = gearsweep(&[
        "simulate",
        "--transient",
        "10",
        "--cycles",
        "8",
        "--quiet",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(output.status.success(), "{}", text(&output));
    assert!(output.stdout.is_empty(), "{}", text(&output));
    assert!(out.exists());
}

#[test]
fn completions_and_the_man_page_name_every_subcommand() {
    for shell in ["bash", "zsh", "fish"] {
        let output = gearsweep(&["completions", shell]);
        assert!(output.status.success(), "{}", text(&output));
        let script = String::from_utf8_lossy(&output.stdout);
        for command in ["simulate", "sweep", "inspect", "compare", "bench", "man"] {
            assert!(script.contains(command), "{shell}: no {command}");
        }
    }
    let page = gearsweep(&["man"]);
    assert!(page.status.success(), "{}", text(&page));
    let page = String::from_utf8_lossy(&page.stdout);
    assert!(
        page.starts_with(".ie") && page.contains(".TH gearsweep 1"),
        "{page}"
    );
    assert!(page.contains("simulate") && page.contains("completions"));
}

#[test]
fn without_lyapunov_the_chaos_onset_is_not_assessed() {
    let output = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "3000,6000",
        "--check",
        "0",
        "--transient",
        "10",
        "--cycles",
        "8",
    ]);
    assert!(output.status.success(), "{}", text(&output));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("improved: chaos onset not assessed (no --lyapunov)"),
        "{stdout}"
    );
    assert!(!stdout.contains("no member classed chaotic"), "{stdout}");
}

/// The `/sweep/member…` topics of a file and their message counts
/// (`inspect --json`).
fn member_topics(file: &Path) -> Vec<(String, u64)> {
    let out = gearsweep(&["inspect", "--json", file.to_str().expect("utf-8")]);
    assert!(out.status.success(), "{}", text(&out));
    let json: Value = serde_json::from_slice(&out.stdout).expect("json");
    let mut topics: Vec<(String, u64)> = json["channels"]
        .as_array()
        .expect("channels")
        .iter()
        .map(|c| {
            (
                c["topic"].as_str().expect("topic").to_string(),
                c["messages"].as_u64().expect("count"),
            )
        })
        .filter(|(t, _)| t.starts_with("/sweep/member"))
        .collect();
    topics.sort();
    topics
}

#[test]
fn several_models_also_write_one_member_topic_per_model_and_merge_keeps_them() {
    // PlotJuggler has no message-path filter: members of three models at the
    // same log times on one topic would interleave in its series.
    let dir = scratch("per-model-topics");
    let run = |name: &str, extra: &[&str]| {
        let file = dir.join(name);
        let mut args = vec![
            "sweep",
            "--backend",
            "cpu",
            "--speed",
            "3000,6000",
            "--cycles",
            "4",
            "--transient",
            "4",
            "--out",
        ];
        args.push(file.to_str().expect("utf-8"));
        args.extend_from_slice(extra);
        let out = gearsweep(&args);
        assert!(out.status.success(), "{}", text(&out));
        file
    };
    let all = run("all.mcap", &["--model", "all"]);
    let topics = |names: &[(&str, u64)]| -> Vec<(String, u64)> {
        names.iter().map(|(t, n)| (t.to_string(), *n)).collect()
    };
    let expected = topics(&[
        ("/sweep/member", 6),
        ("/sweep/member/compared", 2),
        ("/sweep/member/improved", 2),
        ("/sweep/member/traditional", 2),
    ]);
    assert_eq!(member_topics(&all), expected);
    let one = run("one.mcap", &["--model", "improved"]);
    assert_eq!(member_topics(&one), topics(&[("/sweep/member", 2)]));
    let shards: Vec<std::path::PathBuf> = (0..2)
        .map(|k| {
            run(
                &format!("s{k}.mcap"),
                &["--model", "all", "--shard", &format!("{k}/2")],
            )
        })
        .collect();
    let merged = dir.join("merged.mcap");
    let out = gearsweep(&[
        "merge",
        merged.to_str().expect("utf-8"),
        shards[0].to_str().expect("utf-8"),
        shards[1].to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(member_topics(&merged), expected);
}
