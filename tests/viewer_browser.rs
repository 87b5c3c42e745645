//! The replay page in a real headless Chromium: it loads from `file://` without script
//! errors, seeks to the end (`#t=end`), and its `#summary` figures, which the page rebuilds
//! from the trace's events, equal the `RunReport` of the same run; a screenshot is saved under
//! `target/frta-view-test/` and is not blank.
//!
//! Chromium is found as `$FRTA_CHROMIUM`, `chromium` or `chromium-browser`; without it the
//! test says so and passes, unless `FRTA_REQUIRE_BROWSER=1` (set by `.ci/run`, which installs
//! Debian's `chromium`). Every browser process started is in its own process group, which a
//! guard kills and reaps on drop (panics included); nothing is killed by name.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use frta::lab::trace::{Record, Tracer};
use frta::sim::{RunReport, Scenario, SimConfig, simulate};

/// How long one browser run may take.
const BROWSER_TIMEOUT: Duration = Duration::from_secs(90);

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("FRTA_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| [d.join("chromium"), d.join("chromium-browser")])
        .find(|p| p.is_file())
}

/// A browser process group: killed (the whole group, by its id) and reaped on drop.
struct Browser {
    child: Child,
}

impl Drop for Browser {
    fn drop(&mut self) {
        if matches!(self.child.try_wait(), Ok(None)) {
            let _ = Command::new("kill")
                .arg("-KILL")
                .arg(format!("-{}", self.child.id()))
                .status();
        }
        let _ = self.child.wait();
    }
}

/// Runs chromium headless on `url` with `extra` flags; returns stdout and stderr.
fn run_browser(exe: &Path, extra: &[&str], url: &str, profile: &Path) -> (String, String) {
    use std::os::unix::process::CommandExt;
    let mut cmd = Command::new(exe);
    cmd.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-extensions",
        "--disable-background-networking",
        "--hide-scrollbars",
        "--virtual-time-budget=5000",
        "--enable-logging=stderr",
        "--v=0",
    ])
    .arg(format!("--user-data-dir={}", profile.display()))
    .args(extra)
    .arg(url)
    .stdout(Stdio::piped())
    .stderr(Stdio::piped())
    .process_group(0);
    let child = cmd.spawn().expect("chromium starts");
    let mut browser = Browser { child };
    let mut out = browser.child.stdout.take().expect("stdout");
    let mut err = browser.child.stderr.take().expect("stderr");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut out, &mut s);
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut err, &mut s);
        s
    });
    let start = Instant::now();
    loop {
        if browser.child.try_wait().expect("waits").is_some() {
            break;
        }
        assert!(
            start.elapsed() < BROWSER_TIMEOUT,
            "chromium did not finish in {BROWSER_TIMEOUT:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    drop(browser);
    (
        reader.join().expect("stdout"),
        err_reader.join().expect("stderr"),
    )
}

fn attribute(dom: &str, name: &str) -> String {
    let at = dom.find("id=\"summary\"").expect("the page has #summary");
    let tag = &dom[dom[..at].rfind('<').expect("tag")..];
    let tag = &tag[..tag.find('>').expect("tag end")];
    let key = format!("{name}=\"");
    let from = tag
        .find(&key)
        .unwrap_or_else(|| panic!("#summary has no {name}: {tag}"))
        + key.len();
    tag[from..from + tag[from..].find('"').expect("quote")].to_owned()
}

fn traced(s: &Scenario, cfg: &SimConfig, algorithm: &str, seed: u64) -> (Vec<Record>, RunReport) {
    let alg = frta::alloc::by_name(algorithm).expect("known");
    let mut tracer = Tracer::new(s, cfg, alg.name(), seed, 0);
    let report = simulate(s, alg.as_ref(), cfg, seed, 0, &mut tracer).expect("runs");
    (tracer.finish(&report), report)
}

fn png_size(path: &Path) -> (u32, u32, u64) {
    let bytes = std::fs::read(path).expect("screenshot written");
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    let be = |o: usize| u32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    (be(16), be(20), bytes.len() as u64)
}

#[test]
fn the_page_replays_the_run_in_headless_chromium() {
    let Some(exe) = chromium() else {
        assert!(
            std::env::var("FRTA_REQUIRE_BROWSER").as_deref() != Ok("1"),
            "FRTA_REQUIRE_BROWSER=1 but no chromium found"
        );
        eprintln!("skipped: no chromium (set FRTA_CHROMIUM or install Debian's chromium)");
        return;
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/frta-view-test");
    std::fs::create_dir_all(&dir).expect("target folder");
    let profile = dir.join("profile");
    let cases = [
        (1, SimConfig::static_scenario(), "FRTA", None, 3u64),
        (4, SimConfig::dynamic_scenario(), "FRTA", Some("SAL"), 5),
    ];
    for (instance, cfg, algorithm, compare, seed) in cases {
        let s = Scenario::paper_instance(instance).expect("shipped");
        let (trace, report) = traced(&s, &cfg, algorithm, seed);
        let mut traces = vec![trace];
        if let Some(other) = compare {
            traces.push(traced(&s, &cfg, other, seed).0);
        }
        let views: Vec<&[Record]> = traces.iter().map(Vec::as_slice).collect();
        let html = frta::lab::viewer::page(&views).expect("page");
        let page = dir.join(format!("instance{instance}.html"));
        std::fs::write(&page, html).expect("written");
        let url = format!("file://{}#t=end", page.display());
        let (dom, log) = run_browser(&exe, &["--dump-dom"], &url, &profile);
        assert!(
            !log.contains("Uncaught"),
            "script error in the console:\n{log}"
        );
        assert_eq!(
            attribute(&dom, "data-errors"),
            "0",
            "{}",
            attribute(&dom, "data-errors")
        );
        assert_eq!(attribute(&dom, "data-tick"), report.ticks.to_string());
        let pct: f64 = attribute(&dom, "data-completed-pct")
            .parse()
            .expect("number");
        assert!(
            (pct - report.completed_pct).abs() < 1e-6,
            "completed {pct} vs {}",
            report.completed_pct
        );
        assert_eq!(
            attribute(&dom, "data-messages"),
            report.messages.to_string()
        );
        let reward: f64 = attribute(&dom, "data-reward-sum").parse().expect("number");
        assert!(
            (reward - report.reward_sum).abs() < 1e-6,
            "reward {reward} vs {}",
            report.reward_sum
        );
        let painted: u64 = attribute(&dom, "data-painted").parse().expect("number");
        assert!(
            painted > 500,
            "the world canvas is nearly empty: {painted} painted samples"
        );
        // A screenshot, compared with one of a blank page of the same size.
        let shot = dir.join(format!("instance{instance}.png"));
        let _ = std::fs::remove_file(&shot);
        let size = "--window-size=1400,900";
        run_browser(
            &exe,
            &[size, &format!("--screenshot={}", shot.display())],
            &url,
            &profile,
        );
        let blank = dir.join("blank.png");
        run_browser(
            &exe,
            &[size, &format!("--screenshot={}", blank.display())],
            "about:blank",
            &profile,
        );
        let (w, h, bytes) = png_size(&shot);
        let (_, _, blank_bytes) = png_size(&blank);
        assert_eq!((w, h), (1400, 900));
        assert!(
            bytes > 5 * blank_bytes,
            "screenshot {bytes} bytes, a blank page {blank_bytes}"
        );
    }
}
