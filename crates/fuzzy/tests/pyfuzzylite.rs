//! The portable FLL export of each preset, run by pyfuzzylite 8.0.6, gives what `frta-fuzzy`
//! gives reading the same file (fuzzylite's sampled midpoint mode). Skipped, with a message,
//! when pyfuzzylite is not importable (`.ci/run` installs it with pip).

mod common;

use frta_fuzzy::{Engine, presets};

#[test]
fn portable_exports_of_the_presets_evaluate_as_in_pyfuzzylite() {
    let rows: Vec<Vec<f64>> = (0..=20)
        .flat_map(|i| (0..=20).map(move |j| vec![f64::from(i) / 20.0, f64::from(j) / 20.0]))
        .collect();
    for (name, e) in [
        ("frta", presets::frta()),
        ("frta_table_d", presets::frta_table_d()),
        ("fia", presets::fia()),
    ] {
        let fll = e.to_fll_portable().expect("writes");
        let ours = Engine::from_fll(&fll).expect("reads its own portable export");
        let Some(theirs) = common::pyfuzzylite(&fll, &rows) else {
            return;
        };
        assert_eq!(theirs.len(), rows.len(), "{name}: one row per input row");
        let mut worst = 0.0_f64;
        for (x, y) in rows.iter().zip(&theirs) {
            let mine = ours.eval_one(x).expect("in range");
            assert!(
                common::close(mine, y[0]),
                "{name} at {x:?}: frta-fuzzy {mine}, pyfuzzylite {}",
                y[0]
            );
            worst = worst.max((mine - y[0]).abs());
        }
        eprintln!(
            "{name}: {} points, worst difference {worst:.2e}",
            rows.len()
        );
    }
}
