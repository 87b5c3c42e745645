//! Evaluates a fuzzylite (FLL) or MATLAB (FIS) engine on rows of inputs read from standard
//! input, the way fuzzylite's command line does.
//!
//! ```text
//! cargo run --release -p frta-fuzzy --example fll_eval -- ENGINE.fll [--exact] [--fis] < INPUTS
//! ```
//!
//! INPUTS: whitespace-separated values, one column per input variable in file order; an
//! optional first line of input names (a FuzzyLite dataset header) is accepted. Output: a
//! header with the input and output names, then one row per input row with the inputs and the
//! outputs (at least 9 significant digits; `nan` where no rule fired and the default is nan).
//! `--exact` uses the exact centroid instead of the file's defuzzifier; `--fis` reads MATLAB
//! `.fis`. A bad file or row: one line on standard error naming the line, exit status 1.

use std::io::{BufRead, Write};
use std::process::ExitCode;

use frta_fuzzy::{Defuzzifier, Engine};

fn fail(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("fll_eval: {msg}");
    ExitCode::from(1)
}

fn fmt(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else {
        format!("{v:.9e}")
    }
}

fn main() -> ExitCode {
    let (mut path, mut exact, mut fis) = (None, false, false);
    for a in std::env::args().skip(1) {
        match a.as_str() {
            "--exact" => exact = true,
            "--fis" => fis = true,
            s if s.starts_with("--") => return fail(format!("unknown option '{s}'")),
            s => path = Some(s.to_owned()),
        }
    }
    let Some(path) = path else {
        return fail("usage: fll_eval ENGINE.fll [--exact] [--fis] < INPUTS");
    };
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => return fail(format!("{path}: {e}")),
    };
    let parsed = if fis {
        Engine::from_fis(&text)
    } else {
        Engine::from_fll(&text)
    };
    let mut engine = match parsed {
        Ok(e) => e,
        Err(e) => return fail(format!("{path}: {e}")),
    };
    if exact {
        engine = match engine.with_defuzzifier(Defuzzifier::Centroid) {
            Ok(e) => e,
            Err(e) => return fail(format!("{path}: {e}")),
        };
    }
    let def = engine.definition();
    let names: Vec<&str> = def.inputs.iter().map(|v| v.name.as_str()).collect();
    let outs: Vec<&str> = def.outputs.iter().map(|v| v.name.as_str()).collect();
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    let _ = writeln!(w, "{} {}", names.join(" "), outs.join(" "));
    let mut out = vec![0.0; outs.len()];
    for (k, line) in std::io::stdin().lock().lines().enumerate() {
        let n = k + 1;
        let Ok(line) = line else {
            return fail(format!("input line {n}: not valid text"));
        };
        let toks: Vec<&str> = line.split_whitespace().collect();
        if toks.is_empty() {
            continue;
        }
        if n == 1 && toks.iter().zip(&names).all(|(t, v)| t == v) && toks.len() >= names.len() {
            continue; // a dataset header naming the inputs
        }
        if toks.len() != names.len() {
            return fail(format!(
                "input line {n}: expected {} values, found {}",
                names.len(),
                toks.len()
            ));
        }
        let mut xs = Vec::with_capacity(toks.len());
        for t in &toks {
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => xs.push(v),
                _ => return fail(format!("input line {n}: '{t}' is not a finite number")),
            }
        }
        if let Err(e) = engine.eval(&xs, &mut out) {
            return fail(format!("input line {n}: {e}"));
        }
        let row: Vec<String> = xs.iter().chain(out.iter()).map(|v| fmt(*v)).collect();
        let _ = writeln!(w, "{}", row.join(" "));
    }
    let _ = w.flush();
    ExitCode::SUCCESS
}
