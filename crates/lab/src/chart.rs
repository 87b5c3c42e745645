//! The SVG charts of the paper's figures and of the studies, one home for their colours, axes
//! and legends: grouped bars (the paper's Figures 4-7), panels of lines (the robustness
//! study) and log-log lines (the scaling study).

use std::fmt::Write as _;

use frta_sim::Stat;

/// The colours of a chart's series, in order.
/// Tableau 10, the order of the paper's figures (FCFS, SAL, LAL, FIA, IFIS, FRTA, ...), then
/// two more so that the comparison's eleven contenders have a colour each.
pub const COLOURS: [&str; 12] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#9c755f",
    "#ff9da7", "#bab0ac", "#17becf", "#1a1a1a",
];

/// The layout of a figure, in pixels.
struct Layout {
    /// Panel width and height.
    pw: f64,
    ph: f64,
    left: f64,
    top: f64,
    /// The y axis' top value (its log10 on a log axis).
    ymax: f64,
    /// Whether the y axis is logarithmic (base 10; values below 1 at its foot).
    log: bool,
}

impl Layout {
    /// The height above the axis' foot of value `v`.
    fn height(&self, v: f64) -> f64 {
        let frac = if self.log {
            v.max(1.0).log10() / self.ymax
        } else {
            v / self.ymax
        };
        self.ph * frac.max(0.0)
    }
}

/// One series of a chart: its legend label and its points `(x, y)`.
pub type Series = (String, Vec<(f64, f64)>);

/// A log-log plot of several series, with an `n log n` guide through the last point of the
/// first series.
///
/// ```
/// let svg = frta_lab::chart::log_log(
///     "wall time",
///     "tasks (log scale)",
///     &[("FRTA".to_owned(), vec![(100.0, 0.01), (1_000.0, 0.2), (10_000.0, 4.0)])],
/// );
/// assert!(svg.starts_with("<svg") && svg.ends_with("</svg>") && svg.contains("FRTA"));
/// ```
#[must_use]
pub fn log_log(title: &str, xlabel: &str, series: &[Series]) -> String {
    let (w, h, l, t, pw, ph) = (680.0, 440.0, 70.0, 40.0, 560.0, 320.0);
    let (title, xlabel) = (xml(title), xml(xlabel));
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
        let label = xml(label);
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

/// One panel of [`line_panels`]: its title, and per series its value at each point (`None`: no
/// value there).
#[derive(Debug, Clone, PartialEq)]
pub struct LinePanel<'a> {
    /// The panel's title.
    pub title: &'a str,
    /// `lines[series][point]`.
    pub lines: Vec<Vec<Option<f64>>>,
}

/// Panels side by side, each a line per entry of `series` over the points labelled `labels`
/// (evenly spaced), the y axis from 0 to 1.1 times the panel's largest value, one legend for
/// all (the robustness study's figures).
///
/// ```
/// use frta_lab::chart::{LinePanel, line_panels};
/// let panel = LinePanel { title: "completed %", lines: vec![vec![Some(90.0), Some(70.0)]] };
/// let svg = line_panels("against loss", &["0".into(), "0.2".into()], &["FRTA".into()], &[panel]);
/// assert_eq!(svg.matches("<polyline").count(), 1);
/// ```
#[must_use]
pub fn line_panels(
    title: &str,
    labels: &[String],
    series: &[String],
    panels: &[LinePanel<'_>],
) -> String {
    let (pw, ph, left, top) = (300.0, 200.0, 60.0, 50.0);
    let width = left + panels.len().max(1) as f64 * (pw + 40.0);
    let title = xml(title);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="330" font-family="sans-serif" font-size="11"><rect width="100%" height="100%" fill="white"/><text x="{:.0}" y="20" font-size="14" text-anchor="middle">{title}</text>"#,
        width / 2.0
    );
    for (pi, panel) in panels.iter().enumerate() {
        let x0 = left + pi as f64 * (pw + 40.0);
        let ymax = panel
            .lines
            .iter()
            .flatten()
            .flatten()
            .copied()
            .fold(1e-9_f64, f64::max)
            * 1.1;
        let _ = writeln!(
            s,
            r#"<rect x="{x0}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="black"/><text x="{:.0}" y="{:.0}" text-anchor="middle">{}</text><text x="{:.0}" y="{:.0}" text-anchor="end">{ymax:.0}</text><text x="{:.0}" y="{:.0}" text-anchor="end">0</text>"#,
            x0 + pw / 2.0,
            top - 6.0,
            xml(panel.title),
            x0 - 4.0,
            top + 10.0,
            x0 - 4.0,
            top + ph
        );
        let n = labels.len().max(2) - 1;
        for (k, label) in labels.iter().enumerate() {
            let x = x0 + pw * k as f64 / n as f64;
            let _ = writeln!(
                s,
                r#"<text x="{x:.1}" y="{:.0}" text-anchor="middle">{}</text>"#,
                top + ph + 14.0,
                xml(label)
            );
        }
        for (ai, values) in panel.lines.iter().enumerate() {
            let line: Vec<String> = values
                .iter()
                .enumerate()
                .filter_map(|(k, v)| {
                    let x = x0 + pw * k as f64 / n as f64;
                    v.map(|v| format!("{x:.1},{:.1}", top + ph - ph * v / ymax))
                })
                .collect();
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="2"/>"#,
                line.join(" "),
                COLOURS[ai % COLOURS.len()]
            );
        }
    }
    for (ai, a) in series.iter().enumerate() {
        let x = left + ai as f64 * 80.0;
        let _ = writeln!(
            s,
            r#"<rect x="{x}" y="300" width="10" height="10" fill="{}"/><text x="{:.0}" y="309">{}</text>"#,
            COLOURS[ai % COLOURS.len()],
            x + 14.0,
            xml(a)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// A chart of grouped bars, the layout of the paper's Figures 4-7: one panel per entry of
/// `panels` (titled "NAME scenario"), a group of bars per entry of `groups` in each, one bar per
/// entry of `series` in each group (coloured by [`COLOURS`], with a legend), each bar the mean
/// of `value(panel, group, series)` with an error bar of one standard deviation (`None`: no
/// bar). The y axis runs from 0 to a round value above the highest mean + sd.
///
/// ```
/// use frta_sim::Stat;
/// let st = |mean| Stat { mean, sd: 0.1, ci95: 0.0 };
/// let svg = frta_lab::chart::grouped_bars(
///     "completion",
///     &["static".into()],
///     &["instance1".into(), "instance2".into()],
///     &["SAL".into(), "FRTA".into()],
///     &|_, g, s| Some(st(1.0 + g as f64 + s as f64)),
/// );
/// assert_eq!(svg.matches("<rect x=").count(), 1 + 4 + 2); // frame, bars, legend
/// ```
#[must_use]
pub fn grouped_bars(
    title: &str,
    panels: &[String],
    groups: &[String],
    series: &[String],
    value: &dyn Fn(usize, usize, usize) -> Option<Stat>,
) -> String {
    bars(title, (panels, groups, series), value, false)
}

/// [`grouped_bars`] on a logarithmic y axis (base 10; a value below 1 is drawn at the axis'
/// foot): for counts that span decades, such as messages.
///
/// ```
/// use frta_sim::Stat;
/// let st = |mean| Stat { mean, sd: 0.0, ci95: 0.0 };
/// let svg = frta_lab::chart::grouped_bars_log(
///     "messages",
///     &["static".into()],
///     &["instance1".into()],
///     &["token".into(), "CBBA".into()],
///     &|_, _, s| Some(st(if s == 0 { 30.0 } else { 30_000.0 })),
/// );
/// assert!(svg.contains(">10000<") && svg.contains(">1<"));
/// ```
#[must_use]
pub fn grouped_bars_log(
    title: &str,
    panels: &[String],
    groups: &[String],
    series: &[String],
    value: &dyn Fn(usize, usize, usize) -> Option<Stat>,
) -> String {
    bars(title, (panels, groups, series), value, true)
}

fn bars(
    title: &str,
    (panels, groups, series): (&[String], &[String], &[String]),
    value: &dyn Fn(usize, usize, usize) -> Option<Stat>,
    log: bool,
) -> String {
    let ymax = (0..panels.len())
        .flat_map(|p| {
            (0..groups.len()).flat_map(move |g| (0..series.len()).map(move |s| (p, g, s)))
        })
        .filter_map(|(p, g, s)| value(p, g, s).map(|st| st.mean + st.sd))
        .fold(0.0_f64, f64::max)
        .max(1e-9);
    let l = Layout {
        pw: 520.0,
        ph: 320.0,
        left: 60.0,
        top: 50.0,
        ymax: if log {
            ymax.max(10.0).log10().ceil()
        } else {
            nice(ymax)
        },
        log,
    };
    let bottom = 60.0;
    let width = l.left + panels.len().max(1) as f64 * (l.pw + 30.0) + 20.0;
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
    for (pi, sc) in panels.iter().enumerate() {
        let x0 = l.left + pi as f64 * (l.pw + 30.0);
        panel_frame(&mut s, &l, x0, sc);
        let gw = l.pw / groups.len().max(1) as f64;
        for (ii, inst) in groups.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                x0 + ii as f64 * gw + gw / 2.0,
                l.top + l.ph + 16.0,
                xml(inst)
            );
            let gx = x0 + ii as f64 * gw + gw * 0.1;
            let bw = gw * 0.8 / series.len().max(1) as f64;
            for (ai, a) in series.iter().enumerate() {
                if let Some(st) = value(pi, ii, ai) {
                    let label = format!("{} {} {}", xml(inst), xml(sc), xml(a));
                    let colour = COLOURS[ai % COLOURS.len()];
                    bar(&mut s, &l, (gx + ai as f64 * bw, bw), colour, &label, st);
                }
            }
        }
    }
    legend(&mut s, &l, series);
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
    let ticks: Vec<f64> = if l.log {
        (0..=l.ymax as i32).map(|k| 10f64.powi(k)).collect()
    } else {
        (0..=5).map(|k| l.ymax * f64::from(k) / 5.0).collect()
    };
    for v in ticks {
        let y = y0 + ph - l.height(v);
        let _ = writeln!(
            s,
            r##"<line x1="{x0:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
            x0 + pw,
            x0 - 4.0,
            y + 4.0,
            if l.log {
                format!("{v:.0}")
            } else {
                fmt_tick(v)
            }
        );
    }
}

/// One bar at `bx` of width `bw`, with its error bar of one standard deviation.
fn bar(s: &mut String, l: &Layout, (bx, bw): (f64, f64), colour: &str, label: &str, st: Stat) {
    let (y0, ph) = (l.top, l.ph);
    let bh = l.height(st.mean);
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
    let (ylo, yhi) = (y0 + ph - l.height(lo), y0 + ph - l.height(hi));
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

/// `s` with XML's special characters escaped.
pub(crate) fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// One panel of [`scatter_grid`]: its title and its points `(series, x, y, marked)`.
pub type ScatterPanel = (String, Vec<(usize, f64, f64, bool)>);

/// Small panels in a grid of `columns`, each a scatter of points coloured by series on a log10
/// x axis and a linear y axis from 0 to `ymax`; a marked point is filled, the others hollow
/// (the comparison's frontiers: completion against messages, the frontier's points marked).
///
/// ```
/// let panel = ("instance1".to_owned(), vec![(0, 40.0, 80.0, true), (1, 4_000.0, 70.0, false)]);
/// let svg = frta_lab::chart::scatter_grid(
///     "frontier", ("messages", "completed %", 100.0), &["FRTA".into(), "CBBA".into()], &[panel], 4,
/// );
/// assert_eq!(svg.matches("<circle").count(), 2 + 2); // points, legend
/// ```
#[must_use]
pub fn scatter_grid(
    title: &str,
    (xlabel, ylabel, ymax): (&str, &str, f64),
    series: &[String],
    panels: &[ScatterPanel],
    columns: usize,
) -> String {
    let (pw, ph, gap, left, top) = (230.0, 170.0, 50.0, 60.0, 50.0);
    let cols = columns.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let width = left + cols as f64 * (pw + gap);
    let height = top + rows as f64 * (ph + gap + 10.0) + 40.0;
    let xs: Vec<f64> = panels
        .iter()
        .flat_map(|p| p.1.iter().map(|q| q.1.max(1.0).log10()))
        .collect();
    let x0 = xs
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .floor()
        .min(0.0);
    let x1 = xs.iter().copied().fold(1.0, f64::max).ceil();
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" font-family="sans-serif" font-size="10"><rect width="100%" height="100%" fill="white"/><text x="{:.0}" y="20" font-size="14" text-anchor="middle">{}</text>"#,
        width / 2.0,
        xml(title)
    );
    for (k, panel) in panels.iter().enumerate() {
        let at = (
            left + (k % cols) as f64 * (pw + gap),
            top + (k / cols) as f64 * (ph + gap + 10.0),
        );
        scatter_panel(&mut s, panel, at, (pw, ph), (x0, x1, ymax), series);
    }
    let ly = height - 20.0;
    let _ = write!(
        s,
        r#"<text x="{left}" y="{:.1}">x: {} (log scale); y: {}; filled: on the frontier</text>"#,
        ly - 14.0,
        xml(xlabel),
        xml(ylabel)
    );
    for (k, name) in series.iter().enumerate() {
        let lx = left + k as f64 * 95.0;
        let _ = write!(
            s,
            r#"<circle cx="{:.1}" cy="{:.1}" r="4" fill="{}"/><text x="{:.1}" y="{ly:.1}">{}</text>"#,
            lx + 4.0,
            ly - 4.0,
            COLOURS[k % COLOURS.len()],
            lx + 12.0,
            xml(name)
        );
    }
    s.push_str("</svg>\n");
    s
}

/// One panel of [`scatter_grid`] at `(px0, py0)` of size `(pw, ph)`, the log10 x axis from
/// `x0` to `x1` and the y axis up to `ymax`.
fn scatter_panel(
    s: &mut String,
    (name, points): &ScatterPanel,
    (px0, py0): (f64, f64),
    (pw, ph): (f64, f64),
    (x0, x1, ymax): (f64, f64, f64),
    series: &[String],
) {
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="11">{}</text><rect x="{px0:.1}" y="{py0:.1}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#,
        px0 + pw / 2.0,
        py0 - 5.0,
        xml(name)
    );
    let px = |x: f64| px0 + (x.max(1.0).log10() - x0) / (x1 - x0).max(1e-9) * pw;
    for e in (x0 as i32)..=(x1 as i32) {
        let x = px(10f64.powi(e));
        let _ = write!(
            s,
            r##"<line x1="{x:.1}" y1="{py0:.1}" x2="{x:.1}" y2="{:.1}" stroke="#eee"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{:.0}</text>"##,
            py0 + ph,
            py0 + ph + 12.0,
            10f64.powi(e)
        );
    }
    for f in [0.0, 0.5, 1.0] {
        let y = py0 + ph - f * ph;
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
            px0 - 3.0,
            y + 3.0,
            fmt_tick(f * ymax)
        );
    }
    for &(k, x, y, marked) in points {
        let (cx, cy) = (px(x), py0 + ph - (y / ymax.max(1e-9)).clamp(0.0, 1.0) * ph);
        let c = COLOURS[k % COLOURS.len()];
        let fill = if marked { c } else { "white" };
        let label = series.get(k).map_or("", String::as_str);
        let _ = write!(
            s,
            r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="4" fill="{fill}" stroke="{c}" stroke-width="1.5"><title>{}: {x:.0}, {y:.1}</title></circle>"#,
            xml(label)
        );
    }
}
