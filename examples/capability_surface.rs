//! Prints the FRTA capability surface C(d̂, q̂) of the calibrated fuzzy system and of table D,
//! next to the reference values of the specification, and the FIA and IFIS surfaces.
//!
//! `cargo run --release --example capability_surface -- [--coverage-points N]`

mod common;

use clap::Parser;
use frta::fuzzy::presets;

/// Print the capability surfaces of the paper's fuzzy systems.
#[derive(Parser, Debug)]
#[command(name = "capability_surface", version)]
struct Args {
    /// Grid points per input for the search of regions where no FRTA rule fires (2 to 2000).
    #[arg(long, default_value_t = 101, value_parser = clap::value_parser!(u32).range(2..=2000))]
    coverage_points: u32,
}

const D: [f64; 9] = [0.0, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0];
const Q: [f64; 4] = [0.2, 0.3, 0.5, 1.0];

fn table(
    name: &str,
    f: &dyn Fn(f64, f64) -> Result<f64, frta::fuzzy::FuzzyError>,
) -> Result<(), frta::fuzzy::FuzzyError> {
    println!("\n{name}");
    print!("{:>8}", "d \\ q");
    for q in Q {
        print!("{q:>9.2}");
    }
    println!();
    for d in D {
        print!("{d:>8.2}");
        for q in Q {
            print!("{:>9.4}", f(d, q)?);
        }
        println!();
    }
    Ok(())
}

fn main() -> Result<(), frta::fuzzy::FuzzyError> {
    let args: Args = common::parse_args("capability_surface");
    let frta = presets::frta();
    let table_d = presets::frta_table_d();
    let fia = presets::fia();
    let ifis = presets::ifis();
    table(
        "FRTA capability (calibrated 7-term system, exact centroid)",
        &|d, q| frta.eval_one(&[d, q]),
    )?;
    table("FRTA table D (5-term output, exact centroid)", &|d, q| {
        table_d.eval_one(&[d, q])
    })?;
    table("FIA (3x3 rules, exact centroid)", &|d, q| {
        fia.eval_one(&[d, q])
    })?;
    table("IFIS (intuitionistic, Sugeno lambda = 1)", &|d, q| {
        ifis.eval_one(&[d, q])
    })?;
    let gaps = frta.no_fire_regions(args.coverage_points as usize)?;
    println!(
        "\nInput regions where no FRTA rule fires ({}-point grid): {}",
        args.coverage_points,
        gaps.len()
    );
    Ok(())
}
