//! fuzzylite's own example suite (the 61 engines pyfuzzylite 8.0.6 ships in
//! `fuzzylite/examples`): every engine `frta-fuzzy` reads must give pyfuzzylite's outputs on
//! seeded points over each input's range (to 1e-6, relative above 1), and every engine it
//! does not read must be refused with a one-line `Unsupported` or parse error. The counts are
//! printed (`cargo test --test fuzzylite_examples -- --nocapture`). Skipped, with a message,
//! when pyfuzzylite 8.0.6 is not importable (`.ci/run` installs it with pip).

mod common;

use std::path::{Path, PathBuf};

use frta_fuzzy::{Engine, FuzzyError};

/// Points per engine, besides each input's ends.
const POINTS: usize = 24;

/// Evaluates many engines in one pyfuzzylite process: a JSON line per engine in, a JSON
/// line of output rows out.
const SCRIPT: &str = r#"
import sys, json, math, fuzzylite as fl
if fl.__version__ != "8.0.6":
    sys.exit(3)
for line in sys.stdin:
    job = json.loads(line)
    engine = fl.FllImporter().from_string(open(job["file"]).read())
    out = []
    for xs in job["rows"]:
        for v, x in zip(engine.input_variables, xs):
            v.value = x
        engine.process()
        # JSON has no infinities: they travel as strings.
        out.append([None if math.isnan(float(o.value)) else (float(o.value) if math.isfinite(float(o.value)) else str(float(o.value))) for o in engine.output_variables])
    print(json.dumps(out), flush=True)
"#;

/// pyfuzzylite's `examples` folder, or `None` (with the reason printed) when it is absent.
fn examples_dir() -> Option<PathBuf> {
    let out = std::process::Command::new("python3")
        .args([
            "-c",
            "import fuzzylite, os; assert fuzzylite.__version__ == '8.0.6'; \
             print(os.path.join(os.path.dirname(fuzzylite.__file__), 'examples'))",
        ])
        .output();
    match out {
        Ok(o) if o.status.success() => {
            Some(PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()))
        }
        _ => {
            eprintln!(
                "skipped: pyfuzzylite 8.0.6 is not importable; pip install pyfuzzylite==8.0.6"
            );
            None
        }
    }
}

/// Every `.fll` file below `dir`, sorted.
fn fll_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "fll") {
                found.push(p);
            }
        }
    }
    found.sort();
    found
}

/// Seeded points over each input's range, its ends included.
fn points(e: &Engine, seed: u64) -> Vec<Vec<f64>> {
    let ranges: Vec<(f64, f64)> = e
        .definition()
        .inputs
        .iter()
        .map(|v| (v.min, v.max))
        .collect();
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut rows = vec![
        ranges.iter().map(|r| r.0).collect(),
        ranges.iter().map(|r| r.1).collect(),
    ];
    for _ in 0..POINTS {
        rows.push(ranges.iter().map(|r| r.0 + next() * (r.1 - r.0)).collect());
    }
    rows
}

/// pyfuzzylite's outputs for each job (file, rows), from one process; `None` if it fails.
fn pyfuzzylite(jobs: &[(PathBuf, Vec<Vec<f64>>)]) -> Option<Vec<Vec<Vec<f64>>>> {
    use std::io::Write as _;
    let mut child = std::process::Command::new("python3")
        .args(["-c", SCRIPT])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .ok()?;
    let input: String = jobs
        .iter()
        .map(|(f, rows)| serde_json::json!({ "file": f, "rows": rows }).to_string() + "\n")
        .collect();
    let mut stdin = child.stdin.take()?;
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let out = child.wait_with_output().ok()?;
    writer.join().ok()?.ok()?;
    if !out.status.success() {
        return None;
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let v: Vec<Vec<serde_json::Value>> = serde_json::from_str(l).ok()?;
            let num = |x: serde_json::Value| match x {
                serde_json::Value::Number(n) => n.as_f64().unwrap_or(f64::NAN),
                serde_json::Value::String(s) if s == "inf" => f64::INFINITY,
                serde_json::Value::String(s) if s == "-inf" => f64::NEG_INFINITY,
                _ => f64::NAN,
            };
            Some(
                v.into_iter()
                    .map(|r| r.into_iter().map(num).collect())
                    .collect(),
            )
        })
        .collect()
}

#[test]
fn every_engine_read_matches_pyfuzzylite_and_the_rest_are_refused_in_one_line() {
    let Some(dir) = examples_dir() else {
        return;
    };
    let files = fll_files(&dir);
    assert!(!files.is_empty(), "no .fll file in {}", dir.display());
    let mut jobs = Vec::new();
    let mut engines = Vec::new();
    let mut refused = Vec::new();
    for (k, f) in files.iter().enumerate() {
        let text = std::fs::read_to_string(f).expect("readable example");
        match Engine::from_fll(&text) {
            Ok(e) => {
                jobs.push((f.clone(), points(&e, k as u64)));
                engines.push(e);
            }
            Err(err) => {
                let msg = err.to_string();
                assert!(
                    !msg.contains('\n'),
                    "{}: a multi-line error: {msg}",
                    f.display()
                );
                assert!(
                    matches!(
                        err,
                        FuzzyError::Unsupported { .. } | FuzzyError::Parse { .. }
                    ),
                    "{}: refused with {err:?}",
                    f.display()
                );
                refused.push(format!(
                    "{}: {msg}",
                    f.strip_prefix(&dir).unwrap_or(f).display()
                ));
            }
        }
    }
    let Some(theirs) = pyfuzzylite(&jobs) else {
        eprintln!("skipped: pyfuzzylite could not evaluate the examples");
        return;
    };
    assert_eq!(theirs.len(), jobs.len(), "one answer per engine");
    let mut worst = 0.0_f64;
    for ((e, (f, rows)), expected) in engines.iter().zip(&jobs).zip(&theirs) {
        let mut out = vec![0.0; e.num_outputs()];
        for (x, want) in rows.iter().zip(expected) {
            e.eval(x, &mut out).expect("evaluates in range");
            for (mine, theirs) in out.iter().zip(want) {
                assert!(
                    common::close(*mine, *theirs),
                    "{} at {x:?}: frta-fuzzy {mine}, pyfuzzylite {theirs}",
                    f.display()
                );
                if mine.is_finite() {
                    worst = worst.max((mine - theirs).abs());
                }
            }
        }
    }
    eprintln!(
        "fuzzylite examples: {} of {} read and match pyfuzzylite 8.0.6 (worst difference \
         {worst:.1e}); {} refused:",
        engines.len(),
        files.len(),
        refused.len()
    );
    for r in &refused {
        eprintln!("  {r}");
    }
    fll_round_trips(&engines, &jobs);
    fis_round_trips(&engines, &jobs);
    activations(&dir);
}

/// fuzzylite's activation methods, each put into a Mamdani, a Takagi-Sugeno and a hybrid
/// example: the same outputs as pyfuzzylite.
fn activations(dir: &Path) {
    let methods = [
        "First 2 0.1",
        "Last 2 0.1",
        "Highest 2",
        "Lowest 2",
        "Proportional",
        "Threshold >= 0.2",
        "Threshold < 0.5",
    ];
    let bases = [
        "mamdani/matlab/tipper.fll",
        "takagi_sugeno/octave/linear_tip_calculator.fll",
        "hybrid/tipper.fll",
    ];
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzzylite-activations");
    std::fs::create_dir_all(&tmp).expect("temporary folder");
    let (mut jobs, mut engines) = (Vec::new(), Vec::new());
    for (b, base) in bases.iter().enumerate() {
        let text = std::fs::read_to_string(dir.join(base)).expect("example present");
        for (m, method) in methods.iter().enumerate() {
            let changed = text.replace("activation: General", &format!("activation: {method}"));
            assert_ne!(changed, text, "{base} has an activation line");
            let file = tmp.join(format!("{b}-{m}.fll"));
            std::fs::write(&file, &changed).expect("written");
            let e = Engine::from_fll(&changed)
                .unwrap_or_else(|err| panic!("{base} with {method}: {err}"));
            jobs.push((file, points(&e, (b * 10 + m) as u64)));
            engines.push(e);
        }
    }
    // And one engine of every kind at once (tests/data/every_kind.fll).
    let every = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/every_kind.fll");
    let e = Engine::from_fll(&std::fs::read_to_string(&every).expect("present")).expect("valid");
    jobs.push((every, points(&e, 99)));
    engines.push(e);
    let Some(theirs) = pyfuzzylite(&jobs) else {
        eprintln!("skipped: pyfuzzylite could not evaluate the activation variants");
        return;
    };
    for ((e, (f, rows)), expected) in engines.iter().zip(&jobs).zip(&theirs) {
        let mut out = vec![0.0; e.num_outputs()];
        let mut session = e.session();
        for (x, want) in rows.iter().zip(expected) {
            session.eval(x, &mut out).expect("evaluates");
            for (mine, theirs) in out.iter().zip(want) {
                assert!(
                    common::close(*mine, *theirs),
                    "{} at {x:?}: frta-fuzzy {mine}, pyfuzzylite {theirs}",
                    f.display()
                );
            }
        }
    }
    eprintln!(
        "activation methods: {} variants ({} methods x {} engines) and every_kind.fll match pyfuzzylite",
        engines.len() - 1,
        methods.len(),
        bases.len()
    );
}

/// Every engine written as FLL reads back with the same outputs.
fn fll_round_trips(engines: &[Engine], jobs: &[(PathBuf, Vec<Vec<f64>>)]) {
    for (e, (f, rows)) in engines.iter().zip(jobs) {
        let text = e
            .to_fll()
            .unwrap_or_else(|err| panic!("{}: to_fll failed: {err}", f.display()));
        let back = Engine::from_fll(&text).unwrap_or_else(|err| {
            panic!("{}: its FLL does not read back: {err}\n{text}", f.display())
        });
        let (mut s1, mut s2) = (e.session(), back.session());
        let (mut a, mut b) = (vec![0.0; e.num_outputs()], vec![0.0; e.num_outputs()]);
        for x in rows {
            s1.eval(x, &mut a).expect("evaluates");
            s2.eval(x, &mut b).expect("evaluates");
            assert!(
                a.iter()
                    .zip(&b)
                    .all(|(p, q)| p == q || (p.is_nan() && q.is_nan())),
                "{} at {x:?}: {a:?} before FLL, {b:?} after",
                f.display()
            );
        }
    }
    eprintln!(
        "FLL: all {} written and read back with identical outputs",
        engines.len()
    );
}

/// Every engine that `.fis` can express is written, read back and gives the same outputs;
/// every other is refused with a one-line `Unsupported` reason.
fn fis_round_trips(engines: &[Engine], jobs: &[(PathBuf, Vec<Vec<f64>>)]) {
    let (mut written, mut worst) = (0, 0.0_f64);
    let mut reasons: Vec<String> = Vec::new();
    for (e, (f, rows)) in engines.iter().zip(jobs) {
        let text = match e.to_fis() {
            Ok(t) => t,
            Err(err @ FuzzyError::Unsupported { .. }) => {
                let msg = err.to_string();
                assert!(!msg.contains('\n'), "{}: {msg}", f.display());
                reasons.push(format!(
                    "{}: {msg}",
                    f.file_name().unwrap_or_default().display()
                ));
                continue;
            }
            Err(other) => panic!("{}: to_fis failed with {other:?}", f.display()),
        };
        let back = Engine::from_fis(&text).unwrap_or_else(|err| {
            panic!("{}: its FIS does not read back: {err}\n{text}", f.display())
        });
        let (mut a, mut b) = (vec![0.0; e.num_outputs()], vec![0.0; e.num_outputs()]);
        for x in rows {
            e.eval(x, &mut a).expect("evaluates");
            back.eval(x, &mut b).expect("evaluates");
            for (p, q) in a.iter().zip(&b) {
                assert!(
                    common::close(*p, *q),
                    "{} at {x:?}: {p} before FIS, {q} after",
                    f.display()
                );
                if p.is_finite() {
                    worst = worst.max((p - q).abs());
                }
            }
        }
        written += 1;
    }
    eprintln!(
        "FIS: {written} of {} written and read back with the same outputs (worst difference {worst:.1e}); {} refused:",
        engines.len(),
        reasons.len()
    );
    for r in &reasons {
        eprintln!("  {r}");
    }
}
