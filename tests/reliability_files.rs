//! Damaged, truncated, foreign and oversized files given to every command that
//! reads a gearsweep file (compare, merge, sweep --resume, inspect): each is
//! refused with a clear error, within a deadline and bounded memory, and never
//! passed on as clean. Also the verified reader itself, byte by byte.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{gearsweep, gearsweep_command, scratch, text};
use gearsweep::output::reader::{read_verified, verify, MAX_FILE_BYTES};
use gearsweep::output::sweep_file::{sweep_file_of, sweep_parts_of};

/// The small sweep every test damages: three speeds, a few cycles.
const SWEEP: [&str; 9] = [
    "sweep",
    "--backend",
    "cpu",
    "--speed",
    "2000:2400:200",
    "--cycles",
    "5",
    "--transient",
    "5",
];

/// How long a reader command may take on a small bad file before it counts as
/// hung: the same commands finish on the good file in well under a second.
const DEADLINE: Duration = Duration::from_secs(30);

fn arg(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

/// Runs the small sweep (with `extra` flags) into `path`.
fn make_sweep(path: &Path, extra: &[&str]) {
    let mut args = SWEEP.to_vec();
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", arg(path)]);
    let run = gearsweep(&args);
    assert!(run.status.success(), "{}", text(&run));
}

/// Runs the binary with `args`, killed (and the test failed) past [`DEADLINE`].
fn within_deadline(args: &[&str]) -> Output {
    let mut child = gearsweep_command()
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            let output = child.wait_with_output().expect("output");
            panic!(
                "gearsweep {args:?} still running after {DEADLINE:?}: {}",
                text(&output)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// (offset, length) of each chunk record's compressed data in an MCAP file.
fn chunk_data(bytes: &[u8]) -> Vec<(usize, usize)> {
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().expect("8 bytes"));
    let mut chunks = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() {
        let (opcode, len) = (bytes[at], u64_at(at + 1) as usize);
        if opcode == 0x06 {
            // start, end, uncompressed size (8 each), CRC (4), compression string, compressed size.
            let body = at + 9;
            let compression_len =
                u32::from_le_bytes(bytes[body + 28..body + 32].try_into().expect("4")) as usize;
            let data = body + 32 + compression_len + 8;
            chunks.push((data, u64_at(data - 8) as usize));
        }
        if opcode == 0x0F {
            break; // DataEnd: the summary follows.
        }
        at += 9 + len;
    }
    chunks
}

/// The file with one bit flipped in the middle of its first chunk's data.
fn flip_in_first_chunk(bytes: &[u8]) -> Vec<u8> {
    let (data, len) = *chunk_data(bytes).first().expect("a chunk");
    let mut damaged = bytes.to_vec();
    damaged[data + len / 2] ^= 0x10;
    damaged
}

/// A refusal: exit 2 with an error line, no panic.
fn assert_refused(output: &Output, what: &str) {
    assert_eq!(output.status.code(), Some(2), "{what}: {}", text(output));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("error:") && !stderr.contains("panicked"),
        "{what}: {stderr}"
    );
}

#[test]
fn a_bit_flipped_chunk_is_refused_by_compare_merge_resume_and_inspect() {
    let dir = scratch("flipped");
    let good = dir.join("good.mcap");
    make_sweep(&good, &[]);
    let bytes = std::fs::read(&good).expect("read");
    let bad = dir.join("bad.mcap");
    let damaged = flip_in_first_chunk(&bytes);
    std::fs::write(&bad, &damaged).expect("write");

    for (reference, candidate) in [(&good, &bad), (&bad, &good)] {
        let compare = within_deadline(&["compare", arg(reference), arg(candidate)]);
        assert_refused(&compare, "compare");
        assert!(text(&compare).contains("CRC"), "{}", text(&compare));
    }

    // --resume of a complete but damaged file refuses it and leaves it as it was.
    let mut resume = SWEEP.to_vec();
    resume.extend_from_slice(&["--resume", arg(&bad)]);
    assert_refused(&within_deadline(&resume), "sweep --resume");
    assert_eq!(std::fs::read(&bad).expect("read"), damaged, "untouched");

    // inspect reports what verified and that the file is damaged.
    let inspect = within_deadline(&["inspect", arg(&bad)]);
    assert_eq!(inspect.status.code(), Some(1), "{}", text(&inspect));
    assert!(
        text(&inspect).contains("TRUNCATED OR CORRUPT") && text(&inspect).contains("CRC"),
        "{}",
        text(&inspect)
    );

    // merge of a two-shard sweep with one shard damaged.
    let shards: Vec<PathBuf> = (0..2)
        .map(|k| {
            let path = dir.join(format!("shard{k}.mcap"));
            make_sweep(&path, &["--shard", &format!("{k}/2")]);
            path
        })
        .collect();
    let merged = dir.join("merged.mcap");
    let ok = within_deadline(&["merge", arg(&merged), arg(&shards[0]), arg(&shards[1])]);
    assert!(ok.status.success(), "{}", text(&ok));
    let shard = std::fs::read(&shards[1]).expect("read");
    std::fs::write(&shards[1], flip_in_first_chunk(&shard)).expect("write");
    let again = dir.join("again.mcap");
    let merge = within_deadline(&["merge", arg(&again), arg(&shards[0]), arg(&shards[1])]);
    assert_refused(&merge, "merge");
    assert!(!again.exists(), "no merged file from a damaged shard");
}

#[test]
fn every_single_bit_flip_is_refused_by_the_verified_reader() {
    let dir = scratch("every-bit");
    let good = dir.join("good.mcap");
    make_sweep(&good, &[]);
    let bytes = std::fs::read(&good).expect("read");
    verify(&bytes).expect("the good file verifies");
    let mut damaged = bytes.clone();
    let mut passed = Vec::new();
    for at in 0..bytes.len() {
        for bit in [0x01, 0x80] {
            damaged[at] ^= bit;
            if verify(&damaged).is_ok() {
                passed.push((at, bit));
            }
            damaged[at] ^= bit;
        }
    }
    assert!(passed.is_empty(), "flips that verified: {passed:?}");
}

#[test]
fn empty_truncated_text_and_random_files_end_with_a_clear_error() {
    let dir = scratch("garbage");
    let good = dir.join("good.mcap");
    make_sweep(&good, &[]);
    let bytes = std::fs::read(&good).expect("read");

    // Every cut of the file fails the verified reader, in the library.
    for cut in 0..bytes.len() {
        assert!(verify(&bytes[..cut]).is_err(), "cut at {cut} verified");
    }

    let mut random = Vec::with_capacity(4096);
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    for _ in 0..4096 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        random.push(state as u8);
    }
    let mut inputs: Vec<(String, Vec<u8>)> = vec![
        ("empty".into(), Vec::new()),
        ("text".into(), b"[run]\nspeed_rpm = 2000\n".repeat(50)),
        ("random".into(), random.clone()),
        ("magic then random".into(), [mcap::MAGIC, &random].concat()),
    ];
    for cut in (0..bytes.len()).step_by(bytes.len() / 7) {
        inputs.push((format!("cut at {cut}"), bytes[..cut].to_vec()));
    }
    for (name, content) in &inputs {
        let path = dir.join("input.mcap");
        std::fs::write(&path, content).expect("write");
        let what = |command: &str| format!("{command} of the {name} file");
        for args in [
            vec!["compare", arg(&good), arg(&path)],
            vec!["compare", arg(&path), arg(&good)],
            vec!["merge", arg(&dir.join("out.mcap")), arg(&path)],
        ] {
            assert_refused(&within_deadline(&args), &what(args[0]));
        }
        let mut resume = SWEEP.to_vec();
        resume.extend_from_slice(&["--resume", arg(&path)]);
        assert_refused(&within_deadline(&resume), &what("sweep --resume"));
        assert_eq!(&std::fs::read(&path).expect("read"), content, "untouched");
        let inspect = within_deadline(&["inspect", arg(&path)]);
        assert_eq!(inspect.status.code(), Some(1), "{}", text(&inspect));
        assert!(text(&inspect).contains("TRUNCATED OR CORRUPT"), "{name}");
    }
}

#[test]
fn a_length_field_claiming_an_absurd_size_is_refused_without_allocating_it() {
    let dir = scratch("absurd");
    let good = dir.join("good.mcap");
    make_sweep(&good, &[]);
    let bytes = std::fs::read(&good).expect("read");
    let (data, _) = chunk_data(&bytes)[0];
    let chunk = 8; // the header record comes first: find the first chunk record.
    let first_chunk = {
        let len = u64::from_le_bytes(bytes[chunk + 1..chunk + 9].try_into().expect("8"));
        chunk + 9 + len as usize
    };
    assert_eq!(bytes[first_chunk], 0x06, "a chunk follows the header");
    let uncompressed_size = first_chunk + 9 + 16;
    let compressed_size = data - 8;
    let cases = [
        ("record length 2^63", first_chunk + 1, 1u64 << 63),
        ("record length u64::MAX", first_chunk + 1, u64::MAX),
        ("uncompressed size 2^62", uncompressed_size, 1 << 62),
        ("compressed size 2^62", compressed_size, 1 << 62),
        ("header record length 2^40", 9, 1 << 40),
    ];
    for (name, at, value) in cases {
        let mut damaged = bytes.clone();
        damaged[at..at + 8].copy_from_slice(&value.to_le_bytes());
        assert!(verify(&damaged).is_err(), "{name} verified");
        let path = dir.join("absurd.mcap");
        std::fs::write(&path, &damaged).expect("write");
        // An attempt to allocate such a size would abort the process (exit
        // 134) instead of this refusal.
        assert_refused(
            &within_deadline(&["compare", arg(&good), arg(&path)]),
            &format!("compare with {name}"),
        );
        let inspect = within_deadline(&["inspect", arg(&path)]);
        assert_eq!(inspect.status.code(), Some(1), "{name}: {}", text(&inspect));
    }
}

#[test]
fn a_file_over_the_limit_and_a_file_that_is_not_regular_are_refused_unread() {
    let dir = scratch("limits");
    let good = dir.join("good.mcap");
    make_sweep(&good, &[]);

    // A sparse file one byte over the limit: refused from its length alone.
    let huge = dir.join("huge.mcap");
    let file = std::fs::File::create(&huge).expect("create");
    file.set_len(MAX_FILE_BYTES + 1).expect("sparse file");
    drop(file);
    let error = read_verified(&huge).expect_err("over the limit");
    assert!(error.to_string().contains("more than"), "{error}");
    assert_refused(
        &within_deadline(&["compare", arg(&good), arg(&huge)]),
        "compare of a huge file",
    );
    assert_refused(&within_deadline(&["inspect", arg(&huge)]), "inspect huge");
    std::fs::remove_file(&huge).expect("remove");

    // A FIFO with no writer (opening it for reading would wait forever) and a directory.
    let fifo = dir.join("fifo.mcap");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    for path in [&fifo, &dir] {
        assert!(read_verified(path).is_err());
        for args in [
            vec!["compare", arg(&good), arg(path)],
            vec!["inspect", arg(path)],
            vec!["merge", arg(&dir.join("out.mcap")), arg(path)],
        ] {
            let output = within_deadline(&args);
            assert_refused(&output, &format!("{args:?}"));
            assert!(text(&output).contains("not a regular file"), "{args:?}");
        }
    }
}

/// A byte-mutation fuzz of the verified reader and the sweep-file parsers
/// behind it (the cargo-fuzz target fuzz/fuzz_targets/sweep_file.rs does the
/// same with libFuzzer). Runs GEARSWEEP_FUZZ_SECONDS seconds (default 3):
/// never a panic; whatever verifies also parses or is refused with an error.
#[test]
fn mutated_sweep_files_never_panic_the_readers() {
    let dir = scratch("mutate");
    let good = dir.join("good.mcap");
    make_sweep(&good, &[]);
    let bytes = std::fs::read(&good).expect("read");
    let seconds: u64 = std::env::var("GEARSWEEP_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let start = Instant::now();
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut runs, mut verified) = (0u64, 0u64);
    while start.elapsed() < Duration::from_secs(seconds) {
        let mut input = bytes.clone();
        for _ in 0..1 + next() % 8 {
            let at = (next() as usize) % input.len().max(1);
            match next() % 4 {
                0 => input[at] ^= 1 << (next() % 8),
                1 => input[at] = next() as u8,
                2 => input.truncate(at),
                _ => {
                    let end = (at + 8).min(input.len());
                    input[at..end].fill(0xFF);
                }
            }
            if input.is_empty() {
                break;
            }
        }
        runs += 1;
        // What `--resume` reads of a `.partial`: unverified bytes, cut short.
        let _ = gearsweep::output::sweep_file::recovered_parts_of(&input, &good);
        if verify(&input).is_ok() {
            verified += 1;
            let _ = sweep_parts_of(&input, &good);
            let _ = sweep_file_of(&input, &good);
        }
    }
    eprintln!("mutated sweep files: {runs} runs in {seconds} s, {verified} verified");
    assert!(runs > 0);
}

/// What a kill can leave: the file's first `len` bytes (chunks are closed only
/// between members). Every cut recovers whole members only (each with its
/// Poincaré set), with the bytes the finished file holds, and more of them as
/// the cut moves on; the whole file less its summary recovers all.
#[test]
fn a_partial_cut_at_any_byte_recovers_only_whole_members_as_written() {
    use gearsweep::output::schema::{MemberPoincare, MemberSummary};
    use gearsweep::output::sweep_file::{recovered_messages, recovered_parts_of};
    use prost::Message;
    let dir = scratch("partial-cuts");
    let file = dir.join("sweep.mcap");
    let mut args = SWEEP.to_vec();
    args[4] = "2000:3000:20";
    args.extend_from_slice(&["--out", arg(&file)]);
    let run = gearsweep(&args);
    assert!(run.status.success(), "{}", text(&run));
    let bytes = std::fs::read(&file).expect("file");
    let whole = common::member_messages(&file);
    let mut last = 0;
    // Every cut in the first and last 2 KiB, then about 2000 spread between.
    let step = (bytes.len() / 2000).max(1);
    let cuts =
        (0..bytes.len()).filter(|len| *len < 2048 || bytes.len() - len < 2048 || len % step == 0);
    for len in cuts {
        let cut = &bytes[..len];
        let Ok(parts) = recovered_parts_of(cut, &file) else {
            assert_eq!(last, 0, "a longer cut became unreadable at {len}");
            continue;
        };
        assert!(parts.members.len() >= last, "fewer members at {len}");
        last = parts.members.len();
        let mut recovered = std::collections::BTreeMap::new();
        for message in recovered_messages(cut).messages {
            let index = match message.topic.as_str() {
                "/sweep/member" => {
                    MemberSummary::decode(&message.data[..])
                        .expect("decodes")
                        .index
                }
                "/sweep/poincare" => {
                    MemberPoincare::decode(&message.data[..])
                        .expect("decodes")
                        .index
                }
                _ => continue,
            };
            recovered.insert((message.topic, index), message.data);
        }
        let expected: std::collections::BTreeMap<_, _> = whole
            .iter()
            .filter(|(key, _)| parts.members.contains(&key.1))
            .map(|(key, data)| (key.clone(), data.clone()))
            .collect();
        assert_eq!(recovered, expected, "cut at {len} of {}", bytes.len());
    }
    assert_eq!(last, whole.len() / 2, "the file less its summary keeps all");
}

/// `compare` refuses (exit 2, with the reason) what cannot be compared member
/// by member: two `simulate` records (it said "0 members agree", exit 0),
/// sweeps of other recorded cycles (it said "agree") or of other kept points.
#[test]
fn compare_refuses_files_that_are_not_comparable_and_says_why() {
    let dir = scratch("compare-refusals");
    let path = |name: &str| dir.join(name);
    for name in ["a.mcap", "b.mcap"] {
        let run = gearsweep(&[
            "simulate",
            "--transient",
            "5",
            "--cycles",
            "5",
            "--out",
            arg(&path(name)),
        ]);
        assert!(run.status.success(), "{}", text(&run));
    }
    let refused = |a: &str, b: &str, reason: &str| {
        let run = within_deadline(&["compare", arg(&path(a)), arg(&path(b))]);
        assert_eq!(run.status.code(), Some(2), "{a} {b}: {}", text(&run));
        assert!(text(&run).contains(reason), "{a} {b}: {}", text(&run));
    };
    refused("a.mcap", "b.mcap", "holds no sweep members");

    make_sweep(&path("five.mcap"), &[]);
    let six_path = path("six.mcap");
    let mut six = SWEEP.to_vec();
    six[6] = "6";
    six.extend_from_slice(&["--out", arg(&six_path)]);
    let run = gearsweep(&six);
    assert!(run.status.success(), "{}", text(&run));
    refused("five.mcap", "six.mcap", "recorded cycles");
    make_sweep(&path("k10.mcap"), &["--poincare", "10"]);
    refused("five.mcap", "k10.mcap", "--poincare");
    refused("five.mcap", "a.mcap", "holds no sweep members");
}

/// `compare` prints its tolerances and checks as sentences (not Rust debug
/// dumps) and counts members that diverged as diverged, apart from those
/// compared: RK4 at 4 steps per cycle diverges at some speeds.
#[test]
fn compare_prints_readable_tolerances_and_counts_diverged_members_as_diverged() {
    let dir = scratch("compare-diverged");
    let file = dir.join("coarse.mcap");
    let run = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "2000:15000:1000",
        "--steps-per-cycle",
        "4",
        "--transient",
        "50",
        "--cycles",
        "20",
        "--out",
        arg(&file),
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let members = common::member_summaries(&file);
    let diverged = members.iter().filter(|m| m.diverged).count();
    assert!(
        diverged > 0 && diverged < members.len(),
        "{diverged} diverged"
    );
    let compared = within_deadline(&["compare", arg(&file), arg(&file)]);
    let printed = text(&compared);
    assert!(compared.status.success(), "{printed}");
    assert!(
        printed.contains(&format!("compared {} members", members.len() - diverged))
            && printed.contains(&format!("{diverged} diverged ({diverged} in both files")),
        "{printed}"
    );
    assert!(
        printed.contains("tolerances: periodic members"),
        "{printed}"
    );
    assert!(
        !printed.contains("Tolerances {") && !printed.contains("[1e-6"),
        "{printed}"
    );
}

/// A member that diverged stores NaN, not ±∞ (CPU) or ±3.4e38 (GPU f32), in
/// every statistic of its recorded window (docs/OUTPUT.md); the others store
/// finite values.
#[test]
fn diverged_members_store_nan_in_their_window_statistics() {
    let dir = scratch("diverged-nan");
    let file = dir.join("coarse.mcap");
    let run = gearsweep(&[
        "sweep",
        "--backend",
        "cpu",
        "--speed",
        "2000:15000:1000",
        "--steps-per-cycle",
        "4",
        "--transient",
        "50",
        "--cycles",
        "20",
        "--out",
        arg(&file),
    ]);
    assert!(run.status.success(), "{}", text(&run));
    let members = common::member_summaries(&file);
    assert!(members.iter().any(|m| m.diverged) && members.iter().any(|m| !m.diverged));
    for m in &members {
        let statistics = [
            ("surface_share", m.surface_share),
            ("separation_share", m.separation_share),
            ("back_share", m.back_share),
            ("ldmf", m.ldmf),
            ("dte_min_um", m.dte_min_um),
            ("dte_max_um", m.dte_max_um),
            ("dte_pp_um", m.dte_pp_um),
            ("alpha_pp_deg", m.alpha_pp_deg),
            ("dte_rate_min_m_per_s", m.dte_rate_min_m_per_s),
            ("dte_rate_max_m_per_s", m.dte_rate_max_m_per_s),
            ("alpha_min_deg", m.alpha_min_deg),
            ("alpha_max_deg", m.alpha_max_deg),
            ("spectrum_peak_order", m.spectrum_peak_order),
            ("spectrum_peak_um", m.spectrum_peak_um),
        ];
        for (name, value) in statistics {
            if m.diverged {
                assert!(
                    value.is_nan(),
                    "member {} diverged: {name} = {value}",
                    m.index
                );
            } else {
                assert!(value.is_finite(), "member {}: {name} = {value}", m.index);
            }
        }
    }
}

/// An MCAP file whose chunks use a compression this build does not read
/// (another tool's lz4) is named as such by `inspect` and `compare` (`merge`
/// and `--resume` read through the same verified reader), not called
/// truncated or corrupt (issue 27, item 10). The
/// file stands in for one: a gearsweep record whose chunks' compression
/// field names `lz4x`.
#[test]
fn a_chunk_compression_this_build_does_not_read_is_named_not_called_corrupt() {
    let dir = common::scratch("unsupported-compression");
    let good = dir.join("good.mcap");
    let run = common::gearsweep(&[
        "sweep",
        "--quiet",
        "--speed",
        "2000:2400:100",
        "--cycles",
        "10",
        "--transient",
        "10",
        "--backend",
        "cpu",
        "--out",
        good.to_str().expect("utf-8"),
    ]);
    assert!(run.status.success(), "{}", common::text(&run));
    let bytes = std::fs::read(&good).expect("file");
    let (from, to) = (b"\x04\x00\x00\x00zstd", b"\x04\x00\x00\x00lz4x");
    let mut patched = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i..].starts_with(from) {
            patched.extend_from_slice(to);
            i += from.len();
        } else {
            patched.push(bytes[i]);
            i += 1;
        }
    }
    assert_ne!(patched, bytes, "the record has zstd chunks");
    let other = dir.join("other.mcap");
    std::fs::write(&other, &patched).expect("patched");
    let path = other.to_str().expect("utf-8");
    for args in [
        vec!["inspect", path],
        vec!["compare", good.to_str().expect("utf-8"), path],
    ] {
        let run = common::gearsweep(&args);
        assert!(!run.status.success(), "{args:?}");
        let said = common::text(&run);
        assert!(said.contains("compressed with lz4x"), "{args:?}: {said}");
        assert!(!said.contains("truncated or corrupt"), "{args:?}: {said}");
    }
}
