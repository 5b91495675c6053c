//! `apf demo --out DIR` writes `DIR/index.html`: one self-contained page, checked as text and
//! in a real headless browser (Chromium: `$CHROMIUM`, else `chromium` on the PATH). Where no
//! browser is installed the browser half prints a loud SKIPPED line, unless
//! `APF_REQUIRE_BROWSER` is set (as `.ci/run` sets it), when it fails.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn demo_report() -> PathBuf {
    let dir = common::temp("report-html");
    let (code, stdout, stderr) = common::apf(&["demo", "--out", dir.to_str().expect("utf-8")]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    assert!(stdout.contains("index.html"), "{stdout}");
    dir
}

fn browser() -> Option<PathBuf> {
    let candidates = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .into_iter()
        .chain(["chromium", "chromium-browser"].map(PathBuf::from));
    for candidate in candidates {
        let found = Command::new(&candidate)
            .arg("--version")
            .output()
            .is_ok_and(|output| output.status.success());
        if found {
            return Some(candidate);
        }
    }
    assert!(
        std::env::var_os("APF_REQUIRE_BROWSER").is_none(),
        "APF_REQUIRE_BROWSER is set but no Chromium was found ($CHROMIUM, chromium)"
    );
    eprintln!(
        "SKIPPED: no headless Chromium ($CHROMIUM, chromium): index.html not opened in a browser"
    );
    None
}

fn headless(browser: &Path, args: &[&str], page: &Path) -> std::process::Output {
    let profile = common::temp("chromium-profile");
    Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            &format!("--user-data-dir={}", profile.display()),
        ])
        .args(args)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("chromium runs")
}

#[test]
fn the_demo_report_is_one_self_contained_page_that_a_browser_shows() {
    let dir = demo_report();
    let page = dir.join("index.html");
    let html = std::fs::read_to_string(&page).expect("index.html is written");
    // Self-contained: every picture inline, no link or script to fetch anything.
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "links out"
    );
    assert!(
        !html.contains("<script") && !html.contains("<link"),
        "fetches"
    );
    let images = html.matches("<img ").count();
    assert_eq!(
        images,
        html.matches("src=\"data:image/png;base64,").count(),
        "every image inline"
    );
    let steps = html.matches("<h2 id=\"step-").count();
    assert!(steps >= 2, "{steps} steps");
    assert_eq!(
        images,
        1 + 2 * steps,
        "the timeline and two pictures a step"
    );

    let Some(browser) = browser() else { return };
    // The DOM as the browser built it: the elements a reader needs, per step.
    let dom = headless(&browser, &["--dump-dom"], &page);
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("<h1>apf run: cluttered-tower-of-colgate</h1>"),
        "{dom:.400}"
    );
    assert_eq!(dom.matches("<table class=\"hypotheses\">").count(), steps);
    // One MAP row a step, and no empty `| absent:` list after the graphs.
    assert_eq!(dom.matches("<td>MAP</td>").count(), steps, "{dom}");
    assert!(!dom.contains("| absent: </td>"), "{dom}");
    assert!(dom.contains("<table class=\"plan\">"));
    assert!(dom.contains("action: (pick-from-"), "the first action");
    assert!(dom.contains("goal in the ground truth: reached"));

    // The screenshot shows the pictures decoded: the table's grey and the height ramp's
    // colours cover a good part of the first screen.
    let shot = common::temp("index.png");
    let output = headless(
        &browser,
        &[
            &format!("--screenshot={}", shot.display()),
            "--window-size=1400,1000",
        ],
        &page,
    );
    assert!(
        shot.is_file(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let picture = image::open(&shot).expect("a PNG").to_rgb8();
    assert_eq!(picture.dimensions(), (1400, 1000));
    let grey = picture
        .pixels()
        .filter(|p| p.0 == apf::report::TABLE_COLOUR.0)
        .count();
    let tall = picture
        .pixels()
        .filter(|p| p.0 == apf::report::height_colour(0.06).0)
        .count();
    assert!(grey > 20_000, "the pictures' table grey: {grey} pixels");
    assert!(tall > 20, "a 6 cm block's colour: {tall} pixels");
    let _ = std::fs::remove_dir_all(&dir);
}
