//! Property tests: membership bounds, output bounds, the exact centroid against a brute-force
//! integral, and convergence of the sampled centroid.

use frta_fuzzy::{
    Aggregation, Defuzzifier, Engine, Expr, Implication, InputVariable, Membership, NoFirePolicy,
    OutputVariable, Rule, RuleBlock, SampleGrid,
};
use proptest::prelude::*;

/// A valid shape inside `[lo, lo + span]`, parameters quantised to keep slopes moderate.
fn shape(lo: f64, span: f64, smooth: bool) -> impl Strategy<Value = Membership> {
    let u = move |k: u32| lo + span * f64::from(k) / 20.0;
    let tri = (0u32..20, 1u32..=20, 0u32..=100).prop_map(move |(a, w, t)| {
        let c = (a + w).min(20);
        let b = a + (c - a) * t / 100;
        Membership::Triangle {
            a: u(a),
            b: u(b),
            c: u(c),
        }
    });
    let trap = (0u32..20, 1u32..=20, 0u32..=100, 0u32..=100).prop_map(move |(a, w, p, q)| {
        let d = (a + w).min(20);
        let b = a + (d - a) * p / 100;
        let c = b + (d - b) * q / 100;
        Membership::Trapezoid {
            a: u(a),
            b: u(b),
            c: u(c),
            d: u(d),
        }
    });
    let ramp = (0u32..=20, 0u32..=20).prop_filter_map("distinct", move |(s, e)| {
        (s != e).then(|| Membership::Ramp {
            start: u(s),
            end: u(e),
        })
    });
    let smooth_shapes = (0u32..=20, 1u32..=10, 1u32..=4).prop_flat_map(move |(c, w, s)| {
        prop_oneof![
            Just(Membership::Gaussian {
                mean: u(c),
                sigma: span * f64::from(w) / 40.0
            }),
            Just(Membership::Bell {
                center: u(c),
                width: span * f64::from(w) / 40.0,
                slope: f64::from(s)
            }),
            Just(Membership::Sigmoid {
                inflection: u(c),
                slope: 40.0 * f64::from(s) / span * if w % 2 == 0 { 1.0 } else { -1.0 }
            }),
        ]
    });
    if smooth {
        prop_oneof![
            tri.boxed(),
            trap.boxed(),
            ramp.boxed(),
            smooth_shapes.boxed()
        ]
        .boxed()
    } else {
        prop_oneof![tri, trap, ramp].boxed()
    }
}

#[derive(Debug, Clone)]
struct System {
    lo: f64,
    span: f64,
    in_terms: Vec<Membership>,
    out_terms: Vec<Membership>,
    map: Vec<usize>,
    implication: Implication,
    aggregation: Aggregation,
    x: f64,
}

fn system(smooth: bool) -> impl Strategy<Value = System> {
    (
        -5.0f64..5.0,
        0.5f64..10.0,
        1usize..5,
        1usize..5,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_flat_map(move |(lo, span, ni, no, imp, agg)| {
            (
                Just(lo),
                Just(span),
                proptest::collection::vec(shape(0.0, 1.0, false), ni),
                proptest::collection::vec(shape(lo, span, smooth), no),
                proptest::collection::vec(0..no, ni),
                Just(if imp {
                    Implication::Minimum
                } else {
                    Implication::AlgebraicProduct
                }),
                Just(if agg {
                    Aggregation::Maximum
                } else {
                    Aggregation::BoundedSum
                }),
                0.0f64..=1.0,
            )
        })
        .prop_map(
            |(lo, span, in_terms, out_terms, map, implication, aggregation, x)| System {
                lo,
                span,
                in_terms,
                out_terms,
                map,
                implication,
                aggregation,
                x,
            },
        )
}

impl System {
    fn engine(&self, d: Defuzzifier) -> Engine {
        let mut input = InputVariable::new("x", 0.0, 1.0);
        for (k, m) in self.in_terms.iter().enumerate() {
            input = input.term(format!("i{k}"), m.clone());
        }
        let mut output = OutputVariable::new("y", self.lo, self.lo + self.span)
            .aggregation(self.aggregation)
            .defuzzifier(d)
            .no_fire(NoFirePolicy::Value(f64::NAN));
        for (k, m) in self.out_terms.iter().enumerate() {
            output = output.term(format!("o{k}"), m.clone());
        }
        let mut block = RuleBlock::new("r").implication(self.implication);
        for (i, o) in self.map.iter().enumerate() {
            block =
                block.rule(Rule::when(Expr::is("x", format!("i{i}"))).then("y", format!("o{o}")));
        }
        Engine::builder("random")
            .input(input)
            .output(output)
            .rule_block(block)
            .build()
            .unwrap_or_else(|e| panic!("{e}: {self:?}"))
    }

    /// The aggregated degree at `y`, computed independently of the engine.
    fn degree(&self, y: f64) -> f64 {
        let mut acc: f64 = 0.0;
        for (i, &o) in self.map.iter().enumerate() {
            let w = self.in_terms[i].degree(self.x);
            let mu = self.out_terms[o].degree(y);
            let v = match self.implication {
                Implication::Minimum => w.min(mu),
                _ => w * mu,
            };
            acc = match self.aggregation {
                Aggregation::Maximum => acc.max(v),
                _ => acc + v,
            };
        }
        acc.min(1.0)
    }

    /// Brute-force centroid: the midpoint rule on a fine grid whose cells never straddle a
    /// term parameter, so jumps (rectangles, vertical edges) cost no accuracy.
    fn brute_centroid(&self, n: usize) -> Option<f64> {
        let hi = self.lo + self.span;
        let mut cuts: Vec<f64> = vec![self.lo, hi];
        for m in &self.out_terms {
            cuts.extend(
                m.parameters()
                    .into_iter()
                    .filter(|p| *p > self.lo && *p < hi),
            );
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let (mut area, mut moment) = (0.0, 0.0);
        for w in cuts.windows(2) {
            let cells = ((w[1] - w[0]) / self.span * n as f64).ceil().max(1.0) as usize;
            let h = (w[1] - w[0]) / cells as f64;
            for k in 0..cells {
                let y = w[0] + h * (k as f64 + 0.5);
                let mu = self.degree(y);
                area += mu * h;
                moment += mu * y * h;
            }
        }
        (area > 1e-9).then(|| moment / area)
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn membership_is_a_degree(m in shape(-3.0, 6.0, true), x in -10.0f64..10.0) {
        let d = m.degree(x);
        prop_assert!((0.0..=1.0).contains(&d), "{m:?} at {x}: {d}");
    }

    #[test]
    fn exact_centroid_matches_brute_force(s in system(false)) {
        let e = s.engine(Defuzzifier::Centroid);
        let got = e.eval_one(&[s.x]).expect("no error under the NaN policy");
        if let Some(want) = s.brute_centroid(400_000) {
            // The midpoint rule's own error at a kink is about (h^2 / 8) x the slope jump,
            // with h = span / 400 000; narrow terms have steep slopes: 1e-7 of the span bounds
            // it, and still separates exact from sampled (about 1e-4 at 1 000 points).
            prop_assert!((got - want).abs() < 1e-7 * s.span.max(1.0), "exact {got} brute {want}");
        }
    }

    #[test]
    fn outputs_stay_in_range(s in system(true)) {
        for d in [
            Defuzzifier::Centroid,
            Defuzzifier::Bisector,
            Defuzzifier::SmallestOfMaximum,
            Defuzzifier::MeanOfMaximum,
            Defuzzifier::LargestOfMaximum,
            Defuzzifier::SampledCentroid { resolution: 101, grid: SampleGrid::Inclusive },
            Defuzzifier::SampledCentroid { resolution: 100, grid: SampleGrid::Midpoint },
        ] {
            let y = s.engine(d).eval_one(&[s.x]).expect("NaN policy");
            prop_assert!(y.is_nan() || (s.lo..=s.lo + s.span).contains(&y), "{d:?}: {y}");
        }
    }

    #[test]
    fn sampled_centroid_converges_to_exact(s in system(false)) {
        let exact = s.engine(Defuzzifier::Centroid).eval_one(&[s.x]).expect("NaN policy");
        prop_assume!(exact.is_finite());
        let coarse = s.engine(Defuzzifier::SampledCentroid { resolution: 100, grid: SampleGrid::Midpoint }).eval_one(&[s.x]).expect("ok");
        let fine = s.engine(Defuzzifier::SampledCentroid { resolution: 100_000, grid: SampleGrid::Midpoint }).eval_one(&[s.x]).expect("ok");
        let fine_incl = s.engine(Defuzzifier::SampledCentroid { resolution: 100_001, grid: SampleGrid::Inclusive }).eval_one(&[s.x]).expect("ok");
        prop_assert!((fine - exact).abs() < 1e-4 * s.span, "fine {fine} exact {exact}");
        prop_assert!((fine_incl - exact).abs() < 1e-4 * s.span, "inclusive {fine_incl} exact {exact}");
        prop_assert!((fine - exact).abs() <= (coarse - exact).abs() + 1e-7 * s.span);
    }

    #[test]
    fn smooth_terms_centroid_is_accurate(s in system(true)) {
        let exact = s.engine(Defuzzifier::Centroid).eval_one(&[s.x]).expect("NaN policy");
        if let Some(want) = s.brute_centroid(200_000) {
            prop_assert!((exact - want).abs() < 1e-5 * s.span, "exact {exact} brute {want}");
        }
    }
}
