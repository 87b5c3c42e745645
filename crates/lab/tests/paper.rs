//! The paper module: experiment plan, tables, claim judging, figures.

use frta_lab::paper::{self, Claim, ClaimKind};

fn small() -> frta_sim::ExperimentReport {
    paper::experiment(
        &[1],
        &["static", "dynamic"],
        &paper::ALGORITHMS,
        3,
        11,
        Some(2),
    )
    .expect("valid plan")
    .run(&|_, _| {})
    .expect("runs")
}

#[test]
fn plan_refuses_unknown_names() {
    assert!(paper::experiment(&[1], &["static"], &["FRTA", "XYZ"], 1, 0, None).is_err());
    assert!(paper::experiment(&[1], &["windy"], &["FRTA"], 1, 0, None).is_err());
    assert!(paper::experiment(&[9], &["static"], &["FRTA"], 1, 0, None).is_err());
}

#[test]
fn tables_claims_and_figures() {
    let r = small();
    let t = paper::table(&r, "static");
    assert_eq!(t.lines().count(), 7, "header + six algorithms:\n{t}");
    assert!(t.contains("instance1   FRTA"));
    let claims = paper::claims().expect("the bundled claims file is valid");
    assert_eq!(claims.len(), 47);
    let results = paper::check_claims(&r, &claims);
    assert_eq!(results.len(), 47);
    // Only instance 1 ran: its checks have verdicts, the others are "not run".
    for res in &results {
        for c in &res.checks {
            assert_eq!(c.reproduced.is_some(), c.instance == "instance1", "{c:?}");
        }
    }
    let text = paper::format_claims(&results);
    assert!(text.contains("S-C-LAL") && text.contains("not run"));
    let svg = paper::figure_svg(&r, "completed_pct", "Figure 4");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(
        svg.matches("<title>").count(),
        12,
        "6 algorithms x 2 scenarios x 1 instance"
    );
}

/// The judging rules on a report whose numbers are known.
#[test]
fn judging_rules() {
    let mut r = small();
    let set = |r: &mut frta_sim::ExperimentReport, algo: &str, sc: &str, v: f64| {
        let c = r
            .results
            .iter_mut()
            .find(|c| c.algorithm == algo && c.condition == sc)
            .expect("cell");
        c.metrics.completed_pct.mean = v;
    };
    set(&mut r, "FRTA", "static", 66.0);
    set(&mut r, "LAL", "static", 60.0); // FRTA is +10 % over LAL
    let claim = |kind: &str, value: f64| Claim {
        id: "T".into(),
        condition: "static".into(),
        metric: "completed_pct".into(),
        kind: if kind == "relative" {
            ClaimKind::Relative {
                vs: "LAL".into(),
                value,
            }
        } else {
            ClaimKind::RelativeAtLeast {
                vs: "LAL".into(),
                value,
            }
        },
        text: "test".into(),
        instances: vec!["instance1".into()],
    };
    let verdict = |c: Claim| paper::check_claims(&r, &[c])[0].reproduced();
    // Relative: within max(half the magnitude, 1 point).
    assert_eq!(verdict(claim("relative", 10.0)), Some(true));
    assert_eq!(verdict(claim("relative", 14.9)), Some(true));
    assert_eq!(verdict(claim("relative", 21.0)), Some(false));
    assert_eq!(
        verdict(claim("relative", -10.0)),
        Some(false),
        "the sign must match"
    );
    // At least: positive and no more than the tolerance short.
    assert_eq!(verdict(claim("relative_at_least", 7.0)), Some(true));
    assert_eq!(verdict(claim("relative_at_least", 0.0)), Some(true));
    assert_eq!(verdict(claim("relative_at_least", 30.0)), Some(false));
}

/// A claim of an unknown kind, or missing what its kind needs, is refused when read.
#[test]
fn malformed_claims_are_refused() {
    let read = |kind: &str| {
        serde_json::from_str::<Claim>(&format!(
            r#"{{"id": "X", "scenario": "static", "metric": "completed_pct", "text": "t",
                "instances": ["instance1"], {kind}}}"#
        ))
    };
    assert!(read(r#""kind": "relative", "vs": "LAL", "value": 1.0"#).is_ok());
    assert!(read(r#""kind": "sideways""#).is_err());
    assert!(
        read(r#""kind": "relative", "vs": "LAL""#).is_err(),
        "no value"
    );
}
