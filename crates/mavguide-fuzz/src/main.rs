//! The fuzzing driver (see `docs/fuzzing.md`):
//!
//! ```text
//! mavguide-fuzz list
//! mavguide-fuzz TARGET|all [--time 20s | --execs N] [--seed S] [--crashes DIR] [--hang 10s]
//! mavguide-fuzz replay TARGET FILE...
//! ```
//!
//! Exit codes: 0 no crash, 1 a crash (saved under the crash directory), 2 bad arguments, 3 a
//! hang (saved by the watchdog).

use mavguide_fuzz::targets::by_name;
use mavguide_fuzz::{fuzz, read_corpus, save_crash, Budget, Config, Target, TARGETS};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

const USAGE: &str = "usage: mavguide-fuzz list
       mavguide-fuzz TARGET|all [--time DURATION | --execs N] [--seed S] [--crashes DIR] [--hang DURATION]
       mavguide-fuzz replay TARGET FILE...
DURATION is seconds, optionally suffixed s, m or ms (20s, 2m, 500ms). Defaults: --time 10s,
--seed 1, --crashes crates/mavguide-fuzz/crashes, --hang 10s.";

fn duration(s: &str) -> Result<Duration, String> {
    let bad = || format!("not a duration: {s}");
    let (num, scale) = if let Some(n) = s.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = s.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = s.strip_suffix('m') {
        (n, 60.0)
    } else {
        (s, 1.0)
    };
    let v: f64 = num.parse().map_err(|_| bad())?;
    Duration::try_from_secs_f64(v * scale).map_err(|_| bad())
}

struct Args {
    targets: Vec<&'static Target>,
    budget: Budget,
    seed: u64,
    crashes: PathBuf,
    hang: Duration,
}

fn parse(args: &[String]) -> Result<Args, String> {
    let (first, rest) = args.split_first().ok_or("no target given")?;
    let targets: Vec<&'static Target> = if first == "all" {
        TARGETS.iter().collect()
    } else {
        vec![by_name(first).ok_or_else(|| format!("unknown target {first} (see `list`)"))?]
    };
    let mut a = Args {
        targets,
        budget: Budget::Time(Duration::from_secs(10)),
        seed: 1,
        crashes: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("crashes"),
        hang: Duration::from_secs(10),
    };
    let mut it = rest.iter();
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--time" => a.budget = Budget::Time(duration(value()?)?),
            "--execs" => {
                let v = value()?;
                let n = v.replace('_', "");
                let n = n
                    .parse::<u64>()
                    .ok()
                    .or_else(|| {
                        n.parse::<f64>()
                            .ok()
                            .filter(|f| *f >= 0.0)
                            .map(|f| f as u64)
                    })
                    .ok_or_else(|| format!("not a count: {v}"))?;
                a.budget = Budget::Execs(n);
            }
            "--seed" => {
                let v = value()?;
                a.seed = v.parse().map_err(|_| format!("not a seed: {v}"))?;
            }
            "--crashes" => a.crashes = PathBuf::from(value()?),
            "--hang" => a.hang = duration(value()?)?,
            other => return Err(format!("unknown flag {other}")),
        }
    }
    Ok(a)
}

/// Each target's own seed: the run's seed mixed with its name, so targets run in one
/// invocation do not share a mutation sequence.
fn target_seed(seed: u64, name: &str) -> u64 {
    seed ^ mavguide_fuzz::fnv1a(name.as_bytes())
}

fn run(a: &Args) -> ExitCode {
    let (mut total_execs, mut total_s) = (0u64, 0.0);
    for t in &a.targets {
        let seeds = match read_corpus(&mavguide_fuzz::corpus_dir(t.name)) {
            Ok(s) => s.into_iter().map(|(_, b)| b).collect::<Vec<_>>(),
            Err(e) => {
                eprintln!("{}: cannot read its corpus: {e}", t.name);
                return ExitCode::from(2);
            }
        };
        let cfg = Config {
            seed: target_seed(a.seed, t.name),
            fresh_one_in: if t.structured { 4 } else { 0 },
            hang: Some(a.hang),
            crash_dir: Some(a.crashes.clone()),
            ..Config::new(t.name, a.budget)
        };
        let r = fuzz(&t.run, &seeds, t.dict, &cfg);
        total_execs += r.execs;
        total_s += r.elapsed.as_secs_f64();
        println!(
            "{}: {} execs in {:.1} s ({:.0}/s), {} accepted, {} seeds, slowest input {:.1} ms, {} crashes",
            t.name,
            r.execs,
            r.elapsed.as_secs_f64(),
            r.rate(),
            r.accepted,
            seeds.len(),
            r.slowest.as_secs_f64() * 1e3,
            usize::from(r.crash.is_some()),
        );
        if let Some(c) = &r.crash {
            eprintln!("{}: CRASH ({}): {}", t.name, c.kind.name(), c.message);
            match save_crash(&a.crashes, t.name, c.kind, &c.input, &c.message) {
                Ok(p) => eprintln!(
                    "{}: input saved to {} (replay: mavguide-fuzz replay {} {})",
                    t.name,
                    p.display(),
                    t.name,
                    p.display()
                ),
                Err(e) => eprintln!("{}: cannot save the input: {e}", t.name),
            }
            return ExitCode::FAILURE;
        }
    }
    if a.targets.len() > 1 {
        println!(
            "all: {total_execs} execs in {total_s:.1} s ({:.0}/s), 0 crashes",
            total_execs as f64 / total_s.max(1e-9)
        );
    }
    ExitCode::SUCCESS
}

fn replay(args: &[String]) -> ExitCode {
    let Some((name, files)) = args.split_first() else {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    };
    let Some(t) = by_name(name) else {
        eprintln!("unknown target {name} (see `list`)");
        return ExitCode::from(2);
    };
    let mut failed = false;
    for f in files {
        let input = match std::fs::read(f) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("{f}: {e}");
                return ExitCode::from(2);
            }
        };
        match mavguide_fuzz::runner::run_one(&t.run, &input) {
            Ok(v) => println!("{f}: {v:?}"),
            Err(c) => {
                println!("{f}: CRASH ({}): {}", c.kind.name(), c.message);
                failed = true;
            }
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("list") => {
            for t in TARGETS {
                println!("{:<18} {}", t.name, t.about);
            }
            ExitCode::SUCCESS
        }
        Some("replay") => replay(&args[1..]),
        Some("-h" | "--help") | None => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some(_) => match parse(&args) {
            Ok(a) => run(&a),
            Err(e) => {
                eprintln!("{e}\n{USAGE}");
                ExitCode::from(2)
            }
        },
    }
}
