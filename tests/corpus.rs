//! Hostile input, as files and flags: every case of `tests/corpus` ends with status 0 or 1
//! within the time limit and at most one line on standard error, never a panic, an abort or a
//! hang; the library functions behind the files return `Err` (under a small stack, so that
//! unbounded recursion would show).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The most a case may take (debug build, two cores).
const LIMIT: Duration = Duration::from_secs(60);

/// The stack of the threads that read the corpus files: far smaller than a main thread's.
const SMALL_STACK: usize = 256 * 1024;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The example binaries `cargo test` built beside this test.
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test binary path");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps");
    let path = dir.join("examples").join(name);
    assert!(
        path.exists(),
        "{} is missing: `cargo test --workspace` builds the examples",
        path.display()
    );
    path
}

/// Kills and reaps its child when dropped (a failing assertion included).
struct Reaped(Option<Child>);

impl Drop for Reaped {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// Splits a case line into words; `""` is an empty word.
fn words(line: &str) -> Vec<String> {
    line.split_whitespace()
        .map(|w| {
            if w == "\"\"" {
                String::new()
            } else {
                w.to_owned()
            }
        })
        .collect()
}

fn run_case(line: &str) -> Result<(), String> {
    let w = words(line);
    let (expected, rest) = w.split_first().ok_or("empty case")?;
    let expected: i32 = expected
        .parse()
        .map_err(|_| "the first word is the expected status")?;
    let (name, args) = rest.split_first().ok_or("no example named")?;
    let child = Command::new(example(name))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start: {e}"))?;
    let mut guard = Reaped(Some(child));
    let started = Instant::now();
    let status = loop {
        let c = guard.0.as_mut().ok_or("no child")?;
        if let Some(s) = c.try_wait().map_err(|e| e.to_string())? {
            break s;
        }
        if started.elapsed() > LIMIT {
            return Err(format!("still running after {LIMIT:?}"));
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stderr = String::new();
    if let Some(mut e) = guard.0.as_mut().and_then(|c| c.stderr.take()) {
        use std::io::Read as _;
        let _ = e.read_to_string(&mut stderr);
    }
    let code = status
        .code()
        .ok_or_else(|| format!("killed by a signal ({status})"))?;
    let lines = stderr.lines().count();
    match code {
        0 if expected == 0 && lines <= 1 => Ok(()),
        1 if expected == 1 && lines == 1 => Ok(()),
        _ => Err(format!(
            "exit status {code} (expected {expected}), {lines} lines on stderr:\n{stderr}"
        )),
    }
}

#[test]
fn every_flag_case_fails_cleanly() {
    let text = std::fs::read_to_string(root().join("tests/corpus/flags.txt")).expect("reads");
    let mut failures = Vec::new();
    let mut n = 0;
    for line in text.lines().map(str::trim) {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        n += 1;
        if let Err(e) = run_case(line) {
            failures.push(format!("{line}: {e}"));
        }
    }
    assert!(n >= 40, "the corpus has {n} cases");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Runs `f` on a thread with a small stack; `Err` if it panicked or overflowed.
fn small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .stack_size(SMALL_STACK)
        .spawn(f)
        .expect("spawns")
        .join()
        .expect("no panic")
}

fn files(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .expect("reads")
        .map(|e| e.expect("entry").path())
        .collect();
    v.sort();
    v
}

#[test]
fn the_readers_refuse_every_bad_file_with_one_line() {
    for (dir, fis) in [("tests/corpus/fll", false), ("tests/corpus/fis", true)] {
        for path in files(dir) {
            let text = std::fs::read_to_string(&path).expect("reads");
            let name = path.display().to_string();
            let result = small_stack(move || {
                let r = if fis {
                    frta::fuzzy::Engine::from_fis(&text)
                } else {
                    frta::fuzzy::Engine::from_fll(&text)
                };
                r.map(|_| ()).map_err(|e| e.to_string())
            });
            expect_outcome(&name, result);
        }
    }
    for path in files("tests/corpus/scenarios") {
        let name = path.display().to_string();
        let result = small_stack(move || {
            frta::sim::Scenario::from_path(&path)
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        expect_outcome(&name, result);
    }
}

/// Deep expression trees built in code are measured, displayed, refused and dropped without
/// recursion.
#[test]
fn deep_trees_built_in_code_are_safe() {
    small_stack(|| {
        use frta::fuzzy::{Expr, Rule};
        let mut e = Expr::is("x", "lo");
        for k in 0..200_000 {
            e = if k % 2 == 0 {
                Expr::And(vec![e, Expr::is("x", "hi")])
            } else {
                Expr::Or(vec![e, Expr::is("x", "hi")])
            };
        }
        assert_eq!(e.depth(), 200_001);
        let text = e.to_string();
        assert!(text.len() > 1_000_000);
        let engine = frta::fuzzy::presets::frta()
            .to_builder()
            .rule_block(frta::fuzzy::RuleBlock::new("deep").rule(Rule::when(e).then("c", "good")))
            .build();
        assert!(engine.is_err());
    });
}

/// A 10 MB bad token in a file is quoted cut, not echoed whole.
#[test]
fn a_huge_bad_token_is_quoted_short() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let token = "Z".repeat(10 * 1024 * 1024);
    let fll = format!("Engine: t\n{token}: 1\n");
    let e = frta::fuzzy::Engine::from_fll(&fll).expect_err("refused");
    assert!(
        e.to_string().chars().count() < 400,
        "{} chars",
        e.to_string().len()
    );
    let scenario = format!(r#"{{"world": {{"width": 1, "height": "{token}"}}}}"#);
    let path = dir.join("huge-token.json");
    std::fs::write(&path, scenario).expect("writes");
    let e = frta::sim::Scenario::from_path(&path).expect_err("refused");
    assert!(
        e.to_string().chars().count() < 400,
        "{} chars",
        e.to_string().len()
    );
    let e = frta::fuzzy::presets::frta()
        .no_fire_regions(usize::MAX)
        .expect_err("too large a grid");
    assert!(e.to_string().contains("exceeds the limit"), "{e}");
}

/// A `bom_ok` file reads; any other corpus file is refused with one short line.
fn expect_outcome(name: &str, result: Result<(), String>) {
    if name.contains("bom_ok") {
        assert!(result.is_ok(), "{name}: {result:?}");
    } else {
        let e = result.expect_err(name);
        assert_eq!(e.lines().count(), 1, "{name}: {e}");
        assert!(e.chars().count() < 400, "{name}: a long message: {e}");
    }
}
