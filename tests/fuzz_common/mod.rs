//! Shared machinery of the property ("fuzz") tests `tests/fuzz_*.rs`: a deterministic PRNG,
//! byte- and JSON-level mutators, and a harness that runs a parser on many mutated inputs
//! inside `catch_unwind`, saves any input that panicked to `target/fuzz-crashes/`, and fails
//! naming the case, the seed and the saved file.
//!
//! Every run is deterministic: case `i` of target `t` uses the PRNG seeded with
//! `FUZZ_SEED ^ hash(t) ^ i`, so a failure is reproduced by its case number. The number of cases
//! is the target's default times `UNWEAVE_FUZZ_SCALE` (an integer, default 1) for longer runs.
//!
//! A case that runs longer than `UNWEAVE_FUZZ_CASE_TIMEOUT_S` seconds (default 60; a case
//! normally takes well under 10 ms) is a hang: a watchdog thread names it and ends the test
//! process with a failure, since a stuck parser cannot be interrupted from outside. Its input is
//! written by re-running with `UNWEAVE_FUZZ_DUMP=<case>`.
#![allow(dead_code)]

use serde_json::Value;
use std::io::Write as _;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Base seed of every fuzz run (fixed: runs are reproducible).
pub const FUZZ_SEED: u64 = 0x756e_7765_6176_6521; // "unweave!"

/// The case in progress, for the watchdog: (case number, label, when it started).
type Running = Arc<Mutex<Option<(usize, String, Instant)>>>;

/// Stops the watchdog when dropped, however [`run_cases`] ends (returns, or panics).
struct StopWatchdog(Arc<AtomicBool>);

impl Drop for StopWatchdog {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

/// Starts the hang watchdog of [`run_cases`]: every 100 ms it looks at the running case, and one
/// running longer than `limit` ends the process with exit status 101 after naming it. It stops
/// when `done` is set.
fn watchdog(name: &str, running: Running, done: Arc<AtomicBool>, limit: Duration) {
    let name = name.to_owned();
    std::thread::spawn(move || {
        while !done.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(100));
            let stuck = running
                .lock()
                .ok()
                .and_then(|r| r.as_ref().filter(|(_, _, t)| t.elapsed() > limit).cloned());
            if let Some((case, label, _)) = stuck {
                // Straight to the process's stderr: the test harness captures `eprintln!`, and
                // its capture is lost when the process exits.
                let _ = writeln!(
                    std::io::stderr().lock(),
                    "fuzz {name}: case {case} ({label}) has run for more than {} s: a hang. \
                     Re-run with UNWEAVE_FUZZ_DUMP={case} to write its input to target/fuzz-crashes/.",
                    limit.as_secs()
                );
                std::process::exit(101);
            }
        }
    });
}

/// SplitMix64 (Steele, Lea & Flood 2014): small, fast, good enough to drive mutations.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    pub fn chance(&mut self, p: f64) -> bool {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }

    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

/// The cases to run: `default × UNWEAVE_FUZZ_SCALE`.
pub fn case_count(default: usize) -> usize {
    let scale = std::env::var("UNWEAVE_FUZZ_SCALE")
        .ok()
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or(1)
        .max(1);
    default * scale
}

/// Bytes that often break parsers, for insertion and overwriting.
const INTERESTING_BYTES: &[u8] = &[
    0, 0xff, 0x7f, 0x80, b'"', b'\\', b',', b'.', b'-', b'e', b'#', b'\n', b'\r', b'{', b'[', b']',
    b'}', b':', b' ', b'0', b'9',
];

/// One random byte-level mutation: flip bits, overwrite, insert, delete a run, duplicate a run,
/// or truncate.
pub fn mutate_bytes(rng: &mut Rng, data: &mut Vec<u8>) {
    if data.is_empty() {
        data.push(*rng.pick(INTERESTING_BYTES));
        return;
    }
    match rng.below(7) {
        0 => {
            let i = rng.below(data.len());
            data[i] ^= 1 << rng.below(8);
        }
        1 => {
            let i = rng.below(data.len());
            data[i] = if rng.chance(0.5) {
                *rng.pick(INTERESTING_BYTES)
            } else {
                rng.next_u64() as u8
            };
        }
        2 => {
            let i = rng.below(data.len() + 1);
            let n = 1 + rng.below(8);
            for _ in 0..n {
                data.insert(i, *rng.pick(INTERESTING_BYTES));
            }
        }
        3 => {
            let i = rng.below(data.len());
            let n = (1 + rng.below(64)).min(data.len() - i);
            data.drain(i..i + n);
        }
        4 => {
            let i = rng.below(data.len());
            let n = (1 + rng.below(64)).min(data.len() - i);
            let run: Vec<u8> = data[i..i + n].to_vec();
            let at = rng.below(data.len() + 1);
            data.splice(at..at, run);
        }
        5 => data.truncate(rng.below(data.len())),
        _ => {
            // Overwrite a little-endian u32 with an extreme value (lengths, counts, offsets).
            if data.len() >= 4 {
                let i = rng.below(data.len() - 3);
                let v: u32 = *rng.pick(&[0, 1, 0x7fff_ffff, 0x8000_0000, 0xffff_ffff, 0x1000_0000]);
                data[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
    }
}

/// Hostile JSON values: wrong types, extremes of range, indices far out of bounds.
fn hostile_value(rng: &mut Rng) -> Value {
    use serde_json::json;
    match rng.below(16) {
        0 => json!(-1),
        1 => json!(0),
        2 => json!(4_294_967_296u64),
        3 => json!(9_007_199_254_740_993u64),
        4 => json!(1e308),
        5 => json!(-1e308),
        6 => json!(1e-320),
        7 => json!(""),
        8 => json!("NaN"),
        9 => json!([]),
        10 => json!({}),
        11 => json!(null),
        12 => json!(true),
        13 => json!([0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]),
        14 => json!(2_147_483_647),
        _ => json!(0.5),
    }
}

/// All JSON pointers of `v` (objects and arrays included), for choosing a mutation site.
fn pointers(v: &Value, here: String, out: &mut Vec<String>) {
    out.push(here.clone());
    match v {
        Value::Object(map) => {
            for (k, child) in map {
                let k = k.replace('~', "~0").replace('/', "~1");
                pointers(child, format!("{here}/{k}"), out);
            }
        }
        Value::Array(items) => {
            // Long arrays (inline data) are sampled, not enumerated.
            for (i, child) in items.iter().enumerate().take(16) {
                pointers(child, format!("{here}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// One random JSON-level mutation: replace a value with a hostile one, perturb a number,
/// delete a member or element, or copy one subtree over another (e.g. a node into its own
/// children, making cycles and shared references).
pub fn mutate_json(rng: &mut Rng, doc: &mut Value) {
    let mut all = Vec::new();
    pointers(doc, String::new(), &mut all);
    let target = rng.pick(&all).clone();
    if target.is_empty() {
        *doc = hostile_value(rng);
        return;
    }
    match rng.below(5) {
        0 | 1 => {
            let v = hostile_value(rng);
            if let Some(slot) = doc.pointer_mut(&target) {
                *slot = v;
            }
        }
        2 => {
            if let Some(slot) = doc.pointer_mut(&target) {
                if let Some(x) = slot.as_f64() {
                    let factor = *rng.pick(&[-1.0, 2.0, 0.5, 1e9, 1e-9, 0.0]);
                    let delta = *rng.pick(&[-1.0, 1.0, 0.0]);
                    *slot = serde_json::json!(x * factor + delta);
                } else {
                    *slot = hostile_value(rng);
                }
            }
        }
        3 => {
            let (parent, key) = target.rsplit_once('/').expect("non-empty pointer");
            match doc.pointer_mut(parent) {
                Some(Value::Object(map)) => {
                    let key = key.replace("~1", "/").replace("~0", "~");
                    map.remove(&key);
                }
                Some(Value::Array(items)) => {
                    if let Ok(i) = key.parse::<usize>() {
                        if i < items.len() {
                            items.remove(i);
                        }
                    }
                }
                _ => {}
            }
        }
        _ => {
            let source = rng.pick(&all).clone();
            if let Some(v) = doc.pointer(&source).cloned() {
                if let Some(slot) = doc.pointer_mut(&target) {
                    *slot = v;
                }
            }
        }
    }
}

thread_local! {
    /// Set while this thread runs fuzz cases: their caught panics are not printed.
    static SILENT: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Where the last silenced panic happened (`file:line:column`).
    static LOCATION: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// Installs (once per process) a panic hook that is silent on fuzzing threads and the default
/// hook everywhere else, so real test failures still print.
fn install_quiet_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if SILENT.with(std::cell::Cell::get) {
                let at = info
                    .location()
                    .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()))
                    .unwrap_or_default();
                LOCATION.with(|l| *l.borrow_mut() = at);
            } else {
                default(info);
            }
        }));
    });
}

/// What one case of a target did.
pub enum Outcome {
    /// The parser accepted the input.
    Accepted,
    /// The parser refused it with this message.
    Refused(String),
    /// The input hit a defect already reported (with an ignored regression test); the text
    /// names it. Counted and printed, not failed on.
    Known(&'static str),
}

/// Runs `cases` cases of target `name`: `make(rng, case)` builds an input (bytes, plus a label
/// for the report), `run` parses it. Panics are caught and reported with the saved input;
/// `check_error` validates each error message (e.g. that it names the source). Returns
/// (accepted, refused) and prints the time taken. Panics whose location contains one of
/// `known_panics` (already reported, with an ignored regression test) are counted and printed
/// but do not fail the run.
pub fn run_cases(
    name: &str,
    cases: usize,
    mut make: impl FnMut(&mut Rng, usize) -> (Vec<u8>, String),
    run: impl Fn(&[u8]) -> Outcome,
    check_error: impl Fn(&str) -> Result<(), String>,
    known_panics: &[&str],
) -> (usize, usize) {
    let start = Instant::now();
    let (mut accepted, mut refused) = (0, 0);
    let mut failures: Vec<String> = Vec::new();
    // Panics by location: the first input of each is saved, the others counted.
    let mut panic_sites: std::collections::BTreeMap<String, usize> = Default::default();
    let mut known_defects: std::collections::BTreeMap<&'static str, usize> = Default::default();
    let crash_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-crashes");
    install_quiet_hook();
    SILENT.with(|s| s.set(true));
    // UNWEAVE_FUZZ_DUMP=N writes case N's input to target/fuzz-crashes and runs nothing (to
    // reproduce a case that hangs rather than panics).
    let dump: Option<usize> = std::env::var("UNWEAVE_FUZZ_DUMP")
        .ok()
        .and_then(|s| s.parse().ok());
    let limit = Duration::from_secs(
        std::env::var("UNWEAVE_FUZZ_CASE_TIMEOUT_S")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(60),
    );
    let running: Running = Arc::default();
    let done = Arc::new(AtomicBool::new(false));
    watchdog(name, Arc::clone(&running), Arc::clone(&done), limit);
    let _stop = StopWatchdog(done);
    for case in 0..cases {
        let mut rng = Rng::new(FUZZ_SEED ^ fnv1a(name) ^ (case as u64).wrapping_mul(0x9e37_79b9));
        let (input, label) = make(&mut rng, case);
        if let Ok(mut r) = running.lock() {
            *r = Some((case, label.clone(), Instant::now()));
        }
        if let Some(wanted) = dump {
            if case == wanted {
                let path = crash_dir.join(format!("{name}-case-{case}.bin"));
                let _ = std::fs::create_dir_all(&crash_dir);
                std::fs::write(&path, &input).unwrap();
                eprintln!("case {case} ({label}) written to {}", path.display());
                return (1, 1);
            }
            continue;
        }
        match catch_unwind(AssertUnwindSafe(|| run(&input))) {
            Ok(Outcome::Accepted) => accepted += 1,
            Ok(Outcome::Known(what)) => *known_defects.entry(what).or_insert(0) += 1,
            Ok(Outcome::Refused(message)) => {
                refused += 1;
                if let Err(why) = check_error(&message) {
                    failures.push(format!("case {case} ({label}): {why}: {message}"));
                }
            }
            Err(payload) => {
                let what = payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                    .unwrap_or_default();
                let at = LOCATION.with(|l| l.borrow().clone());
                let count = panic_sites.entry(at.clone()).or_insert(0);
                *count += 1;
                let known = known_panics.iter().any(|k| at.contains(k));
                if *count == 1 && !known {
                    let _ = std::fs::create_dir_all(&crash_dir);
                    let file = crash_dir.join(format!("{name}-case{case}.bin"));
                    let _ = std::fs::write(&file, &input);
                    failures.push(format!(
                        "case {case} ({label}) PANICKED at {at}: {what} — input saved to {}",
                        file.display()
                    ));
                }
            }
        }
        if failures.len() >= 50 {
            break;
        }
    }
    SILENT.with(|s| s.set(false));
    let elapsed: Duration = start.elapsed();
    eprintln!(
        "fuzz {name}: {cases} cases in {:.2} s ({accepted} accepted, {refused} refused)",
        elapsed.as_secs_f64()
    );
    for (what, n) in &known_defects {
        eprintln!("fuzz {name}: {n} cases hit a KNOWN defect: {what}");
    }
    for (at, n) in &panic_sites {
        let known = known_panics.iter().any(|k| at.contains(k));
        let tag = if known {
            " (KNOWN, see the ignored regression tests)"
        } else {
            ""
        };
        eprintln!("fuzz {name}: {n} panics at {at}{tag}");
    }
    assert!(failures.is_empty(), "fuzz {name}:\n{}", failures.join("\n"));
    (accepted, refused)
}

/// The error names the source and says something after it, on one line.
pub fn names_source(source: &str) -> impl Fn(&str) -> Result<(), String> + '_ {
    move |message: &str| {
        if !message.contains(source) {
            return Err(format!("error does not name `{source}`"));
        }
        if message.trim_end().ends_with(':') || message.trim() == source {
            return Err("error says nothing after the source".to_owned());
        }
        if message.contains('\n') {
            return Err("error is not one line".to_owned());
        }
        Ok(())
    }
}

/// Runs `cases` cases of the glTF JSON file `seed` mutated 1–3 times each ([`mutate_json`]),
/// loaded as `name`: each must load or fail with one line naming `name`, never panic (nor be
/// caught panicking by the loader's own `catch_unwind`). Returns (accepted, refused).
pub fn mutated_gltf_seed(label: &str, seed: &str, name: &str, cases: usize) -> (usize, usize) {
    use std::path::Path;
    use unweave::scene::Scene;
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(seed).unwrap()).unwrap();
    run_cases(
        label,
        cases,
        |rng, _| {
            let mut mutated = doc.clone();
            for _ in 0..1 + rng.below(3) {
                mutate_json(rng, &mut mutated);
            }
            (
                mutated.to_string().into_bytes(),
                format!("json mutation of {label}"),
            )
        },
        |bytes| match Scene::load_from_slice(bytes, Path::new(name), Path::new(".")) {
            Ok(_) => Outcome::Accepted,
            Err(e) if e.message.contains("internal error") => {
                panic!("the loader panicked (caught by its catch_unwind): {e}")
            }
            Err(e) => Outcome::Refused(e.to_string()),
        },
        names_source(name),
        &[],
    )
}
