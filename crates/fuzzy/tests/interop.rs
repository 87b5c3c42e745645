//! Reading and writing fuzzylite (FLL) and MATLAB (FIS) files.

use frta_fuzzy::{
    Aggregation, Defuzzifier, Engine, Expr, FuzzyError, Implication, InputVariable, Membership,
    NoFirePolicy, OutputVariable, RangePolicy, Rule, RuleBlock, SampleGrid, TNorm, presets,
};
use proptest::prelude::*;

mod common;

use common::{agree, engine};

const EVERY: &str = include_str!("data/every_construct.fll");

fn tri(a: f64, b: f64, c: f64) -> Membership {
    Membership::Triangle { a, b, c }
}

/// fuzzylite's sampled centroid, written out independently of the engine.
fn midpoint_centroid(lo: f64, hi: f64, n: usize, mu: impl Fn(f64) -> f64) -> f64 {
    let dx = (hi - lo) / n as f64;
    let (mut area, mut mom) = (0.0, 0.0);
    for i in 0..n {
        let x = lo + (i as f64 + 0.5) * dx;
        area += mu(x);
        mom += x * mu(x);
    }
    mom / area
}

#[test]
fn every_construct_reads_and_evaluates_as_computed_by_hand() {
    let e = Engine::from_fll(EVERY).expect("valid file");
    let d = e.definition();
    assert_eq!(
        (d.inputs.len(), d.outputs.len(), d.rule_blocks.len()),
        (2, 2, 2)
    );
    assert_eq!(d.inputs[0].range_policy, RangePolicy::Clamp);
    assert_eq!(d.inputs[1].range_policy, RangePolicy::AsGiven);
    assert_eq!(d.outputs[1].aggregation, Aggregation::BoundedSum);
    assert_eq!(d.outputs[1].no_fire, NoFirePolicy::Value(-1.0));
    assert_eq!(d.rule_blocks[1].conjunction, TNorm::AlgebraicProduct);
    assert_eq!(d.rule_blocks[1].implication, Implication::AlgebraicProduct);
    assert_eq!(d.rule_blocks[0].rules[2].weight, 0.5);

    // By hand at x = 0.3, y = 2: output a.
    let (x, y) = (0.3_f64, 2.0_f64);
    let low = tri(0.0, 0.0, 0.5).degree(x); // 0.4
    let mid = Membership::Trapezoid {
        a: 0.2,
        b: 0.4,
        c: 0.6,
        d: 0.8,
    }
    .degree(x); // 0.5
    let high = Membership::Ramp {
        start: 0.5,
        end: 1.0,
    }
    .degree(x); // 0
    let near = Membership::Gaussian {
        mean: 2.0,
        sigma: 1.5,
    }
    .degree(y); // 1
    let far = Membership::Sigmoid {
        inflection: 7.0,
        slope: 2.0,
    }
    .degree(y);
    let band = Membership::Rectangle {
        start: 3.0,
        end: 6.0,
    }
    .degree(y); // 0
    let bell = Membership::Bell {
        center: 5.0,
        width: 2.0,
        slope: 3.0,
    }
    .degree(y);
    let r1 = low.min(near);
    let r2 = high.max(far);
    let r4 = 0.8 * ((mid + band - mid * band) * (1.0 - bell));
    let small = |v: f64| tri(0.0, 0.25, 0.5).degree(v);
    let large = |v: f64| tri(0.5, 0.75, 1.0).degree(v);
    let want_a = midpoint_centroid(0.0, 1.0, 200, |v| {
        r1.min(small(v)).max(r2.min(large(v))).max(r4 * small(v))
    });
    let mut out = [0.0; 2];
    e.eval(&[x, y], &mut out).expect("in range");
    assert!(
        (out[0] - want_a).abs() < 1e-12,
        "a = {} by hand {want_a}",
        out[0]
    );
    // Output b: bounded sum of hi (r2) and lo (0.5 (1 - mid)), mean of maximum on 500 midpoints.
    let r3 = 0.5 * (1.0 - mid);
    let lo_t = Membership::Trapezoid {
        a: 0.0,
        b: 0.0,
        c: 20.0,
        d: 40.0,
    };
    let hi_t = Membership::Trapezoid {
        a: 60.0,
        b: 80.0,
        c: 100.0,
        d: 100.0,
    };
    let dx = 100.0 / 500.0;
    let ys: Vec<(f64, f64)> = (0..500)
        .map(|i| {
            let v = (f64::from(i) + 0.5) * dx;
            (
                v,
                (r3.min(lo_t.degree(v)) + r2.min(hi_t.degree(v))).min(1.0),
            )
        })
        .collect();
    let ymax = ys.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let maxima: Vec<f64> = ys.iter().filter(|p| p.1 == ymax).map(|p| p.0).collect();
    let want_b = maxima.iter().sum::<f64>() / maxima.len() as f64;
    assert!(
        (out[1] - want_b).abs() < 1e-12,
        "b = {} by hand {want_b}",
        out[1]
    );
    // lock-range: true clamps x; lock-range: false evaluates y as given.
    e.eval(&[1.7, 2.0], &mut out).expect("clamped");
    let mut at_one = [0.0; 2];
    e.eval(&[1.0, 2.0], &mut at_one).expect("in range");
    assert_eq!(out, at_one);
}

#[test]
fn lock_range_false_evaluates_as_given() {
    let fll = "Engine: e\nInputVariable: x\n  range: 0 1\n  lock-range: false\n  term: s Triangle 0 0 0.25\n  term: t Triangle 0 1 1\nOutputVariable: y\n  range: 0 1\n  defuzzifier: Centroid 100\n  default: nan\n  term: o Triangle 0 0.5 1\nRuleBlock: r\n  rule: if x is s then y is o\n";
    let e = Engine::from_fll(fll).expect("valid");
    assert!(
        e.eval_one(&[-0.01]).expect("as given").is_nan(),
        "the shoulder is 0 left of its first vertex"
    );
    let locked =
        Engine::from_fll(&fll.replace("lock-range: false", "lock-range: true")).expect("valid");
    assert!((locked.eval_one(&[-0.01]).expect("clamped") - 0.5).abs() < 1e-9);
}

#[test]
fn bad_files_are_refused_with_line_and_reason() {
    let bad = EVERY.replace("term: high Ramp 0.5 1.0", "term: high Triangle 0.9 0.2 1.0");
    let want = EVERY
        .lines()
        .position(|l| l.contains("term: high Ramp"))
        .expect("present")
        + 1;
    match Engine::from_fll(&bad) {
        Err(e @ FuzzyError::Parse { line, .. }) if line == want => {
            assert!(
                e.to_string().contains(&format!("line {want}"))
                    && e.to_string().contains(
                        "term 'high' of variable 'x' is a Triangle with vertices out of order"
                    ),
                "{e}"
            );
        }
        other => panic!("{other:?}"),
    }
    let cases = [
        (
            EVERY.replace("activation: General", "activation: Loudest"),
            "Loudest",
        ),
        (
            EVERY.replace("aggregation: Maximum", "aggregation: Frobnicate"),
            "Frobnicate",
        ),
        (
            EVERY.replace("Gaussian 2 1.5 1.0", "Gaussian 2 1.5 0.5"),
            "height",
        ),
    ];
    for (text, what) in cases {
        match Engine::from_fll(&text) {
            Err(e @ FuzzyError::Unsupported { .. }) => {
                assert!(e.to_string().contains(what), "{what}: {e}")
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    for (text, what) in [
        (EVERY.replace("range: 0 10", "range: 10 0"), "range"),
        (
            EVERY.replace("then a is small with 0.8", "then a is tiny"),
            "tiny",
        ),
        (
            EVERY.replace("rule: if x is low and y", "rule: if x is low und y"),
            "und",
        ),
        ("hello".to_owned(), "key: value"),
        (
            EVERY.replace(
                "term: lo Trapezoid 0 0 20 40",
                "term: lo Trapezoid 0 0 twenty 40",
            ),
            "finite numbers",
        ),
        (
            EVERY.replace(
                "defuzzifier: Centroid 200",
                "defuzzifier: WeightedAverage Tsukamoto",
            ),
            "monotonic",
        ),
        (
            EVERY.replace(
                "term: small Triangle 0 0.25 0.5",
                "term: small Constant 0.3",
            ),
            "weighted defuzzifier",
        ),
    ] {
        match Engine::from_fll(&text) {
            Err(e @ FuzzyError::Parse { .. }) => {
                assert!(e.to_string().contains(what), "{what}: {e}")
            }
            other => panic!("{what}: {other:?}"),
        }
    }
}

#[test]
fn presets_round_trip_through_fll_and_fis() {
    let grid: Vec<Vec<f64>> = (0..=20)
        .flat_map(|i| (0..=20).map(move |j| vec![f64::from(i) / 20.0, f64::from(j) / 20.0]))
        .collect();
    for e in [presets::frta(), presets::frta_table_d(), presets::fia()] {
        let fll = Engine::from_fll(&e.to_fll().expect("writes")).expect("reads back");
        agree(&e, &fll, &grid).unwrap_or_else(|m| panic!("{} via FLL: {m}", e.name()));
        let fis = Engine::from_fis(&e.to_fis().expect("writes")).expect("reads back");
        agree(&e, &fis, &grid).unwrap_or_else(|m| panic!("{} via FIS: {m}", e.name()));
    }
}

#[test]
fn hand_written_fis_matches_matlab_conventions() {
    let fis = "[System]\nName='t'\nType='mamdani'\nNumInputs=2\nNumOutputs=1\nNumRules=2\nAndMethod='prod'\nOrMethod='probor'\nImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n[Input1]\nName='a'\nRange=[0 1]\nNumMFs=2\nMF1='lo':'trimf',[0 0 1]\nMF2='hi':'gaussmf',[0.3 1]\n\n[Input2]\nName='b'\nRange=[0 1]\nNumMFs=1\nMF1='mid':'gbellmf',[0.25 2 0.5]\n\n[Output1]\nName='c'\nRange=[0 10]\nNumMFs=2\nMF1='x':'trapmf',[0 1 3 5]\nMF2='y':'sigmf',[4 7]\n\n[Rules]\n1 -1, 1 (1) : 1\n2 0, 2 (0.5) : 2\n";
    let e = Engine::from_fis(fis).expect("valid");
    let (a, b) = (0.25_f64, 0.4_f64);
    let lo = 1.0 - a;
    let hi = (-(a - 1.0).powi(2) / (2.0 * 0.09)).exp();
    let mid = 1.0 / (1.0 + ((b - 0.5) / 0.25).abs().powf(4.0));
    let r1 = lo * (1.0 - mid);
    let r2 = 0.5 * hi;
    let x = |v: f64| {
        Membership::Trapezoid {
            a: 0.0,
            b: 1.0,
            c: 3.0,
            d: 5.0,
        }
        .degree(v)
    };
    let y = |v: f64| 1.0 / (1.0 + (-4.0 * (v - 7.0)).exp());
    // MATLAB: 101 points from 0 to 10 inclusive.
    let (mut area, mut mom) = (0.0, 0.0);
    for k in 0..=100 {
        let v = f64::from(k) / 10.0;
        let m = r1.min(x(v)).max(r2.min(y(v)));
        area += m;
        mom += v * m;
    }
    let got = e.eval_one(&[a, b]).expect("in range");
    assert!((got - mom / area).abs() < 1e-12, "{got} vs {}", mom / area);
    // Out of range is clamped; no rule firing gives the middle of the range.
    assert_eq!(
        e.eval_one(&[3.0, b]).expect("clamped"),
        e.eval_one(&[1.0, b]).expect("in range")
    );
    assert!(matches!(
        Engine::from_fis(&fis.replace("'trimf'", "'dsigmoidmf'")),
        Err(FuzzyError::Unsupported { .. })
    ));
    assert!(matches!(
        Engine::from_fis(&fis.replace("1 -1, 1 (1) : 1", "1 -1, 3 (1) : 1")),
        Err(FuzzyError::Parse { .. })
    ));
    let rect = Engine::builder("r")
        .input(InputVariable::new("x", 0.0, 1.0).term(
            "r",
            Membership::Rectangle {
                start: 0.0,
                end: 0.5,
            },
        ))
        .output(OutputVariable::new("y", 0.0, 1.0).term("t", tri(0.0, 0.5, 1.0)))
        .rule_block(RuleBlock::new("b").rule(Rule::when(Expr::is("x", "r")).then("y", "t")))
        .build()
        .expect("valid");
    assert!(
        matches!(rect.to_fis(), Err(FuzzyError::Unsupported { .. })),
        "MATLAB has no rectangle"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn fll_round_trip_evaluates_identically(def in engine(false), pts in proptest::collection::vec((-0.2f64..1.2, -0.2f64..1.2), 20)) {
        let e = def.build().expect("valid");
        let back = Engine::from_fll(&e.to_fll().expect("writes")).expect("reads back");
        let points: Vec<Vec<f64>> = pts.into_iter().map(|(x, y)| vec![x, y]).collect();
        prop_assert!(agree(&e, &back, &points).is_ok(), "{:?}", agree(&e, &back, &points));
    }

    #[test]
    fn fis_round_trip_evaluates_identically(def in engine(true), pts in proptest::collection::vec((-0.2f64..1.2, -0.2f64..1.2), 20)) {
        let e = def.build().expect("valid");
        let back = Engine::from_fis(&e.to_fis().expect("representable")).expect("reads back");
        let points: Vec<Vec<f64>> = pts.into_iter().map(|(x, y)| vec![x, y]).collect();
        prop_assert!(agree(&e, &back, &points).is_ok(), "{:?}", agree(&e, &back, &points));
    }

    #[test]
    fn readers_never_panic_on_random_text(s in "\\PC{0,400}", bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        small_stack(move || {
            let _ = Engine::from_fll(&s);
            let _ = Engine::from_fis(&s);
            let t = String::from_utf8_lossy(&bytes);
            let _ = Engine::from_fll(&t);
            let _ = Engine::from_fis(&t);
        });
    }

    #[test]
    fn readers_never_panic_on_mutated_files(cuts in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..8)) {
        small_stack(move || {
            for base in [EVERY.to_owned(), presets::frta().to_fis().expect("writes")] {
                let mut chars: Vec<char> = base.chars().collect();
                for (at, byte, op) in &cuts {
                    if chars.is_empty() {
                        break;
                    }
                    let k = at.index(chars.len());
                    match op {
                        0 => chars[k] = char::from(*byte),
                        1 => {
                            chars.remove(k);
                        }
                        _ => chars.insert(k, char::from(*byte)),
                    }
                }
                let text: String = chars.into_iter().collect();
                let _ = Engine::from_fll(&text);
                let _ = Engine::from_fis(&text);
            }
        });
    }

    /// Rules nested at random depths (parentheses, alternating and / or, unbalanced ones)
    /// are parsed or refused, never overflow a small stack.
    #[test]
    fn readers_never_panic_on_random_nesting(depth in 0usize..5000, ops in proptest::collection::vec(any::<bool>(), 1..64), extra in 0usize..3) {
        small_stack(move || {
            let mut e = "x is lo".to_owned();
            for k in 0..depth.min(400) {
                let op = if ops[k % ops.len()] { " and " } else { " or " };
                e = format!("({e}{op}x is hi)");
            }
            let parens = format!("{}{e}{}", "(".repeat(depth), ")".repeat(depth + extra));
            for rule in [e, parens] {
                let fll = format!(
                    "Engine: t\nInputVariable: x\n  range: 0 1\n  term: lo Triangle 0 0 1\n  term: hi Triangle 0 1 1\nOutputVariable: y\n  range: 0 1\n  term: a Triangle 0 0 1\nRuleBlock: r\n  rule: if {rule} then y is a\n"
                );
                let _ = Engine::from_fll(&fll);
                let _ = frta_fuzzy::Rule::parse(&format!("if {rule} then y is a"));
            }
        });
    }
}

/// Runs `f` on a thread with a 256 KiB stack, far below a main thread's, so that unbounded
/// recursion overflows here rather than passing unnoticed; a panic fails the test.
fn small_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(f)
        .expect("spawns")
        .join()
        .expect("no panic, no overflow");
}

/// Each fuzzylite defuzzifier read from a file, against its fuzzylite 7 definition written out
/// here on the same aggregated set.
#[test]
fn fll_defuzzifiers_follow_fuzzylite() {
    let base = "Engine: d\nInputVariable: x\n  range: 0 1\n  term: s Triangle 0 0 1\n  term: t Triangle 0 1 1\nOutputVariable: y\n  range: 0 10\n  defuzzifier: DEFUZZ\n  default: nan\n  term: a Trapezoid 0 2 4 6\n  term: b Triangle 4 8 10\nRuleBlock: r\n  rule: if x is s then y is a\n  rule: if x is t then y is b\n";
    let x = 0.3;
    let (ws, wt) = (0.7_f64, 0.3_f64);
    let a = Membership::Trapezoid {
        a: 0.0,
        b: 2.0,
        c: 4.0,
        d: 6.0,
    };
    let b = tri(4.0, 8.0, 10.0);
    let mu = |v: f64| ws.min(a.degree(v)).max(wt.min(b.degree(v)));
    let n = 300;
    let xs: Vec<f64> = (0..n)
        .map(|i| (f64::from(i) + 0.5) * 10.0 / f64::from(n))
        .collect();
    let ys: Vec<f64> = xs.iter().map(|v| mu(*v)).collect();
    let ymax = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let at_max: Vec<f64> = xs
        .iter()
        .zip(&ys)
        .filter(|p| *p.1 == ymax)
        .map(|p| *p.0)
        .collect();
    let total: f64 = ys.iter().sum();
    let mut cum = 0.0;
    let dist: Vec<f64> = ys
        .iter()
        .map(|y| {
            cum += y;
            (cum / total - 0.5).abs()
        })
        .collect();
    let dmin = dist.iter().copied().fold(f64::INFINITY, f64::min);
    let bis: Vec<f64> = xs
        .iter()
        .zip(&dist)
        .filter(|p| *p.1 == dmin)
        .map(|p| *p.0)
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    for (name, want) in [
        ("Bisector", mean(&bis)),
        ("SmallestOfMaximum", at_max[0]),
        ("LargestOfMaximum", at_max[at_max.len() - 1]),
        ("MeanOfMaximum", mean(&at_max)),
        (
            "Centroid",
            xs.iter().zip(&ys).map(|(a, b)| a * b).sum::<f64>() / total,
        ),
    ] {
        let e = Engine::from_fll(&base.replace("DEFUZZ", &format!("{name} {n}"))).expect("valid");
        let got = e.eval_one(&[x]).expect("fires");
        assert!((got - want).abs() < 1e-12, "{name}: {got} vs {want}");
    }
    // Without a resolution, fuzzylite's default.
    let e = Engine::from_fll(&base.replace("DEFUZZ", "Centroid")).expect("valid");
    assert_eq!(
        e.definition().outputs[0].defuzzifier,
        Defuzzifier::SampledCentroid {
            resolution: frta_fuzzy::fll::FLL_DEFAULT_RESOLUTION,
            grid: SampleGrid::Midpoint
        }
    );
}

/// MATLAB's sampled defuzzifiers read from a `.fis`, against their definitions on its
/// 101-point inclusive grid.
#[test]
fn fis_defuzzifiers_follow_matlab() {
    let base = "[System]\nName='d'\nType='mamdani'\nNumInputs=1\nNumOutputs=1\nAndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\nDefuzzMethod='METHOD'\n\n[Input1]\nName='x'\nRange=[0 1]\nNumMFs=2\nMF1='s':'trimf',[0 0 1]\nMF2='t':'trimf',[0 1 1]\n\n[Output1]\nName='y'\nRange=[-4 6]\nNumMFs=2\nMF1='a':'trapmf',[-4 -3 -1 1]\nMF2='b':'trapmf',[2 3 4 6]\n\n[Rules]\n1, 1 (1) : 1\n2, 2 (1) : 1\n";
    let (ws, wt) = (0.5_f64, 0.5_f64); // x = 0.5: two equal plateaus
    let a = Membership::Trapezoid {
        a: -4.0,
        b: -3.0,
        c: -1.0,
        d: 1.0,
    };
    let b = Membership::Trapezoid {
        a: 2.0,
        b: 3.0,
        c: 4.0,
        d: 6.0,
    };
    let xs: Vec<f64> = (0..101)
        .map(|k| {
            if k == 100 {
                6.0
            } else {
                -4.0 + 10.0 * f64::from(k) / 100.0
            }
        })
        .collect();
    let ys: Vec<f64> = xs
        .iter()
        .map(|v| ws.min(a.degree(*v)).max(wt.min(b.degree(*v))))
        .collect();
    let ymax = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let maxima: Vec<f64> = xs
        .iter()
        .zip(&ys)
        .filter(|p| *p.1 == ymax)
        .map(|p| *p.0)
        .collect();
    let total: f64 = ys.iter().sum();
    let mut cum = 0.0;
    let bisector = xs
        .iter()
        .zip(&ys)
        .find(|p| {
            cum += p.1;
            cum >= total / 2.0
        })
        .map(|p| *p.0)
        .expect("reached");
    let by_abs = |pick_large: bool| {
        maxima.iter().copied().fold(maxima[0], |acc, v| {
            if (pick_large && v.abs() > acc.abs()) || (!pick_large && v.abs() < acc.abs()) {
                v
            } else {
                acc
            }
        })
    };
    for (method, want) in [
        ("bisector", bisector),
        ("mom", maxima.iter().sum::<f64>() / maxima.len() as f64),
        ("som", by_abs(false)),
        ("lom", by_abs(true)),
    ] {
        let e = Engine::from_fis(&base.replace("METHOD", method)).expect("valid");
        let got = e.eval_one(&[0.5]).expect("fires");
        assert!((got - want).abs() < 1e-12, "{method}: {got} vs {want}");
        let back = Engine::from_fis(&e.to_fis().expect("representable")).expect("reads back");
        assert_eq!(
            back.eval_one(&[0.5]).expect("fires").to_bits(),
            got.to_bits()
        );
    }
}
