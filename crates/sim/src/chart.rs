//! The SVG charts of the paper's figures and of the studies: one home for their colours and axes.

/// The colours of a chart's series, in order.
/// Tableau 10, the order of the paper's figures (FCFS, SAL, LAL, FIA, IFIS, FRTA, ...).
pub const COLOURS: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#9c755f",
    "#ff9da7", "#bab0ac",
];

/// One series of a chart: its legend label and its points `(x, y)`.
pub type Series = (String, Vec<(f64, f64)>);

/// A log-log plot of several series, with an `n log n` guide through the last point of the
/// first series.
///
/// ```
/// let svg = frta_sim::chart::log_log(
///     "wall time",
///     "tasks (log scale)",
///     &[("FRTA".to_owned(), vec![(100.0, 0.01), (1_000.0, 0.2), (10_000.0, 4.0)])],
/// );
/// assert!(svg.starts_with("<svg") && svg.ends_with("</svg>") && svg.contains("FRTA"));
/// ```
#[must_use]
pub fn log_log(title: &str, xlabel: &str, series: &[Series]) -> String {
    let (w, h, l, t, pw, ph) = (680.0, 440.0, 70.0, 40.0, 560.0, 320.0);
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.1.iter().copied()).collect();
    let lx: Vec<f64> = all.iter().map(|p| p.0.log10()).collect();
    let ly: Vec<f64> = all.iter().map(|p| p.1.max(1e-4).log10()).collect();
    let (x0, x1) = (
        lx.iter().copied().fold(f64::INFINITY, f64::min).floor(),
        lx.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let (y0, y1) = (
        ly.iter().copied().fold(f64::INFINITY, f64::min).floor(),
        ly.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let px = |v: f64| l + (v - x0) / (x1 - x0).max(1e-9) * pw;
    let py = |v: f64| t + ph - (v - y0) / (y1 - y0).max(1e-9) * ph;
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    s.push_str(&format!(
        r#"<text x="{}" y="22" text-anchor="middle" font-size="14">{title}</text>"#,
        w / 2.0
    ));
    s.push_str(&format!(
        r#"<rect x="{l}" y="{t}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
    ));
    let mut e = x0;
    while e <= x1 + 1e-9 {
        let x = px(e);
        s.push_str(&format!(r##"<line x1="{x:.1}" y1="{t}" x2="{x:.1}" y2="{}" stroke="#ddd"/><text x="{x:.1}" y="{}" text-anchor="middle">{}</text>"##, t + ph, t + ph + 16.0, 10f64.powf(e)));
        e += 1.0;
    }
    let mut e = y0;
    while e <= y1 + 1e-9 {
        let y = py(e);
        s.push_str(&format!(r##"<line x1="{l}" y1="{y:.1}" x2="{}" y2="{y:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{} s</text>"##, l + pw, l - 4.0, y + 4.0, 10f64.powf(e)));
        e += 1.0;
    }
    for (k, (label, pts)) in series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let coords: Vec<String> = pts
            .iter()
            .map(|p| format!("{:.1},{:.1}", px(p.0.log10()), py(p.1.max(1e-4).log10())))
            .collect();
        s.push_str(&format!(
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="2"/>"#,
            coords.join(" ")
        ));
        for p in pts {
            s.push_str(&format!(
                r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{c}"/>"#,
                px(p.0.log10()),
                py(p.1.max(1e-4).log10())
            ));
        }
        s.push_str(&format!(r#"<rect x="{}" y="{}" width="12" height="12" fill="{c}"/><text x="{}" y="{}">{label}</text>"#, l + 10.0, t + 10.0 + 18.0 * k as f64, l + 26.0, t + 20.0 + 18.0 * k as f64));
    }
    if let Some((_, pts)) = series.first()
        && let Some(&(xm, ym)) = pts.last()
    {
        let c = ym / (xm * xm.ln());
        let guide: Vec<String> = (0..=40)
            .filter_map(|k| {
                let v = x0 + (x1 - x0) * f64::from(k) / 40.0;
                let n = 10f64.powf(v);
                let y = py((c * n * n.ln().max(1e-9)).max(1e-9).log10());
                (y >= t && y <= t + ph).then(|| format!("{:.1},{y:.1}", px(v)))
            })
            .collect();
        s.push_str(&format!(r##"<polyline points="{}" fill="none" stroke="#555" stroke-dasharray="5,4"/><text x="{}" y="{}" fill="#555">n log n (dashed)</text>"##, guide.join(" "), l + 10.0, t + 20.0 + 18.0 * series.len() as f64));
    }
    s.push_str(&format!(
        r#"<text x="{}" y="{}" text-anchor="middle">{xlabel}</text></svg>"#,
        l + pw / 2.0,
        h - 8.0
    ));
    s
}
