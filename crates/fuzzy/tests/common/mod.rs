//! The one random-engine strategy of this crate's tests, and comparison helpers.
#![allow(dead_code)]

use frta_fuzzy::{
    Aggregation, Defuzzifier, Engine, EngineBuilder, Expr, Implication, InputVariable, Membership,
    NoFirePolicy, OutputVariable, RangePolicy, Rule, RuleBlock, SNorm, SampleGrid, TNorm,
};
use proptest::prelude::*;

/// A valid variable or term name stem (letters, digits, '_' and '.'), never a keyword.
pub(crate) fn name() -> impl Strategy<Value = String> {
    "[A-Za-z_][A-Za-z0-9_.]{0,6}".prop_filter("not a keyword", |s| {
        !frta_fuzzy::RESERVED_WORDS.contains(&s.as_str())
    })
}

/// Every shape (those `.fis` lacks are turned into triangles or Gaussians for it).
pub(crate) fn membership() -> impl Strategy<Value = Membership> {
    (0.0f64..0.3, 0.0f64..0.3, 0.05f64..0.4, 0usize..19).prop_map(|(a, w1, w2, k)| {
        let (b, c) = (a + w1, a + w1 + w2);
        match k {
            0 => Membership::Triangle { a, b, c },
            1 => Membership::Trapezoid { a, b, c, d: c + w2 },
            2 => Membership::Gaussian { mean: b, sigma: w2 },
            3 => Membership::Bell {
                center: b,
                width: w2,
                slope: 1.0 + w1,
            },
            4 => Membership::Sigmoid {
                inflection: b,
                slope: -10.0 * w2,
            },
            5 => Membership::Rectangle { start: a, end: c },
            6 => Membership::Ramp { start: c, end: a },
            7 => Membership::SShape { start: a, end: c },
            8 => Membership::ZShape { start: a, end: c },
            9 => Membership::PiShape {
                bottom_left: a,
                top_left: b,
                top_right: c,
                bottom_right: c + w2,
            },
            10 => Membership::Cosine {
                center: b,
                width: w2,
            },
            11 => Membership::Spike {
                center: b,
                width: w2,
            },
            12 => Membership::SemiEllipse { start: c, end: a },
            13 => Membership::Concave {
                inflection: if w1 > 0.15 { a } else { c + w2 },
                end: c,
            },
            14 => Membership::SigmoidDifference {
                left: a,
                rising: 20.0 * w2,
                falling: 30.0 * w2,
                right: c,
            },
            15 => Membership::SigmoidProduct {
                left: a,
                rising: 20.0 * w2,
                falling: -30.0 * w2,
                right: c,
            },
            17 => Membership::Arc {
                start: if w1 > 0.15 { a } else { c },
                end: b,
            },
            18 => Membership::Binary {
                start: b,
                direction: if w1 > 0.15 {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                },
            },
            _ => Membership::GaussianProduct {
                mean_a: a,
                sigma_a: w2,
                mean_b: c,
                sigma_b: 0.5 * w2,
            },
        }
    })
}

/// Random engines: two inputs, one or two outputs, random operators and defuzzifiers. With
/// `fis`, only what `.fis` can express.
pub(crate) fn engine(fis: bool) -> impl Strategy<Value = EngineBuilder> {
    (
        proptest::collection::vec(name(), 5),
        proptest::collection::vec(membership(), 1..4),
        proptest::collection::vec(membership(), 1..4),
        proptest::collection::vec(membership(), 1..4),
        proptest::collection::vec(
            (
                0usize..4,
                0usize..4,
                0usize..4,
                any::<bool>(),
                any::<bool>(),
                0.0f64..=1.0,
            ),
            1..6,
        ),
        (0usize..8, any::<bool>(), any::<bool>(), 0usize..3),
    )
        .prop_map(move |(names, i1, i2, o1, rules, (d, flag, flag2, pol))| {
            // Distinct names: a random stem and the role's letter.
            let (na, nb, ny) = (
                format!("{}_a", names[0]),
                format!("{}_b", names[1]),
                format!("{}_y", names[2]),
            );
            let term =
                |v: &str, k: usize| format!("{}{k}", names[3 + usize::from(v == ny.as_str())]);
            let fixup = |m: Membership| match m {
                Membership::Rectangle { start, end } if fis => Membership::Triangle {
                    a: start,
                    b: start,
                    c: end,
                },
                Membership::Ramp { start, end } if fis => Membership::Triangle {
                    a: end,
                    b: end,
                    c: start,
                },
                Membership::Cosine { .. }
                | Membership::Spike { .. }
                | Membership::SemiEllipse { .. }
                | Membership::Concave { .. }
                | Membership::Arc { .. }
                | Membership::Binary { .. }
                    if fis =>
                {
                    Membership::Gaussian {
                        mean: m.parameters()[0],
                        sigma: 0.1,
                    }
                }
                other => other,
            };
            let policy = [RangePolicy::Error, RangePolicy::Clamp, RangePolicy::AsGiven][pol];
            let mut a = InputVariable::new(&na, 0.0, 1.0).range_policy(policy);
            for (k, m) in i1.iter().enumerate() {
                a = a.term(term(&na, k), fixup(m.clone()));
            }
            let mut b = InputVariable::new(&nb, 0.0, 1.0).range_policy(policy);
            for (k, m) in i2.iter().enumerate() {
                b = b.term(term(&nb, k), fixup(m.clone()));
            }
            let defuzz = if fis {
                [
                    Defuzzifier::Centroid,
                    Defuzzifier::SampledCentroid {
                        resolution: 101,
                        grid: SampleGrid::Inclusive,
                    },
                ][d % 2]
            } else {
                [
                    Defuzzifier::Centroid,
                    Defuzzifier::Bisector,
                    Defuzzifier::MeanOfMaximum,
                    Defuzzifier::SampledCentroid {
                        resolution: 150,
                        grid: SampleGrid::Midpoint,
                    },
                    Defuzzifier::SampledCentroid {
                        resolution: 101,
                        grid: SampleGrid::Inclusive,
                    },
                    Defuzzifier::SampledBisector {
                        resolution: 120,
                        grid: SampleGrid::Midpoint,
                    },
                    Defuzzifier::SampledMeanOfMaximum {
                        resolution: 90,
                        grid: SampleGrid::Inclusive,
                    },
                    Defuzzifier::SampledLargestOfMaximum {
                        resolution: 80,
                        grid: SampleGrid::Midpoint,
                    },
                ][d]
            };
            let no_fire = if flag2 {
                NoFirePolicy::Value(f64::NAN)
            } else if flag {
                NoFirePolicy::Value(0.25)
            } else {
                NoFirePolicy::Error
            };
            let mut y = OutputVariable::new(&ny, 0.0, 1.0)
                .defuzzifier(defuzz)
                .no_fire(no_fire);
            if !fis && flag {
                y = y.aggregation(Aggregation::BoundedSum);
            }
            for (k, m) in o1.iter().enumerate() {
                y = y.term(term(&ny, k), fixup(m.clone()));
            }
            let mut block = RuleBlock::new("r")
                .conjunction(if flag {
                    TNorm::AlgebraicProduct
                } else {
                    TNorm::Minimum
                })
                .disjunction(if flag2 {
                    SNorm::AlgebraicSum
                } else {
                    SNorm::Maximum
                })
                .implication(if flag {
                    Implication::AlgebraicProduct
                } else {
                    Implication::Minimum
                });
            for (ta, tb, to, neg, or, w) in rules {
                let pa = if neg {
                    Expr::is_not(&na, term(&na, ta % i1.len()))
                } else {
                    Expr::is(&na, term(&na, ta % i1.len()))
                };
                let pb = Expr::is(&nb, term(&nb, tb % i2.len()));
                let ante = if or { pa.or(pb) } else { pa.and(pb) };
                block = block.rule(
                    Rule::when(ante)
                        .then(&ny, term(&ny, to % o1.len()))
                        .weight(w),
                );
            }
            Engine::builder(format!("random {}", names[4]))
                .input(a)
                .input(b)
                .output(y)
                .rule_block(block)
        })
}

pub(crate) fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

pub(crate) fn agree(a: &Engine, b: &Engine, points: &[Vec<f64>]) -> Result<(), String> {
    let mut oa = vec![0.0; a.num_outputs()];
    let mut ob = vec![0.0; b.num_outputs()];
    for p in points {
        match (a.eval(p, &mut oa), b.eval(p, &mut ob)) {
            (Ok(()), Ok(())) => {
                if !oa.iter().zip(&ob).all(|(x, y)| same(*x, *y)) {
                    return Err(format!("at {p:?}: {oa:?} vs {ob:?}"));
                }
            }
            (ra, rb) => {
                if ra != rb {
                    return Err(format!("at {p:?}: {ra:?} vs {rb:?}"));
                }
            }
        }
    }
    Ok(())
}

/// pyfuzzylite's outputs for `fll` on `rows` (one output row per input row), or `None` with a
/// message on standard error when pyfuzzylite 8.0.6 is not importable (`.ci/run` installs it).
pub(crate) fn pyfuzzylite(fll: &str, rows: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    const SCRIPT: &str = r#"
import sys, fuzzylite as fl
if fl.__version__ != "8.0.6":
    sys.exit(3)
engine = fl.FllImporter().from_string(open(sys.argv[1]).read())
for line in sys.stdin:
    xs = [float(t) for t in line.split()]
    for v, x in zip(engine.input_variables, xs):
        v.value = x
    engine.process()
    print(" ".join(repr(float(o.value)) for o in engine.output_variables))
"#;
    let dir = std::env::temp_dir().join(format!("frta-pyfl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let (script, engine) = (dir.join("eval.py"), dir.join("engine.fll"));
    std::fs::write(&script, SCRIPT).ok()?;
    std::fs::write(&engine, fll).ok()?;
    let input: String = rows
        .iter()
        .map(|r| {
            let t: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
            t.join(" ") + "\n"
        })
        .collect();
    let child = std::process::Command::new("python3")
        .arg(&script)
        .arg(&engine)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn();
    let Ok(mut child) = child else {
        eprintln!("skipped: python3 is not available (pyfuzzylite 8.0.6 needed)");
        return None;
    };
    use std::io::Write as _;
    if let Some(mut stdin) = child.stdin.take() {
        let _ = stdin.write_all(input.as_bytes());
    }
    let out = child.wait_with_output().ok()?;
    if !out.status.success() {
        eprintln!(
            "skipped: pyfuzzylite 8.0.6 is not importable ({}); pip install pyfuzzylite==8.0.6",
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("exit status")
        );
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    Some(
        text.lines()
            .map(|l| {
                l.split_whitespace()
                    .map(|t| t.parse().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect(),
    )
}

/// Equal to 1e-6, relative above 1 (NaN equals NaN).
pub(crate) fn close(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a == b || (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1.0)
}
