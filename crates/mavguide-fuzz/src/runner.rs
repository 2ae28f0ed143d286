//! The fuzzing loop: every seed once, then mutations of a pool (the seeds plus the mutants a
//! target accepted, so that inputs drift deeper than the parser's first error), each run under
//! `catch_unwind` with a quiet panic hook, until the budget is spent or something breaks.
//!
//! A watchdog thread stops the process (exit code 3) when one input runs longer than
//! [`Config::hang`], after saving it: a hang cannot be unwound out of.

use crate::mutate::Mutator;
use crate::targets::Verdict;
use std::cell::{Cell, RefCell};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, Once};
use std::time::{Duration, Instant};

/// How long to fuzz.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// This many executions in all (seeds included).
    Execs(u64),
    /// This much wall-clock time (at least the seeds are run).
    Time(Duration),
}

/// One fuzzing run's settings.
#[derive(Clone, Debug)]
pub struct Config {
    /// Drives every choice of the mutator: the same seed gives the same inputs.
    pub seed: u64,
    /// How long to run.
    pub budget: Budget,
    /// The largest input made, bytes.
    pub max_len: usize,
    /// For targets fed `arbitrary`-structured bytes: one input in this many is fresh random
    /// bytes rather than a mutant (0: never).
    pub fresh_one_in: usize,
    /// An input running longer than this is a hang: it is saved to `crash_dir` (if set) and
    /// the process exits with code 3. `None`: no watchdog.
    pub hang: Option<Duration>,
    /// Where the watchdog saves a hanging input.
    pub crash_dir: Option<PathBuf>,
    /// The target's name, for the crash file.
    pub name: String,
}

impl Config {
    /// A run of `budget` with seed 1, inputs up to [`crate::MAX_INPUT`], no watchdog.
    pub fn new(name: &str, budget: Budget) -> Self {
        Config {
            seed: 1,
            budget,
            max_len: crate::MAX_INPUT,
            fresh_one_in: 0,
            hang: None,
            crash_dir: None,
            name: name.to_owned(),
        }
    }
}

/// What went wrong.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrashKind {
    /// The target panicked.
    Panic,
    /// The target's own check failed (a non-finite command, a broken promise of a reader).
    Check,
    /// One input ran longer than [`Config::hang`].
    Hang,
}

impl CrashKind {
    /// The name used in crash files and messages.
    pub fn name(self) -> &'static str {
        match self {
            CrashKind::Panic => "panic",
            CrashKind::Check => "check",
            CrashKind::Hang => "hang",
        }
    }
}

/// An input that broke the target.
#[derive(Clone, Debug, PartialEq)]
pub struct Crash {
    /// What happened.
    pub kind: CrashKind,
    /// The panic's message and location, or the failed check's.
    pub message: String,
    /// The input, to replay.
    pub input: Vec<u8>,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct Report {
    /// Inputs run.
    pub execs: u64,
    /// Of which the target accepted (parsed, built) this many.
    pub accepted: u64,
    /// Wall-clock time.
    pub elapsed: Duration,
    /// The longest any one input took.
    pub slowest: Duration,
    /// The first crash, which ended the run.
    pub crash: Option<Crash>,
}

impl Report {
    /// Executions per second.
    pub fn rate(&self) -> f64 {
        self.execs as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

thread_local! {
    /// Set while this thread runs a target: its panics are recorded, not printed.
    static QUIET: Cell<bool> = const { Cell::new(false) };
    /// The last panic's message and location on this thread.
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Installs (once) a panic hook that records panics on threads running a target instead of
/// printing them (a fuzzer expects many), and leaves every other panic to the default hook.
fn install_quiet_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if QUIET.with(Cell::get) {
                let payload = info.payload();
                let msg = payload
                    .downcast_ref::<&str>()
                    .map(|s| (*s).to_owned())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "(non-string panic payload)".to_owned());
                let at = info
                    .location()
                    .map(|l| format!(" at {}:{}", l.file(), l.line()))
                    .unwrap_or_default();
                LAST_PANIC.with(|p| *p.borrow_mut() = Some(format!("{msg}{at}")));
            } else {
                default(info);
            }
        }));
    });
}

/// Runs `target` once on `input`: its verdict, or the crash.
pub fn run_one(
    target: &dyn Fn(&[u8]) -> Result<Verdict, String>,
    input: &[u8],
) -> Result<Verdict, Crash> {
    install_quiet_hook();
    QUIET.with(|q| q.set(true));
    let result = catch_unwind(AssertUnwindSafe(|| target(input)));
    QUIET.with(|q| q.set(false));
    match result {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(message)) => Err(Crash {
            kind: CrashKind::Check,
            message,
            input: input.to_vec(),
        }),
        Err(_) => Err(Crash {
            kind: CrashKind::Panic,
            message: LAST_PANIC
                .with(|p| p.borrow_mut().take())
                .unwrap_or_else(|| "panic".to_owned()),
            input: input.to_vec(),
        }),
    }
}

/// At most this many accepted mutants are kept in the pool beside the seeds.
const POOL_CAP: usize = 512;

/// The watchdog's view of the loop: when the running input started (ms since the run's start,
/// `u64::MAX` between inputs) and a copy of it.
struct Watch {
    started_ms: AtomicU64,
    input: Mutex<Vec<u8>>,
    done: AtomicBool,
}

fn spawn_watchdog(
    watch: Arc<Watch>,
    t0: Instant,
    cfg: &Config,
) -> Option<std::thread::JoinHandle<()>> {
    let limit = cfg.hang?;
    let (dir, name) = (cfg.crash_dir.clone(), cfg.name.clone());
    Some(std::thread::spawn(move || {
        let tick = (limit / 10).clamp(Duration::from_millis(10), Duration::from_millis(500));
        while !watch.done.load(Ordering::Relaxed) {
            std::thread::sleep(tick);
            let s = watch.started_ms.load(Ordering::Relaxed);
            let now = t0.elapsed().as_millis() as u64;
            if s != u64::MAX && now.saturating_sub(s) > limit.as_millis() as u64 {
                let input = watch.input.lock().map(|i| i.clone()).unwrap_or_default();
                let message = format!("one input ran longer than {limit:?}");
                eprintln!("{name}: HANG: {message}");
                if let Some(dir) = &dir {
                    match crate::save_crash(dir, &name, CrashKind::Hang, &input, &message) {
                        Ok(p) => eprintln!("{name}: input saved to {}", p.display()),
                        Err(e) => eprintln!("{name}: cannot save the input: {e}"),
                    }
                }
                std::process::exit(3);
            }
        }
    }))
}

/// Fuzzes `target` from `seeds` as `cfg` says; `dict` is the format's tokens for the mutator.
/// Stops at the first crash.
pub fn fuzz(
    target: &dyn Fn(&[u8]) -> Result<Verdict, String>,
    seeds: &[Vec<u8>],
    dict: &[&str],
    cfg: &Config,
) -> Report {
    let t0 = Instant::now();
    let watch = Arc::new(Watch {
        started_ms: AtomicU64::new(u64::MAX),
        input: Mutex::new(Vec::new()),
        done: AtomicBool::new(false),
    });
    let dog = spawn_watchdog(Arc::clone(&watch), t0, cfg);
    let mut report = Report {
        execs: 0,
        accepted: 0,
        elapsed: Duration::ZERO,
        slowest: Duration::ZERO,
        crash: None,
    };
    let mut mutator = Mutator::new(cfg.seed, cfg.max_len);
    let mut pool: Vec<Vec<u8>> = seeds
        .iter()
        .map(|s| s[..s.len().min(cfg.max_len)].to_vec())
        .collect();
    if pool.is_empty() {
        pool.push(Vec::new());
    }
    let n_seeds = pool.len();
    let mut input = Vec::new();
    let mut kept = 0usize;
    loop {
        let i = report.execs as usize;
        let spent = match cfg.budget {
            Budget::Execs(n) => report.execs >= n,
            // The clock is read every 64 inputs: cheap next to the fast targets.
            Budget::Time(d) => i >= n_seeds && i.is_multiple_of(64) && t0.elapsed() >= d,
        };
        if spent {
            break;
        }
        if i < n_seeds {
            input.clone_from(&pool[i]);
        } else if cfg.fresh_one_in > 0 && mutator.rng().one_in(cfg.fresh_one_in) {
            mutator.fresh(&mut input);
        } else {
            let a = mutator.rng().below(pool.len());
            let b = mutator.rng().below(pool.len());
            let (base, other) = (&pool[a], &pool[b]);
            mutator.mutate(base, other, dict, &mut input);
        }
        if dog.is_some() {
            if let Ok(mut w) = watch.input.lock() {
                w.clone_from(&input);
            }
            watch
                .started_ms
                .store(t0.elapsed().as_millis() as u64, Ordering::Relaxed);
        }
        let start = Instant::now();
        let result = run_one(target, &input);
        report.slowest = report.slowest.max(start.elapsed());
        watch.started_ms.store(u64::MAX, Ordering::Relaxed);
        report.execs += 1;
        match result {
            Ok(Verdict::Accepted) => {
                report.accepted += 1;
                if i >= n_seeds {
                    // Keep it: later mutants start past the parser's first error.
                    if pool.len() < n_seeds + POOL_CAP {
                        pool.push(input.clone());
                    } else {
                        let slot = n_seeds + kept % POOL_CAP;
                        pool[slot].clone_from(&input);
                    }
                    kept += 1;
                }
            }
            Ok(Verdict::Rejected) => {}
            Err(crash) => {
                report.crash = Some(crash);
                break;
            }
        }
    }
    watch.done.store(true, Ordering::Relaxed);
    if let Some(d) = dog {
        let _ = d.join();
    }
    report.elapsed = t0.elapsed();
    report
}
