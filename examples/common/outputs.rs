//! The files and tables an experiment example writes, shared with `merge` so that a merged
//! run writes exactly what the unsharded one does.

use std::path::Path;

use frta::lab::paper;
use frta::sim::ExperimentReport;

use super::write;

/// `reproduce_paper`'s outputs: Tables 3 and 4 and the claims on standard output;
/// `results.json`, `results.csv`, `claims.txt`, `claims.json` and Figures 4-7 in `out`.
pub fn paper(report: &ExperimentReport, out: &Path) -> Result<(), String> {
    for (condition, name) in [
        ("static", "Table 3: static scenario"),
        ("dynamic", "Table 4: dynamic scenario"),
    ] {
        if report.results.iter().any(|c| c.condition == condition) {
            println!("\n{name} (mean ± sd over {} runs)\n", report.runs);
            print!("{}", paper::table(report, condition));
        }
    }
    let claims = paper::claims().map_err(|e| e.to_string())?;
    let results = paper::check_claims(report, &claims);
    let claims_text = paper::format_claims(&results);
    println!("\nThe paper's stated comparisons\n");
    print!("{claims_text}");
    write(out, "results.json", report.to_json())?;
    write(out, "results.csv", report.to_csv())?;
    write(out, "claims.txt", &claims_text)?;
    write(
        out,
        "claims.json",
        serde_json::to_string_pretty(&results).map_err(|e| e.to_string())?,
    )?;
    for (n, key, title) in [
        (4, "completed_pct", "Figure 4: completed tasks (%)"),
        (5, "normalized_affinity", "Figure 5: normalised affinity"),
        (6, "reward_sum", "Figure 6: reward sum"),
        (7, "resource_utilization", "Figure 7: resource utilisation"),
    ] {
        write(
            out,
            &format!("figure{n}_{key}.svg"),
            paper::figure_svg(report, key, title),
        )?;
    }
    Ok(())
}

/// `run_scenario`'s outputs: the table on standard output; `results.json` and `results.csv`
/// in `out` when given.
pub fn scenario(
    report: &ExperimentReport,
    condition: &str,
    out: Option<&Path>,
) -> Result<(), String> {
    print!("{}", paper::table(report, condition));
    if let Some(dir) = out {
        write(dir, "results.json", report.to_json())?;
        write(dir, "results.csv", report.to_csv())?;
        println!("\nWrote results.json and results.csv to {}", dir.display());
    }
    Ok(())
}
