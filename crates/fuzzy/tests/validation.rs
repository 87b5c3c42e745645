//! The builder refuses bad definitions with typed errors; eval applies its policies.

use frta_fuzzy::{
    Defuzzifier, Engine, EngineBuilder, Expr, FuzzyError, InputVariable, Membership, NoFirePolicy,
    OutputVariable, RangePolicy, Rule, RuleBlock, SampleGrid,
};

fn tri(a: f64, b: f64, c: f64) -> Membership {
    Membership::Triangle { a, b, c }
}

fn base() -> EngineBuilder {
    Engine::builder("t")
        .input(
            InputVariable::new("x", 0.0, 1.0)
                .term("lo", tri(0.0, 0.0, 0.6))
                .term("hi", tri(0.4, 1.0, 1.0)),
        )
        .output(
            OutputVariable::new("y", 0.0, 1.0)
                .term("a", tri(0.0, 0.25, 0.5))
                .term("b", tri(0.5, 0.75, 1.0)),
        )
        .rule_block(
            RuleBlock::new("r")
                .rule(Rule::when(Expr::is("x", "lo")).then("y", "a"))
                .rule(Rule::when(Expr::is("x", "hi")).then("y", "b")),
        )
}

#[test]
fn base_builds() {
    let e = base().build().expect("valid");
    assert_eq!(e.num_inputs(), 1);
    assert!((e.eval_one(&[0.0]).expect("fires") - 0.25).abs() < 1e-12);
}

#[test]
fn rejects_inverted_and_non_finite_breakpoints() {
    let mut d = base();
    d.inputs[0].terms[0].membership = tri(0.5, 0.2, 0.9);
    match d.build() {
        Err(FuzzyError::InvalidTerm {
            variable,
            term,
            reason,
        }) => {
            assert_eq!((variable.as_str(), term.as_str()), ("x", "lo"));
            assert!(reason.contains("out of order"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    let mut d = base();
    d.outputs[0].terms[1].membership = tri(0.5, f64::NAN, 1.0);
    assert!(matches!(d.build(), Err(FuzzyError::InvalidTerm { .. })));
}

#[test]
fn rejects_bad_ranges() {
    for (lo, hi) in [
        (1.0, 1.0),
        (1.0, 0.0),
        (f64::NEG_INFINITY, 0.0),
        (0.0, f64::NAN),
    ] {
        let mut d = base();
        d.inputs[0].min = lo;
        d.inputs[0].max = hi;
        assert!(
            matches!(d.build(), Err(FuzzyError::InvalidRange { .. })),
            "[{lo}, {hi}]"
        );
    }
}

#[test]
fn rejects_duplicate_names() {
    let d = base().input(InputVariable::new("y", 0.0, 1.0).term("t", tri(0.0, 0.5, 1.0)));
    assert!(matches!(d.build(), Err(FuzzyError::DuplicateName { .. })));
    let mut d = base();
    d.inputs[0].terms[1].name = "lo".into();
    assert!(matches!(d.build(), Err(FuzzyError::DuplicateName { .. })));
    let d = base().rule_block(RuleBlock::new("r"));
    assert!(matches!(d.build(), Err(FuzzyError::DuplicateName { .. })));
    let mut d = base();
    d.inputs[0].name = "has space".into();
    assert!(matches!(d.build(), Err(FuzzyError::InvalidName { .. })));
}

#[test]
fn rejects_unknown_variables_terms_and_bad_rules() {
    let d =
        base().rule_block(RuleBlock::new("s").rule(Rule::when(Expr::is("z", "lo")).then("y", "a")));
    assert!(matches!(
        d.build(),
        Err(FuzzyError::UnknownVariable { role: "input", .. })
    ));
    let d = base()
        .rule_block(RuleBlock::new("s").rule(Rule::when(Expr::is("x", "mid")).then("y", "a")));
    assert!(matches!(d.build(), Err(FuzzyError::UnknownTerm { .. })));
    let d =
        base().rule_block(RuleBlock::new("s").rule(Rule::when(Expr::is("x", "lo")).then("w", "a")));
    assert!(matches!(
        d.build(),
        Err(FuzzyError::UnknownVariable { role: "output", .. })
    ));
    let d =
        base().rule_block(RuleBlock::new("s").rule(Rule::when(Expr::is("x", "lo")).then("y", "c")));
    assert!(matches!(d.build(), Err(FuzzyError::UnknownTerm { .. })));
    let d = base().rule_block(RuleBlock::new("s").rule(Rule::when(Expr::is("x", "lo"))));
    assert!(matches!(d.build(), Err(FuzzyError::InvalidRule { .. })));
    let d =
        base().rule_block(RuleBlock::new("s").rule(Rule::when(Expr::And(vec![])).then("y", "a")));
    assert!(matches!(d.build(), Err(FuzzyError::InvalidRule { .. })));
    for w in [-0.1, 1.5, f64::NAN] {
        let d = base().rule_block(
            RuleBlock::new("s").rule(Rule::when(Expr::is("x", "lo")).then("y", "a").weight(w)),
        );
        assert!(
            matches!(d.build(), Err(FuzzyError::InvalidRule { .. })),
            "weight {w}"
        );
    }
    // A chained rule (fuzzylite's) reads the output's activation from the rules before it:
    // at x = 0.3, lo = 0.5 and hi = 0, so a = 0.5 and b = 0 after the first block; then
    // 'y is a' gives 0.5 (and adds 0.5 to b), and 'y is b' reads max(0, 0.5).
    let d = base().rule_block(
        RuleBlock::new("s")
            .rule(Rule::when(Expr::is("y", "a")).then("y", "b"))
            .rule(Rule::when(Expr::is("y", "b")).then("y", "a")),
    );
    let e = d.build().expect("chained rules build");
    let x = e.explain(&[0.3]).expect("evaluates");
    assert_eq!(x.rule_strengths.concat(), vec![0.5, 0.0, 0.5, 0.5]);
    let d =
        base().rule_block(RuleBlock::new("s").rule(Rule::when(Expr::is("y", "zz")).then("y", "a")));
    assert!(matches!(d.build(), Err(FuzzyError::UnknownTerm { .. })));
}

#[test]
fn rejects_missing_pieces_and_bad_parameters() {
    assert!(matches!(
        Engine::builder("e").build(),
        Err(FuzzyError::MissingVariables("input"))
    ));
    let mut d = base();
    d.outputs[0].terms.clear();
    assert!(matches!(d.build(), Err(FuzzyError::NoTerms { .. })));
    let d = base().defuzzifier(Defuzzifier::SampledCentroid {
        resolution: 0,
        grid: SampleGrid::Midpoint,
    });
    assert!(matches!(
        d.build(),
        Err(FuzzyError::InvalidParameter { .. })
    ));
    let d = base().defuzzifier(Defuzzifier::SampledCentroid {
        resolution: 1,
        grid: SampleGrid::Inclusive,
    });
    assert!(matches!(
        d.build(),
        Err(FuzzyError::InvalidParameter { .. })
    ));
    assert!(matches!(
        base().smooth_knots(1).build(),
        Err(FuzzyError::InvalidParameter { .. })
    ));
}

#[test]
fn range_policies() {
    let e = base().build().expect("valid");
    assert!(matches!(
        e.eval_one(&[1.5]),
        Err(FuzzyError::InputOutOfRange { .. })
    ));
    assert!(matches!(
        e.eval_one(&[f64::NAN]),
        Err(FuzzyError::NonFiniteInput { .. })
    ));
    assert!(matches!(
        e.eval_one(&[f64::INFINITY]),
        Err(FuzzyError::NonFiniteInput { .. })
    ));
    let clamp = base()
        .range_policy(RangePolicy::Clamp)
        .build()
        .expect("valid");
    assert_eq!(
        clamp.eval_one(&[1.5]).expect("clamped"),
        clamp.eval_one(&[1.0]).expect("in range")
    );
    assert!(matches!(
        clamp.eval_one(&[f64::NAN]),
        Err(FuzzyError::NonFiniteInput { .. })
    ));
    // As given: the left shoulder (0, 0, 0.6) is 0 left of 0 (fuzzylite semantics), so at -0.01
    // no rule fires.
    let as_given = base()
        .range_policy(RangePolicy::AsGiven)
        .no_fire(NoFirePolicy::Value(f64::NAN))
        .build()
        .expect("valid");
    assert!(as_given.eval_one(&[-0.01]).expect("nan default").is_nan());
}

#[test]
fn no_fire_policies() {
    let gap = base();
    let mut gap = gap;
    gap.inputs[0].terms[0].membership = tri(0.0, 0.0, 0.3);
    gap.inputs[0].terms[1].membership = tri(0.7, 1.0, 1.0);
    let e = gap.clone().build().expect("valid");
    assert_eq!(
        e.eval_one(&[0.5]),
        Err(FuzzyError::NoRuleFired { output: "y".into() })
    );
    let d = gap
        .no_fire(NoFirePolicy::Value(-1.0))
        .build()
        .expect("valid");
    assert_eq!(d.eval_one(&[0.5]), Ok(-1.0));
    let regions = e.no_fire_regions(11).expect("small");
    assert_eq!(regions.len(), 1);
    assert_eq!(regions[0].lower, vec![0.3]);
    assert_eq!(regions[0].upper, vec![0.7]);
    assert!(matches!(
        e.no_fire_regions(1),
        Err(FuzzyError::InvalidParameter { .. })
    ));
}

#[test]
fn arity_is_checked() {
    let e = base().build().expect("valid");
    let mut out = [0.0; 2];
    assert!(matches!(
        e.eval(&[0.5], &mut out),
        Err(FuzzyError::Arity {
            what: "outputs",
            ..
        })
    ));
    assert!(matches!(
        e.eval_one(&[0.5, 0.5]),
        Err(FuzzyError::Arity { what: "inputs", .. })
    ));
    let mut out = [0.0; 3];
    assert!(matches!(
        e.eval_batch(&[0.1, 0.2], &mut out),
        Err(FuzzyError::Arity { .. })
    ));
    let mut out = [0.0; 2];
    match e.eval_batch(&[0.1, 7.0], &mut out) {
        Err(FuzzyError::AtRow { row: 1, .. }) => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn operators_and_multiple_outputs() {
    use frta_fuzzy::{Aggregation, Implication, SNorm, TNorm};
    let e = Engine::builder("ops")
        .input(InputVariable::new("a", 0.0, 1.0).term(
            "t",
            Membership::Ramp {
                start: 0.0,
                end: 1.0,
            },
        ))
        .input(InputVariable::new("b", 0.0, 1.0).term(
            "t",
            Membership::Ramp {
                start: 0.0,
                end: 1.0,
            },
        ))
        .output(
            OutputVariable::new("and_min", 0.0, 1.0)
                .term(
                    "r",
                    Membership::Rectangle {
                        start: 0.0,
                        end: 1.0,
                    },
                )
                .defuzzifier(Defuzzifier::LargestOfMaximum),
        )
        .output(
            OutputVariable::new("sum", 0.0, 1.0)
                .term(
                    "r",
                    Membership::Rectangle {
                        start: 0.0,
                        end: 1.0,
                    },
                )
                .aggregation(Aggregation::BoundedSum)
                .defuzzifier(Defuzzifier::LargestOfMaximum),
        )
        .rule_block(
            RuleBlock::new("p")
                .conjunction(TNorm::AlgebraicProduct)
                .disjunction(SNorm::AlgebraicSum)
                .implication(Implication::AlgebraicProduct)
                .parse_rule("if a is t and b is t then and_min is r and sum is r")
                .expect("parses")
                .parse_rule("if a is t or b is not t then sum is r")
                .expect("parses"),
        )
        .build()
        .expect("valid");
    let why = e.explain(&[0.5, 0.4]).expect("in range");
    let s = &why.rule_strengths[0];
    assert!((s[0] - 0.2).abs() < 1e-12, "product AND: {}", s[0]);
    assert!(
        (s[1] - (0.5 + 0.6 - 0.3)).abs() < 1e-12,
        "algebraic sum OR with not: {}",
        s[1]
    );
    assert!(
        (why.term_activations[1][0] - 1.0).abs() < 1e-12,
        "bounded sum caps at 1"
    );
    assert!((why.term_activations[0][0] - 0.2).abs() < 1e-12);
    assert_eq!(why.outputs.len(), 2);
}

#[test]
fn maxima_and_bisector_on_a_known_set() {
    // One trapezoid (0, 0.2, 0.4, 1) fully fired: plateau [0.2, 0.4].
    let e = Engine::builder("m")
        .input(InputVariable::new("x", 0.0, 1.0).term(
            "all",
            Membership::Rectangle {
                start: 0.0,
                end: 1.0,
            },
        ))
        .output(OutputVariable::new("y", 0.0, 1.0).term(
            "t",
            Membership::Trapezoid {
                a: 0.0,
                b: 0.2,
                c: 0.4,
                d: 1.0,
            },
        ))
        .rule_block(
            RuleBlock::new("r")
                .parse_rule("if x is all then y is t")
                .expect("parses"),
        )
        .build()
        .expect("valid");
    let at = |d: Defuzzifier| {
        e.with_defuzzifier(d)
            .expect("valid")
            .eval_one(&[0.5])
            .expect("fires")
    };
    assert!((at(Defuzzifier::SmallestOfMaximum) - 0.2).abs() < 1e-12);
    assert!((at(Defuzzifier::LargestOfMaximum) - 0.4).abs() < 1e-12);
    assert!((at(Defuzzifier::MeanOfMaximum) - 0.3).abs() < 1e-12);
    // Area = 0.1 + 0.2 + 0.3 = 0.6; half = 0.3 = 0.1 + 0.2 at x = 0.4.
    assert!((at(Defuzzifier::Bisector) - 0.4).abs() < 1e-12);
    // Centroid by hand: moments 0.1*(2/3*0.2) + 0.2*0.3 + 0.3*(0.4 + 0.6/3) = 0.01333 + 0.06 + 0.18.
    let want = (0.1 * (0.2 * 2.0 / 3.0) + 0.2 * 0.3 + 0.3 * 0.6) / 0.6;
    assert!((at(Defuzzifier::Centroid) - want).abs() < 1e-12);
}

#[test]
fn engine_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Engine>();
    check::<frta_fuzzy::intuitionistic::IntuitionisticEngine>();
}
