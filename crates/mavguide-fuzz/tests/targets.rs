//! Every target over its seed corpus and a few thousand mutants; the harness shown to catch
//! panics, failed checks and hangs, to replay them, and to be deterministic.

use mavguide_fuzz::runner::run_one;
use mavguide_fuzz::{
    corpus_dir, fuzz, read_corpus, save_crash, Budget, Config, CrashKind, Target, Verdict, TARGETS,
};
use std::process::Command;

fn seeds(t: &Target) -> Vec<Vec<u8>> {
    read_corpus(&corpus_dir(t.name))
        .unwrap_or_else(|e| panic!("{}: {e}", t.name))
        .into_iter()
        .map(|(_, b)| b)
        .collect()
}

/// Mutants per target in this test: enough to leave the seeds, few enough for a debug build
/// (enhanced guidance plans at every step, unoptimised here).
fn execs_for(t: &Target) -> u64 {
    match t.name {
        "guidance-enhanced" => 400,
        "guidance-thesis" => 2000,
        "osm-xml" | "osm-pbf" => 3000,
        _ => 4000,
    }
}

#[test]
fn every_target_survives_its_corpus_and_its_mutants() {
    for t in TARGETS {
        let seeds = seeds(t);
        let cfg = Config {
            fresh_one_in: if t.structured { 4 } else { 0 },
            ..Config::new(t.name, Budget::Execs(seeds.len() as u64 + execs_for(t)))
        };
        let r = fuzz(&t.run, &seeds, t.dict, &cfg);
        assert!(r.crash.is_none(), "{}: {:?}", t.name, r.crash);
        assert_eq!(r.execs, seeds.len() as u64 + execs_for(t), "{}", t.name);
        // Some mutants get past the parser: the pool grows beyond the seeds.
        assert!(r.accepted > seeds.len() as u64 / 2, "{}: {r:?}", t.name);
    }
}

#[test]
fn every_corpus_is_small_and_has_a_seed_the_target_accepts() {
    for t in TARGETS {
        let seeds = seeds(t);
        assert!(!seeds.is_empty(), "{}: no seeds", t.name);
        let total: usize = seeds.iter().map(Vec::len).sum();
        assert!(total <= 16 << 10, "{}: {total} bytes of seeds", t.name);
        let accepted = seeds
            .iter()
            .filter(|s| run_one(&t.run, s) == Ok(Verdict::Accepted))
            .count();
        assert!(accepted > 0, "{}: no seed is accepted", t.name);
    }
}

#[test]
fn every_guidance_mode_has_a_target() {
    for mode in mavguide_scenario::GuidanceMode::ALL {
        let name = format!("guidance-{}", mode.name());
        assert!(
            TARGETS.iter().any(|t| t.name == name),
            "no fuzz target {name}: add one in src/targets/guidance.rs"
        );
    }
}

/// Panics on inputs holding `!`, which no seed does: only a mutant can find it.
fn panics_on_bang(input: &[u8]) -> Result<Verdict, String> {
    if input.contains(&b'!') {
        let v: Vec<u8> = Vec::new();
        let _ = v[input.len()];
    }
    Ok(Verdict::Accepted)
}

#[test]
fn a_panic_is_caught_saved_and_replayed() {
    let cfg = Config::new("bang", Budget::Execs(100_000));
    let r = fuzz(&panics_on_bang, &[b"hello world".to_vec()], &[], &cfg);
    let crash = r
        .crash
        .expect("the mutator writes a '!' within 100,000 inputs");
    assert_eq!(crash.kind, CrashKind::Panic);
    assert!(crash.input.contains(&b'!'));
    assert!(
        crash.message.contains("index out of bounds"),
        "{}",
        crash.message
    );
    assert!(crash.message.contains("targets.rs"), "{}", crash.message);
    assert!(r.execs < 100_000);
    // Replayed, the input crashes again the same way.
    let again = run_one(&panics_on_bang, &crash.input).unwrap_err();
    assert_eq!(again.kind, CrashKind::Panic);
    // Saved outside the corpus, by a name that depends only on the input.
    let dir = tempfile::tempdir().unwrap();
    let p = save_crash(dir.path(), "bang", crash.kind, &crash.input, &crash.message).unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), crash.input);
    let q = save_crash(dir.path(), "bang", crash.kind, &crash.input, &crash.message).unwrap();
    assert_eq!(p, q);
    assert!(p
        .file_name()
        .unwrap()
        .to_string_lossy()
        .starts_with("bang-panic-"));
}

#[test]
fn a_failed_check_is_a_crash_too() {
    let nan_command = |input: &[u8]| -> Result<Verdict, String> {
        if input.len() > 20 {
            Err(format!("a {}-byte input made a NaN command", input.len()))
        } else {
            Ok(Verdict::Rejected)
        }
    };
    let cfg = Config::new("check", Budget::Execs(10_000));
    let r = fuzz(&nan_command, &[b"short".to_vec()], &[], &cfg);
    let crash = r.crash.expect("inserts grow an input past 20 bytes");
    assert_eq!(crash.kind, CrashKind::Check);
    assert!(crash.message.contains("NaN command"));
    assert!(crash.input.len() > 20);
}

#[test]
fn the_same_seed_runs_the_same_inputs() {
    let run = |seed| {
        let seen = std::cell::RefCell::new(Vec::new());
        let record = |input: &[u8]| -> Result<Verdict, String> {
            seen.borrow_mut().push(mavguide_fuzz::fnv1a(input));
            // Accept some, so that the pool (and with it the choices) changes along the way.
            Ok(if input.len().is_multiple_of(3) {
                Verdict::Accepted
            } else {
                Verdict::Rejected
            })
        };
        let cfg = Config {
            seed,
            fresh_one_in: 5,
            ..Config::new("det", Budget::Execs(3000))
        };
        let r = fuzz(
            &record,
            &[b"abc".to_vec(), b"{\"x\": 1}".to_vec()],
            &["tok"],
            &cfg,
        );
        (r.accepted, seen.into_inner())
    };
    assert_eq!(run(42), run(42));
    assert_ne!(run(42).1, run(43).1);
}

#[test]
fn inputs_are_capped() {
    let longest = std::cell::Cell::new(0);
    let measure = |input: &[u8]| -> Result<Verdict, String> {
        longest.set(longest.get().max(input.len()));
        Ok(Verdict::Accepted)
    };
    let cfg = Config {
        max_len: 100,
        fresh_one_in: 3,
        ..Config::new("cap", Budget::Execs(5000))
    };
    let r = fuzz(&measure, &[vec![b'x'; 500]], &[], &cfg);
    assert!(r.crash.is_none());
    assert!(longest.get() <= 100, "{}", longest.get());
}

fn driver() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mavguide-fuzz"))
}

#[test]
fn the_driver_runs_a_target_and_replays_its_corpus() {
    let out = driver()
        .args(["runs-csv", "--execs", "300", "--seed", "5"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("runs-csv: 300 execs in "), "{text}");
    assert!(text.contains(", 0 crashes"), "{text}");
    let seed = corpus_dir("runs-csv").join("minimal.csv");
    let out = driver()
        .args(["replay", "runs-csv"])
        .arg(&seed)
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("Accepted"));
    let out = driver().args(["no-such-target"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
}

#[test]
fn the_watchdog_saves_a_hanging_input_and_stops() {
    // With a 1 ms limit, any of enhanced guidance's longer flights counts as a hang.
    let dir = tempfile::tempdir().unwrap();
    let out = driver()
        .args([
            "guidance-enhanced",
            "--time",
            "60s",
            "--hang",
            "1ms",
            "--crashes",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(3), "{out:?}");
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("HANG"),
        "{out:?}"
    );
    let saved: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        saved
            .iter()
            .any(|n| n.starts_with("guidance-enhanced-hang-") && !n.ends_with(".txt")),
        "{saved:?}"
    );
}
