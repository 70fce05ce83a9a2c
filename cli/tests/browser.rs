//! The datasheets in a real browser: headless Chromium lays out each one, and every
//! figure and every equation must be drawn where it stands, the equations as formulas (MathML
//! laid out: fractions stacked, subscripts below their base), with nothing on the console.
//!
//! Two runs per datasheet: one with a copy of the page that measures its elements and writes
//! their boxes into the DOM (`--dump-dom`), one that screenshots the page itself at its full
//! height (`--screenshot`). The layout depends on the width only, so the boxes of the first run
//! locate the pixels of the second. Chromium is `$CHROMIUM`, else `/usr/bin/chromium`, else
//! `chromium` on the `PATH` (Debian's `chromium` package; `.ci/run` installs it).

use flatarm::FlatRobot;
use flatarm_cli::report::{self, ReportOptions, SensitivityOptions};
use flatarm_cli::tape_robot::TapeRobot;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The page width of both runs, CSS pixels (the screenshot is at scale 1).
const WIDTH: u32 = 1100;
/// The console message the measuring script ends with.
const MARKER: &str = "flatarm-layout-done";

/// Measures every figure and equation and writes the boxes (document coordinates) and the
/// page's height into `data-layout` on `<body>`; logs `MARKER` when done.
const SCRIPT: &str = r##"<script>
(function () {
  const box = (e) => { const r = e.getBoundingClientRect();
    return { x: r.left + scrollX, y: r.top + scrollY, w: r.width, h: r.height }; };
  const figures = [...document.querySelectorAll("figure svg")].map(box);
  const equations = [...document.querySelectorAll("#equations td.rhs math")].map(box);
  // MathML laid out as mathematics: a fraction's numerator above its denominator, a
  // subscript lower than its base and to its right.
  let fractions = 0, stacked = 0, subscripts = 0, lowered = 0;
  for (const f of document.querySelectorAll("#equations mfrac")) {
    fractions++;
    const [a, b] = [f.children[0], f.children[1]].map((e) => e.getBoundingClientRect());
    if (a.bottom <= b.top + 1 && a.width > 0 && b.width > 0) stacked++;
  }
  for (const s of document.querySelectorAll("#equations msub")) {
    subscripts++;
    const [a, b] = [s.children[0], s.children[1]].map((e) => e.getBoundingClientRect());
    if (b.bottom > a.bottom + 1 && b.left >= a.right - 1) lowered++;
  }
  document.body.setAttribute("data-layout", JSON.stringify({
    height: document.documentElement.scrollHeight, figures, equations,
    fractions, stacked, subscripts, lowered }));
  console.log("flatarm-layout-done");
})();
</script>"##;

/// The browser to run, if there is one. CI (`CI` set, as `.ci/run` runs) must have it: there
/// `.ci/run` installs it, and a missing browser is a failure. Elsewhere (`cargo test --workspace`
/// on a machine with only a Rust toolchain) the test says loudly that it did not run.
fn chromium() -> Option<PathBuf> {
    let found = std::env::var_os("CHROMIUM")
        .map(PathBuf::from)
        .or_else(|| Some(PathBuf::from("/usr/bin/chromium")).filter(|p| p.exists()))
        .unwrap_or_else(|| PathBuf::from("chromium"));
    let ok = Command::new(&found)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    let missing = format!(
        "no Chromium at {}: install it (`apt-get install -y chromium`, as .ci/run does) or set \
         CHROMIUM to its path",
        found.display()
    );
    if ok {
        Some(found)
    } else if std::env::var_os("CI").is_some() {
        panic!("{missing}");
    } else {
        eprintln!("SKIPPED the browser test: {missing}");
        None
    }
}

/// Runs headless Chromium on `url` with `extra` arguments in a fresh profile, at most 60 s.
/// Returns stdout and the console messages from stderr.
fn run_chromium(
    browser: &Path,
    profile: &Path,
    url: &str,
    extra: &[String],
) -> (String, Vec<String>) {
    let _ = std::fs::remove_dir_all(profile);
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(url)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    let mut stdout = child.stdout.take().expect("stdout");
    let mut stderr = child.stderr.take().expect("stderr");
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut s).map(|_| s)
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut s).map(|_| s)
    });
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait for chromium").is_some() {
            break;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("chromium did not finish {url} within 60 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = out.join().expect("stdout reader").unwrap_or_default();
    let err = err.join().expect("stderr reader").unwrap_or_default();
    let console = err
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    (out, console)
}

/// The `data-layout` JSON in a dumped DOM (HTML-escaped in the attribute).
fn layout_of(dom: &str) -> Value {
    let start = dom
        .find("data-layout=\"")
        .unwrap_or_else(|| panic!("the script wrote no layout: {}", &dom[..dom.len().min(400)]))
        + 13;
    let end = start + dom[start..].find('"').expect("end of the attribute");
    let json = dom[start..end]
        .replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&");
    serde_json::from_str(&json).expect("layout JSON")
}

/// A decoded screenshot: width, height and RGB(A) rows.
struct Shot {
    width: usize,
    height: usize,
    channels: usize,
    data: Vec<u8>,
}

fn decode(path: &Path) -> Shot {
    let file = std::fs::File::open(path).expect("screenshot");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("PNG header");
    let mut data = vec![0; reader.output_buffer_size().expect("PNG size")];
    let info = reader.next_frame(&mut data).expect("PNG data");
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let channels = info.color_type.samples();
    data.truncate(info.buffer_size());
    Shot {
        width: info.width as usize,
        height: info.height as usize,
        channels,
        data,
    }
}

impl Shot {
    /// The variance of the grey level inside `b` (document pixels), and the share of pixels in
    /// it that are not white.
    fn ink(&self, b: &Value) -> (f64, f64) {
        let get = |k: &str| b[k].as_f64().expect("box field");
        let x0 = get("x").max(0.0) as usize;
        let y0 = get("y").max(0.0) as usize;
        let x1 = ((get("x") + get("w")) as usize).min(self.width);
        let y1 = ((get("y") + get("h")) as usize).min(self.height);
        let (mut n, mut sum, mut sq, mut inked) = (0.0, 0.0, 0.0, 0.0);
        for y in y0..y1 {
            for x in x0..x1 {
                let i = (y * self.width + x) * self.channels;
                let g = self.data[i..i + 3].iter().map(|&c| c as f64).sum::<f64>() / 3.0;
                n += 1.0;
                sum += g;
                sq += g * g;
                if g < 235.0 {
                    inked += 1.0;
                }
            }
        }
        if n == 0.0 {
            return (0.0, 0.0);
        }
        let mean = sum / n;
        (sq / n - mean * mean, inked / n)
    }
}

/// Renders `html` in Chromium and checks its figures and equations.
fn check_in_browser(browser: &Path, html: &Path, figures: usize, equations: usize) {
    let dir = html.parent().expect("folder");
    let measured = dir.join("measured.html");
    let page = std::fs::read_to_string(html).expect("datasheet");
    assert!(
        !page.contains("<script"),
        "the datasheet itself has no script"
    );
    std::fs::write(
        &measured,
        page.replace("</body>", &format!("{SCRIPT}</body>")),
    )
    .expect("write the measured copy");
    let size = |h: u64| format!("--window-size={WIDTH},{h}");
    let url = |p: &Path| format!("file://{}", p.display());

    let (dom, console) = run_chromium(
        browser,
        &dir.join("profile-dom"),
        &url(&measured),
        &["--dump-dom".into(), size(800)],
    );
    let layout = layout_of(&dom);
    let others: Vec<&String> = console.iter().filter(|l| !l.contains(MARKER)).collect();
    assert!(
        console.iter().any(|l| l.contains(MARKER)),
        "the console was not captured: {console:?}"
    );
    assert!(
        others.is_empty(),
        "{}: console messages {others:?}",
        html.display()
    );

    let height = layout["height"].as_u64().expect("page height");
    let figs = layout["figures"].as_array().expect("figure boxes");
    let eqs = layout["equations"].as_array().expect("equation boxes");
    assert_eq!(figs.len(), figures, "{}: figures laid out", html.display());
    assert_eq!(
        eqs.len(),
        equations,
        "{}: equations laid out",
        html.display()
    );
    let count = |k: &str| layout[k].as_u64().expect("count");
    assert!(
        count("fractions") > 0 && count("subscripts") > 0,
        "{layout}"
    );
    assert_eq!(
        count("stacked"),
        count("fractions"),
        "every fraction stacked: {layout}"
    );
    assert_eq!(
        count("lowered"),
        count("subscripts"),
        "every subscript lowered: {layout}"
    );

    let png = dir.join("screenshot.png");
    let (_, console) = run_chromium(
        browser,
        &dir.join("profile-shot"),
        &url(html),
        &[format!("--screenshot={}", png.display()), size(height)],
    );
    assert!(
        console.is_empty(),
        "{}: console messages {console:?}",
        html.display()
    );
    let shot = decode(&png);
    assert_eq!((shot.width, shot.height), (WIDTH as usize, height as usize));
    for (what, boxes, min_ink) in [("figure", figs, 0.01), ("equation", eqs, 0.02)] {
        for (i, b) in boxes.iter().enumerate() {
            assert!(
                b["w"].as_f64() > Some(4.0) && b["h"].as_f64() > Some(8.0),
                "{what} {} has no size: {b}",
                i + 1
            );
            let (variance, ink) = shot.ink(b);
            assert!(
                variance > 50.0 && ink > min_ink,
                "{}: {what} {} is blank in the screenshot (variance {variance:.1}, ink {ink:.4}) at {b}",
                html.display(),
                i + 1
            );
        }
    }
}

#[test]
fn every_figure_and_equation_renders_in_chromium() {
    let Some(browser) = chromium() else {
        return;
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("browser");
    let _ = std::fs::remove_dir_all(&out);
    // Small sensitivity grids: the figures are drawn all the same.
    let options = ReportOptions {
        recommend: false,
        race: false,
        sensitivity: Some(SensitivityOptions {
            curve_errors: vec![-0.1, 0.0, 0.1],
            map_errors: vec![-0.1, 0.1],
            ..SensitivityOptions::default()
        }),
    };
    for file in ["robots/2dof.yaml", "robots/3dof_two_springs.yaml"] {
        let robot = TapeRobot::load(&root.join(file), file).unwrap_or_else(|e| panic!("{e}"));
        let motion = report::motion_of(&robot.model().robot, &robot, 1.0).unwrap();
        let scenarios = report::default_scenarios(robot.spec().passive_count());
        let rep = report::report_with(&robot, robot.model(), &motion, &scenarios, &options, &out)
            .unwrap_or_else(|e| panic!("{e}"));
        let equations = flatarm_cli::render::check::equations(robot.model()).len();
        check_in_browser(&browser, &rep.html, rep.svgs.len(), equations);
    }
}
