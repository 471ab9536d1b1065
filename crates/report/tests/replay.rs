//! The replay page as a user gets it: written from the CSV files of a run folder, small and
//! self-contained, and — rendered by headless Chromium and driven through its own slider and
//! keys — drawing each vehicle where the CSV puts it, and a run that left the course as
//! outside it.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

mod common;
use common::{chromium, chromium_available};

use multiaxle_report::replay::{read_timeseries_csv, replay_html, ReplayRun};
use multiaxle_report::run_outputs::{lane_half_width_m, run_files};
use multiaxle_scenario::Scenario;
use multiaxle_sim::run::{
    run, run_both, ControllerKind, FailureKind, Outcome, RunOptions, RunResult, TimeSeries,
};
use multiaxle_vehicle::Vehicle;

/// Zoom of the page's main view \[px/m\] (replay.js `SCALE`).
const SCALE_PX_PER_M: f64 = 14.0;

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("multiaxle-replay-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A written replay: its page, the time series read back from the CSV files, the scenario.
struct Replay {
    page: PathBuf,
    html: String,
    series: Vec<TimeSeries>,
    results: Vec<RunResult>,
    scenario: Scenario,
}

/// Writes the runs' CSV files as `simulate` does, reads them back and builds the page from
/// what was read (the path `multiaxle replay` takes).
fn replay_of(name: &str, sc: Scenario, results: Vec<(&'static str, RunResult)>) -> Replay {
    let dir = temp(name);
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let mut series = Vec::new();
    for (label, r) in &results {
        let mut files = Vec::new();
        for (name, text) in run_files(r, label) {
            let path = dir.join(name);
            multiaxle_output::write_atomic(&path, text.as_bytes()).unwrap();
            files.push(path);
        }
        series.push(read_timeseries_csv(&files[0]).unwrap());
    }
    let stopped: Vec<Option<(f64, String)>> = results
        .iter()
        .map(|(_, r)| {
            r.summary
                .outcome
                .stopped_at()
                .map(|(t, why)| (t, why.to_string()))
        })
        .collect();
    let runs: Vec<ReplayRun> = results
        .iter()
        .enumerate()
        .map(|(i, (label, r))| ReplayRun {
            label,
            timeseries: &series[i],
            stopped: stopped[i].as_ref().map(|(t, s)| (*t, s.as_str())),
            cones_hit: &r.summary.cones_hit,
        })
        .collect();
    let html = replay_html(name, &runs, &v, Some(&sc)).unwrap();
    let page = dir.join("replay.html");
    std::fs::write(&page, &html).unwrap();
    Replay {
        page,
        html,
        series,
        results: results.into_iter().map(|(_, r)| r).collect(),
        scenario: sc,
    }
}

/// The Fig. 11 lane change, both drives.
fn dlc() -> &'static Replay {
    static R: OnceLock<Replay> = OnceLock::new();
    R.get_or_init(|| {
        let sc = Scenario::from_file(&scenarios().join("dlc-80kmh-mu04.toml")).unwrap();
        let v = Vehicle::builtin("paper-8x8").unwrap();
        let (e, m, _) = run_both(&sc, &v, &RunOptions::default(), &mut |_| {}).unwrap();
        replay_of("dlc", sc, vec![("edrive", e), ("mdrive", m)])
    })
}

/// The same lane change with the pure-pursuit driver and the M-drive: it leaves the course.
fn off_course() -> &'static Replay {
    static R: OnceLock<Replay> = OnceLock::new();
    R.get_or_init(|| {
        let dir = temp("pp-scenario");
        let text = std::fs::read_to_string(scenarios().join("dlc-80kmh-mu04.toml")).unwrap();
        let file = dir.join("dlc-pure-pursuit.toml");
        std::fs::write(&file, format!("{text}\n[driver]\nlaw = \"pure_pursuit\"\n")).unwrap();
        let sc = Scenario::from_file(&file).unwrap();
        let v = Vehicle::builtin("paper-8x8").unwrap();
        let m = run(&sc, &v, ControllerKind::Mdrive, &RunOptions::default()).unwrap();
        replay_of("pure-pursuit", sc, vec![("mdrive", m)])
    })
}

#[test]
fn dlc_replay_is_small_self_contained_and_deterministic() {
    let r = dlc();
    assert!(
        r.html.len() <= 2_000_000,
        "replay is {} bytes, over 2 MB",
        r.html.len()
    );
    assert!(
        r.html.contains("\"decimation\":1,"),
        "samples were dropped although the page fits"
    );
    assert_eq!(r.html.matches("<script").count(), 1, "one inline script");
    for banned in [
        "<script src",
        "<link",
        "@import",
        "url(http",
        "src=\"",
        "fetch(",
        "XMLHttpRequest",
        "https://",
    ] {
        assert!(!r.html.contains(banned), "replay contains {banned}");
    }
    // The only http:// is the SVG namespace name, which is never fetched.
    assert_eq!(
        r.html.matches("http://").count(),
        r.html.matches("http://www.w3.org/2000/svg").count()
    );
    // Same input, same bytes.
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let runs: Vec<ReplayRun> = r
        .series
        .iter()
        .zip(&r.results)
        .zip(["edrive", "mdrive"])
        .map(|((ts, res), label)| ReplayRun {
            label,
            timeseries: ts,
            stopped: res.summary.outcome.stopped_at(),
            cones_hit: &res.summary.cones_hit,
        })
        .collect();
    assert_eq!(
        replay_html("dlc", &runs, &v, Some(&r.scenario)).unwrap(),
        r.html
    );
}

#[test]
fn bad_inputs_are_errors_that_say_what_is_wrong() {
    let dir = temp("bad");
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let missing = dir.join("timeseries.csv");
    let e = read_timeseries_csv(&missing).unwrap_err();
    assert!(e.contains("timeseries.csv"), "{e}");
    std::fs::write(&missing, "t_s,x_m,y_m\n0,1,2\n0.01,1\n").unwrap();
    let e = read_timeseries_csv(&missing).unwrap_err();
    assert!(
        e.contains("timeseries.csv") && e.contains("line 3") && e.contains("ragged"),
        "{e}"
    );
    std::fs::write(&missing, "t_s,x_m,y_m\n0,1,2\n").unwrap();
    let ts = read_timeseries_csv(&missing).unwrap();
    let run = ReplayRun {
        label: "edrive",
        timeseries: &ts,
        stopped: None,
        cones_hit: &[],
    };
    let e = replay_html("x", &[run], &v, None).unwrap_err();
    assert!(e.contains("edrive") && e.contains("psi_rad"), "{e}");
}

/// The page's DOM after it loaded `fragment` (e.g. `t=5.5`), checked free of script errors.
fn dom_at(page: &Path, fragment: &str) -> String {
    let url = format!(
        "file://{}#{fragment}",
        page.canonicalize().unwrap().display()
    );
    let out = chromium(&["--dump-dom".into(), url]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // Console messages (console.log/error, uncaught exceptions) are logged as CONSOLE lines.
    assert!(
        !stderr
            .lines()
            .any(|l| l.contains("CONSOLE") || l.contains("Uncaught")),
        "console output:\n{stderr}"
    );
    let dom = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        dom.contains("id=\"errors\"></div>"),
        "the page reported errors: {dom:.2000}"
    );
    dom
}

/// Attribute `name` of the element with id `id`.
fn attr(dom: &str, id: &str, name: &str) -> String {
    let start = dom
        .find(&format!("id=\"{id}\""))
        .unwrap_or_else(|| panic!("no element {id}"));
    let tag = &dom[start..start + dom[start..].find('>').unwrap()];
    let key = format!("{name}=\"");
    let from = tag
        .find(&key)
        .unwrap_or_else(|| panic!("{id} has no {name}"))
        + key.len();
    tag[from..from + tag[from..].find('"').unwrap()].to_string()
}

fn text_of(dom: &str, id: &str) -> String {
    let start = dom.find(&format!("id=\"{id}\"")).unwrap();
    let from = start + dom[start..].find('>').unwrap() + 1;
    dom[from..from + dom[from..].find('<').unwrap()].to_string()
}

/// A screen transform [a b c d e f]: screen = (a·x + c·y + e, b·x + d·y + f) in px.
fn ctm(dom: &str, id: &str) -> [f64; 6] {
    let v: Vec<f64> = attr(dom, id, "data-ctm")
        .split(' ')
        .map(|s| s.parse().unwrap())
        .collect();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// The recorded (x, y, ψ) of the row at time `t` \[s\].
fn pose_at(ts: &TimeSeries, t: f64) -> (f64, f64, f64) {
    let c = |n: &str| ts.columns.iter().position(|c| c == n).unwrap();
    let row = ts
        .rows
        .iter()
        .find(|r| (r[c("t_s")] - t).abs() < 1e-9)
        .unwrap_or_else(|| panic!("no sample at t = {t}"));
    (row[c("x_m")], row[c("y_m")], row[c("psi_rad")])
}

/// Checks that vehicle `n` is drawn at the recorded pose at `t`: the browser's own transform
/// of the drawn vehicle against the world transform applied to the CSV's position (within a
/// pixel), and the drawn heading against ψ (the body's far end within a pixel).
fn assert_drawn_at(dom: &str, ts: &TimeSeries, n: usize, t: f64) {
    let (x, y, psi) = pose_at(ts, t);
    let w = ctm(dom, "world");
    let v = ctm(dom, &format!("veh{n}"));
    let (ex, ey) = (w[0] * x + w[2] * y + w[4], w[1] * x + w[3] * y + w[5]);
    assert!(
        (v[4] - ex).abs() < 1.0 && (v[5] - ey).abs() < 1.0,
        "veh{n} at t = {t}: drawn at ({}, {}) px, the CSV says ({ex}, {ey}) px",
        v[4],
        v[5]
    );
    assert!(
        (0.0..1000.0).contains(&v[4]) && (0.0..450.0).contains(&v[5]),
        "veh{n} off screen"
    );
    // y is flipped on screen: a = s·cos ψ, b = −s·sin ψ.
    let drawn = (-v[1]).atan2(v[0]);
    let d = (drawn - psi + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    let half_length_m = 8.0;
    assert!(
        d.abs() * half_length_m * SCALE_PX_PER_M < 1.0,
        "veh{n} at t = {t}: heading drawn {drawn} rad, the CSV says {psi} rad"
    );
}

/// The value of column `name` in the row at time `t` \[s\].
fn value_at(ts: &TimeSeries, name: &str, t: f64) -> f64 {
    let c = |n: &str| {
        ts.columns
            .iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("no column {n}"))
    };
    let row = ts
        .rows
        .iter()
        .find(|r| (r[c("t_s")] - t).abs() < 1e-9)
        .unwrap_or_else(|| panic!("no sample at t = {t}"));
    row[c(name)]
}

/// `rgb(r,g,b)` as numbers.
fn rgb(fill: &str) -> [f64; 3] {
    let inner = fill
        .strip_prefix("rgb(")
        .and_then(|f| f.strip_suffix(')'))
        .unwrap_or_else(|| panic!("fill {fill}"));
    let v: Vec<f64> = inner
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    [v[0], v[1], v[2]]
}

/// Checks that the world is drawn with y up (not mirrored): the screen transform is a
/// uniform scale s > 0 with y flipped, [s, 0, 0, −s, …].
fn assert_y_up(dom: &str) {
    let w = ctm(dom, "world");
    assert!(
        w[0] > 0.0
            && w[1].abs() < 1e-6 * w[0]
            && w[2].abs() < 1e-6 * w[0]
            && (w[3] + w[0]).abs() < 1e-6 * w[0],
        "world transform {w:?} is not [s, 0, 0, -s, ...] with s > 0"
    );
}

/// Checks every wheel of vehicle `n` at `t` against the CSV: a left wheel (`<axle>l`) on the
/// body's left (+y) in screen terms and a right one on its right, the fill red for a braking
/// and green for a driving torque, the drawn heading ψ + steer angle (within a pixel at 1 m).
fn assert_wheels_drawn(dom: &str, ts: &TimeSeries, n: usize, t: f64, axles: usize) {
    let (_, _, psi) = pose_at(ts, t);
    let w = ctm(dom, "world");
    let v = ctm(dom, &format!("veh{n}"));
    let s = w[0];
    let body_heading = (-v[1]).atan2(v[0]);
    let angle = |a: f64| {
        (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    for axle in 1..=axles {
        for side in ["l", "r"] {
            let label = format!("{axle}{side}");
            let id = format!("veh{n}-{label}");
            let c = ctm(dom, &id);
            // Screen offset from the body centre, back to world metres (y up) and into the
            // body frame by the drawn heading.
            let (wx, wy) = ((c[4] - v[4]) / s, -(c[5] - v[5]) / s);
            let by = -body_heading.sin() * wx + body_heading.cos() * wy;
            if side == "l" {
                assert!(
                    by > 0.5,
                    "{id} at t = {t}: drawn at body y = {by} m, not on the left"
                );
            } else {
                assert!(
                    by < -0.5,
                    "{id} at t = {t}: drawn at body y = {by} m, not on the right"
                );
            }
            let tq = value_at(ts, &format!("torque_nm_{label}"), t);
            let fill = attr(dom, &format!("{id}-tyre"), "fill");
            let [red, green, _] = rgb(&fill);
            if tq < 0.0 {
                assert!(
                    red > green,
                    "{id} at t = {t}: torque {tq} N·m (brake) drawn {fill}"
                );
            } else if tq > 0.0 {
                assert!(
                    green > red,
                    "{id} at t = {t}: torque {tq} N·m (drive) drawn {fill}"
                );
            }
            let steer = value_at(ts, &format!("steer_rad_{label}"), t);
            let drawn = (-c[1]).atan2(c[0]);
            let d = angle(drawn - psi - steer);
            assert!(
                d.abs() * SCALE_PX_PER_M < 1.0,
                "{id} at t = {t}: heading drawn {drawn} rad, the CSV says ψ + δ = {} rad",
                psi + steer
            );
            // The steer angle alone, relative to the drawn body, to the page's precision
            // (10⁻⁴ rad): a mirrored steer angle of a degree is far less than a pixel above.
            let rel = angle(drawn - body_heading - steer);
            assert!(
                rel.abs() < 2e-3,
                "{id} at t = {t}: steer drawn {} rad from the body, the CSV says {steer} rad",
                angle(drawn - body_heading)
            );
        }
    }
}

#[test]
fn chromium_draws_the_wheels_on_their_sides_not_mirrored() {
    if !chromium_available("the replay browser tests") {
        return;
    }
    let r = dlc();
    let e = &r.series[0];
    let t = 7.0;
    // The premise: the E-drive turns right here with a left-turning yaw moment, so its left
    // wheels brake and its right wheels drive.
    assert!(
        value_at(e, "yaw_rate_radps", t) < 0.0,
        "turns right at {t} s"
    );
    assert!(value_at(e, "mz_nm", t) > 0.0, "M_z > 0 at {t} s");
    assert!(value_at(e, "torque_nm_1l", t) < 0.0 && value_at(e, "torque_nm_1r", t) > 0.0);
    let dom = dom_at(&r.page, &format!("t={t}"));
    assert_y_up(&dom);
    let axles = Vehicle::builtin("paper-8x8").unwrap().axles.len();
    for n in 0..2 {
        assert_drawn_at(&dom, &r.series[n], n, t);
        assert_wheels_drawn(&dom, &r.series[n], n, t, axles);
    }
    // The first run is drawn on top of the ghost (later in the document).
    assert!(dom.find("id=\"veh1\"").unwrap() < dom.find("id=\"veh0\"").unwrap());
}

/// `ts` as a CSV file (Rust's own number format, `NaN` for a non-finite value), read back.
fn through_csv(ts: &TimeSeries, name: &str) -> TimeSeries {
    let dir = temp(name);
    let mut text = ts.columns.join(",");
    text.push('\n');
    for row in &ts.rows {
        let fields: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
        text.push_str(&fields.join(","));
        text.push('\n');
    }
    let file = dir.join("timeseries.csv");
    std::fs::write(&file, text).unwrap();
    read_timeseries_csv(&file).unwrap()
}

#[test]
fn chromium_hides_a_vehicle_without_data_and_follows_the_one_with_data() {
    if !chromium_available("the replay browser tests") {
        return;
    }
    let r = dlc();
    // The E-drive with non-finite poses at 5.50–5.52 s and ended at 8 s; the M-drive whole.
    let mut e = r.series[0].clone();
    let col = |n: &str| e.columns.iter().position(|c| c == n).unwrap();
    let (ct, cx, cy, cpsi) = (col("t_s"), col("x_m"), col("y_m"), col("psi_rad"));
    let (cfx, cfy) = (col("fx_n_1l"), col("fy_n_1l"));
    e.rows.retain(|row| row[ct] <= 8.0 + 1e-9);
    for row in &mut e.rows {
        if (5.5 - 1e-9..=5.52 + 1e-9).contains(&row[ct]) {
            row[cx] = f64::NAN;
            row[cy] = f64::NAN;
            row[cpsi] = f64::NAN;
        }
        // No tire force on wheel 1l at 6 s: no arrow, so no arrowhead either.
        if (row[ct] - 6.0).abs() < 1e-9 {
            row[cfx] = 0.0;
            row[cfy] = 0.0;
        }
    }
    let e = through_csv(&e, "nan");
    let m = &r.series[1];
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let runs = [
        ReplayRun {
            label: "edrive",
            timeseries: &e,
            stopped: Some((8.0, "cut short for the test")),
            cones_hit: &[],
        },
        ReplayRun {
            label: "mdrive",
            timeseries: m,
            stopped: None,
            cones_hit: &[],
        },
    ];
    let html = replay_html("nan", &runs, &v, Some(&r.scenario)).unwrap();
    assert!(
        html.contains(",null,null,null,"),
        "non-finite samples written as null"
    );
    let page = temp("nan-page").join("replay.html");
    std::fs::write(&page, &html).unwrap();
    let centred = |dom: &str, t: f64| {
        let (x, y, _) = pose_at(m, t);
        let w = ctm(dom, "world");
        let (sx, sy) = (w[0] * x + w[2] * y + w[4], w[1] * x + w[3] * y + w[5]);
        // The centre of the 1000 × 440 view, on screen.
        let view = ctm(dom, "view");
        let (mx, my) = (view[0] * 500.0 + view[4], view[3] * 220.0 + view[5]);
        assert!(
            (sx - mx).abs() < 1.0 && (sy - my).abs() < 1.0,
            "t = {t}: the view is not centred on the M-drive, drawn at ({sx}, {sy}) px"
        );
    };
    // Between two null samples and between a finite and a null one: hidden, "no data", the
    // view on the M-drive (not at the origin).
    for t in [5.51, 5.495] {
        let dom = dom_at(&page, &format!("t={t}"));
        assert_eq!(attr(&dom, "veh0", "data-nodata"), "1", "t = {t}");
        assert_eq!(attr(&dom, "veh0", "display"), "none", "t = {t}");
        let readouts = text_of(&dom, "readouts");
        assert!(readouts.contains("edrive    no data"), "{readouts}");
        assert!(!readouts.contains("NaN"), "{readouts}");
        assert_eq!(attr(&dom, "veh1", "data-nodata"), "0");
    }
    centred(&dom_at(&page, "t=5.51"), 5.51);
    // Back to data at 5.53 s: drawn again.
    let dom = dom_at(&page, "t=5.53");
    assert_eq!(attr(&dom, "veh0", "data-nodata"), "0");
    assert_drawn_at(&dom, &e, 0, 5.53);
    let dom = dom_at(&page, "t=6");
    assert_eq!(attr(&dom, "veh0-1l-force", "marker-end"), "none");
    assert_eq!(attr(&dom, "veh0-1r-force", "marker-end"), "url(#head)");
    // Stepping over the nulls of the E-drive lands on the M-drive's samples.
    let dom = dom_at(&page, "t=5.49&keys=ArrowRight");
    assert_eq!(attr(&dom, "view", "data-t"), "5.5");
    // After the E-drive ended: → steps on the M-drive's samples, and the view follows it.
    let dom = dom_at(&page, "t=9&keys=ArrowRight,ArrowRight");
    assert_eq!(attr(&dom, "view", "data-t"), "9.02");
    centred(&dom, 9.02);
    assert_drawn_at(&dom, m, 1, 9.02);
    let dom = dom_at(&page, "t=9&keys=ArrowLeft");
    assert_eq!(attr(&dom, "view", "data-t"), "8.99");
}

#[test]
fn chromium_draws_both_drives_where_the_csv_puts_them() {
    if !chromium_available("the replay browser tests") {
        return;
    }
    let r = dlc();
    // The slider's input event, as a user dragging it.
    let dom = dom_at(&r.page, "t=5.5");
    assert_eq!(attr(&dom, "view", "data-t"), "5.5");
    assert!(
        text_of(&dom, "time").starts_with("t = 5.50 s"),
        "{}",
        text_of(&dom, "time")
    );
    for n in 0..2 {
        assert_drawn_at(&dom, &r.series[n], n, 5.5);
    }
    assert!(text_of(&dom, "readouts").contains("mdrive"));
    // Two presses of → step two samples (0.01 s each) from there.
    let dom = dom_at(&r.page, "t=5.5&keys=ArrowRight,ArrowRight");
    assert_eq!(attr(&dom, "view", "data-t"), "5.52");
    for n in 0..2 {
        assert_drawn_at(&dom, &r.series[n], n, 5.52);
    }
    // Well into the second transition, where the vehicle has turned: a wrong sign or scale
    // of the heading would show.
    let dom = dom_at(&r.page, "t=8");
    for n in 0..2 {
        assert_drawn_at(&dom, &r.series[n], n, 8.0);
    }
    let png = std::env::temp_dir().join(format!("multiaxle-replay-{}.png", std::process::id()));
    let url = format!("file://{}#t=5.5", r.page.canonicalize().unwrap().display());
    chromium(&[
        format!("--screenshot={}", png.display()),
        "--window-size=1100,700".into(),
        url,
    ]);
    let bytes = std::fs::read(&png).expect("a screenshot");
    let _ = std::fs::remove_file(&png);
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    // A blank 1100×700 page compresses to a few kB; the course, vehicles and text to far more.
    assert!(
        bytes.len() > 30_000,
        "screenshot looks blank: {} bytes",
        bytes.len()
    );
}

#[test]
fn chromium_shows_the_run_that_left_the_course_outside_it() {
    if !chromium_available("the replay browser tests") {
        return;
    }
    let r = off_course();
    let (t_end, reason) = match &r.results[0].summary.outcome {
        Outcome::Failed {
            kind: FailureKind::LeftCourse,
            time_s,
            reason,
        } => (*time_s, reason.clone()),
        o => panic!("the pure-pursuit M-drive run was meant to leave the course: {o:?}"),
    };
    let ts = &r.series[0];
    let last = ts.rows.last().unwrap()[0];
    let hw = lane_half_width_m(&r.scenario).unwrap();
    let path = r.scenario.reference_path();
    // Lateral distance from the reference path of what the browser drew [m].
    let drawn_offset = |dom: &str| {
        let (w, v) = (ctm(dom, "world"), ctm(dom, "veh0"));
        // The world transform is a scale with y flipped and a shift: invert it.
        let x = (v[4] - w[4]) / w[0];
        let y = (v[5] - w[5]) / w[3];
        let p = path.point_at(x);
        (y - p.y_m) * p.heading_rad.cos() - (x - p.x_m) * p.heading_rad.sin()
    };
    // Early on it is in its lane, and drawn so.
    let dom = dom_at(&r.page, "t=2");
    assert_eq!(attr(&dom, "veh0", "data-off"), "0");
    assert!(drawn_offset(&dom).abs() < hw);
    assert_eq!(text_of(&dom, "status"), "");
    // After the CG left the lane but before the run stopped: outside, not (yet) stopped.
    let c = |n: &str| ts.columns.iter().position(|c| c == n).unwrap();
    let t_out = ts
        .rows
        .iter()
        .find(|row| row[c("lateral_error_m")].abs() > hw + 0.3 && row[0] < t_end - 0.2)
        .map(|row| row[0])
        .unwrap_or_else(|| panic!("no sample outside the lane ({hw} m) well before {t_end} s"));
    let dom = dom_at(&r.page, &format!("t={t_out}"));
    assert_drawn_at(&dom, ts, 0, t_out);
    assert_eq!(attr(&dom, "veh0", "data-off"), "1", "t = {t_out}");
    let status = text_of(&dom, "status");
    assert!(
        status.contains("CG outside the lane") && !status.contains("stopped"),
        "t = {t_out}: {status}"
    );
    let dom = dom_at(&r.page, &format!("t={last}"));
    assert_drawn_at(&dom, ts, 0, last);
    let off = drawn_offset(&dom);
    assert!(
        off.abs() > hw + 5.0,
        "drawn {off} m from the path at t = {last} s"
    );
    assert_eq!(attr(&dom, "veh0", "data-off"), "1");
    let status = text_of(&dom, "status");
    assert!(
        status.contains(&format!("stopped at {t_end:.2} s")) && status.contains(&reason),
        "{status}"
    );
}

#[test]
fn chromium_marks_the_cones_a_run_hit_once_it_hits_them() {
    if !chromium_available("the replay browser tests") {
        return;
    }
    let sc = Scenario::from_file(&scenarios().join("iso3888-dlc-40kmh.toml")).unwrap();
    let v = Vehicle::builtin("paper-8x8").unwrap();
    let (e, m, _) = run_both(&sc, &v, &RunOptions::default(), &mut |_| {}).unwrap();
    let mut hit: Vec<usize> = [&e, &m]
        .iter()
        .flat_map(|r| r.summary.cones_hit.clone())
        .collect();
    hit.sort_unstable();
    hit.dedup();
    assert!(!hit.is_empty(), "this course was meant to have cones hit");
    let r = replay_of("iso3888", sc, vec![("edrive", e), ("mdrive", m)]);
    let cones = r.scenario.cones().len();
    let count = |dom: &str| dom.matches("class=\"cone hit\"").count();
    // At the start nothing is hit yet; at the end every cone of the summaries is, no other.
    let dom = dom_at(&r.page, "t=0");
    assert_eq!(dom.matches("class=\"cone").count(), cones);
    assert_eq!(count(&dom), 0);
    let end = r
        .series
        .iter()
        .map(|s| s.rows.last().unwrap()[0])
        .fold(0.0, f64::max);
    let dom = dom_at(&r.page, &format!("t={end}"));
    assert_eq!(count(&dom), hit.len(), "hit cones {hit:?}");
}
