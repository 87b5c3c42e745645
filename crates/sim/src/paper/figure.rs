//! Figures 4-7 as SVG.

use std::fmt::Write as _;

use super::metric;
use crate::ExperimentReport;
use crate::chart::COLOURS;

/// The layout of a figure, in pixels.
struct Layout {
    /// Panel width and height.
    pw: f64,
    ph: f64,
    left: f64,
    top: f64,
    /// The y axis' top value.
    ymax: f64,
}

/// A figure in the layout of the paper's Figures 4-7: one panel per condition, grouped bars per
/// scenario (one bar per algorithm), error bars of one standard deviation. SVG text.
#[must_use]
pub fn figure_svg(report: &ExperimentReport, key: &str, title: &str) -> String {
    let conditions: Vec<String> = dedup(report.results.iter().map(|c| c.condition.clone()));
    let scenarios: Vec<String> = dedup(report.results.iter().map(|c| c.scenario.clone()));
    let algos: Vec<String> = dedup(report.results.iter().map(|c| c.algorithm.clone()));
    let ymax = report
        .results
        .iter()
        .filter_map(|c| metric(c, key).map(|s| s.mean + s.sd))
        .fold(0.0_f64, f64::max)
        .max(1e-9);
    let l = Layout {
        pw: 520.0,
        ph: 320.0,
        left: 60.0,
        top: 50.0,
        ymax: nice(ymax),
    };
    let bottom = 60.0;
    let width = l.left + conditions.len().max(1) as f64 * (l.pw + 30.0) + 20.0;
    let height = l.top + l.ph + bottom + 30.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{:.0}" y="22" font-size="16" text-anchor="middle">{}</text>"#,
        width / 2.0,
        xml(title)
    );
    for (pi, sc) in conditions.iter().enumerate() {
        let x0 = l.left + pi as f64 * (l.pw + 30.0);
        panel_frame(&mut s, &l, x0, sc);
        let gw = l.pw / scenarios.len().max(1) as f64;
        for (ii, inst) in scenarios.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                x0 + ii as f64 * gw + gw / 2.0,
                l.top + l.ph + 16.0,
                xml(inst)
            );
            let gx = x0 + ii as f64 * gw + gw * 0.1;
            let bw = gw * 0.8 / algos.len().max(1) as f64;
            for (ai, a) in algos.iter().enumerate() {
                if let Some(st) = report.cell(inst, sc, a).and_then(|c| metric(c, key)) {
                    let label = format!("{} {} {}", xml(inst), xml(sc), xml(a));
                    bar(
                        &mut s,
                        &l,
                        gx + ai as f64 * bw,
                        bw,
                        COLOURS[ai % COLOURS.len()],
                        &label,
                        st,
                    );
                }
            }
        }
    }
    legend(&mut s, &l, &algos);
    s.push_str("</svg>\n");
    s
}

/// A panel's title, frame and horizontal grid with its labels.
fn panel_frame(s: &mut String, l: &Layout, x0: f64, condition: &str) {
    let (y0, pw, ph) = (l.top, l.pw, l.ph);
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="14">{} scenario</text>"#,
        x0 + pw / 2.0,
        y0 - 8.0,
        xml(condition)
    );
    let _ = writeln!(
        s,
        r#"<rect x="{x0:.1}" y="{y0:.1}" width="{pw:.1}" height="{ph:.1}" fill="none" stroke="black"/>"#
    );
    for k in 0..=5 {
        let v = l.ymax * f64::from(k) / 5.0;
        let y = y0 + ph - ph * v / l.ymax;
        let _ = writeln!(
            s,
            r##"<line x1="{x0:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
            x0 + pw,
            x0 - 4.0,
            y + 4.0,
            fmt_tick(v)
        );
    }
}

/// One bar at `bx` of width `bw`, with its error bar of one standard deviation.
fn bar(s: &mut String, l: &Layout, bx: f64, bw: f64, colour: &str, label: &str, st: crate::Stat) {
    let (y0, ph, ymax) = (l.top, l.ph, l.ymax);
    let bh = ph * (st.mean / ymax).max(0.0);
    let _ = writeln!(
        s,
        r#"<rect x="{bx:.1}" y="{:.1}" width="{:.1}" height="{bh:.1}" fill="{colour}"><title>{label}: {:.4} ± {:.4}</title></rect>"#,
        y0 + ph - bh,
        bw * 0.9,
        st.mean,
        st.sd
    );
    let (lo, hi) = ((st.mean - st.sd).max(0.0), st.mean + st.sd);
    let cx = bx + bw * 0.45;
    let (ylo, yhi) = (y0 + ph - ph * lo / ymax, y0 + ph - ph * hi / ymax);
    let _ = writeln!(
        s,
        r#"<line x1="{cx:.1}" y1="{ylo:.1}" x2="{cx:.1}" y2="{yhi:.1}" stroke="black"/><line x1="{:.1}" y1="{yhi:.1}" x2="{:.1}" y2="{yhi:.1}" stroke="black"/><line x1="{:.1}" y1="{ylo:.1}" x2="{:.1}" y2="{ylo:.1}" stroke="black"/>"#,
        cx - 3.0,
        cx + 3.0,
        cx - 3.0,
        cx + 3.0
    );
}

/// The colour legend under the panels.
fn legend(s: &mut String, l: &Layout, algos: &[String]) {
    for (ai, a) in algos.iter().enumerate() {
        let lx = l.left + ai as f64 * 90.0;
        let ly = l.top + l.ph + 36.0;
        let _ = writeln!(
            s,
            r#"<rect x="{lx:.1}" y="{:.1}" width="12" height="12" fill="{}"/><text x="{:.1}" y="{:.1}">{}</text>"#,
            ly - 10.0,
            COLOURS[ai % COLOURS.len()],
            lx + 16.0,
            ly,
            xml(a)
        );
    }
}

fn dedup(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for x in it {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

fn nice(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor());
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if m * p >= v {
            return m * p;
        }
    }
    10.0 * p
}

fn fmt_tick(v: f64) -> String {
    if v >= 10.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
