//! Evaluates a fuzzylite (FLL) or MATLAB (FIS) engine on rows of inputs read from standard
//! input, the way fuzzylite's command line does.
//!
//! ```text
//! cargo run --release -p frta-fuzzy --example fll_eval -- ENGINE.fll [--exact] [--fis]
//!     [--export-fll FILE] < INPUTS
//! ```
//!
//! INPUTS: whitespace-separated values, one column per input variable in file order; an
//! optional first line of input names (a FuzzyLite dataset header) is accepted. Output: a
//! header with the input and output names, then one row per input row with the inputs and the
//! outputs (at least 9 significant digits; `nan` where no rule fired and the default is nan).
//! `--exact` uses the exact centroid instead of the file's defuzzifier; `--fis` reads MATLAB
//! `.fis`; `--export-fll FILE` also writes the engine as fuzzylite 7 reads it
//! (`Engine::to_fll_portable`). A bad file or row: one line on standard error naming the line,
//! exit status 1.

use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use frta_fuzzy::{Defuzzifier, Engine};

/// Evaluate a fuzzylite (FLL) or MATLAB (FIS) engine on rows of inputs from standard input.
#[derive(Parser, Debug)]
#[command(name = "fll_eval", version)]
struct Args {
    /// The engine file.
    engine: PathBuf,
    /// Use the exact centroid instead of the file's defuzzifier.
    #[arg(long)]
    exact: bool,
    /// Read a MATLAB .fis file instead of FLL.
    #[arg(long)]
    fis: bool,
    /// Also write the engine as fuzzylite 7 reads it to FILE.
    #[arg(long, value_name = "FILE")]
    export_fll: Option<PathBuf>,
}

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
    let args = match Args::try_parse() {
        Ok(a) => a,
        Err(e)
            if e.kind() == clap::error::ErrorKind::DisplayHelp
                || e.kind() == clap::error::ErrorKind::DisplayVersion =>
        {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let text = e.to_string();
            return fail(format!(
                "{} (see --help)",
                text.lines().next().unwrap_or("bad arguments")
            ));
        }
    };
    let (path, exact, fis) = (args.engine.display().to_string(), args.exact, args.fis);
    let text = match std::fs::read_to_string(&args.engine) {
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
    if let Some(out) = &args.export_fll {
        let written = engine
            .to_fll_portable()
            .map_err(|e| e.to_string())
            .and_then(|fll| std::fs::write(out, fll).map_err(|e| e.to_string()));
        if let Err(e) = written {
            return fail(format!("cannot write {}: {e}", out.display()));
        }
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
