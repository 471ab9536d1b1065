//! The paper report as a user gets it: `claims.json` with every claim of SPEC §9 and its
//! numbers, a self-contained `report.html` whose links to data resolve, and — rendered by
//! headless Chromium — every figure present with plotted data and a screenshot that is not
//! blank.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

// The report's browser-test helper (one copy for both crates' tests).
#[path = "../../report/tests/common/mod.rs"]
mod common;
use common::{chromium, chromium_available};

use multiaxle_paper::{build, PaperOptions, FIGURE_IDS};
use serde_json::Value;

/// Builds the report once for all tests of this file.
fn report() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("multiaxle-paper-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        build(&PaperOptions::new(&dir), &|_| {}).expect("the report builds");
        dir
    })
}

fn has_number(v: &Value) -> bool {
    match v {
        Value::Number(_) => true,
        Value::Array(a) => a.iter().any(has_number),
        Value::Object(o) => o.values().any(has_number),
        _ => false,
    }
}

#[test]
fn claims_json_has_e1_to_e6_with_numbers_and_a_verdict() {
    let text = std::fs::read_to_string(report().join("claims.json")).unwrap();
    let json: Value = serde_json::from_str(&text).unwrap();
    let claims = json["claims"].as_array().expect("a claims array");
    let ids: Vec<&str> = claims.iter().filter_map(|c| c["id"].as_str()).collect();
    assert_eq!(ids, ["E1", "E2", "E3", "E4", "E5", "E6"]);
    for c in claims {
        let id = c["id"].as_str().unwrap();
        assert!(
            c["reproduced"].is_boolean(),
            "{id}: reproduced must be a boolean"
        );
        assert!(has_number(&c["measured"]), "{id}: no measured numbers");
        for field in ["paper", "reason", "figure"] {
            assert!(
                c[field].as_str().is_some_and(|s| !s.trim().is_empty()),
                "{id}: empty {field}"
            );
        }
    }
}

#[test]
fn e2_sign_change_is_where_the_gain_product_really_changes_sign() {
    // Independent of the report's code path: the linear model's own G_ff1·G_ff2 just below
    // and just above each reported speed.
    let text = std::fs::read_to_string(report().join("claims.json")).unwrap();
    let json: Value = serde_json::from_str(&text).unwrap();
    let e2 = &json["claims"][1];
    let speeds = e2["measured"]["sign_change_speeds_kmh"].as_array().unwrap();
    let lin = multiaxle_vehicle::Vehicle::builtin("paper-8x8")
        .unwrap()
        .linear();
    let p = |kmh: f64| lin.g_ff1(kmh / 3.6).unwrap() * lin.g_ff2(kmh / 3.6).unwrap();
    for s in speeds {
        let s = s.as_f64().unwrap();
        assert!(
            p(s - 0.01) * p(s + 0.01) < 0.0,
            "no sign change at {s} km/h"
        );
    }
}

#[test]
fn report_is_self_contained_and_its_data_links_resolve() {
    let html = std::fs::read_to_string(report().join("report.html")).unwrap();
    for banned in ["<script", "<link", "@import", "url(", "src=\"http", "<img"] {
        assert!(!html.contains(banned), "report.html contains {banned}");
    }
    let mut links = 0;
    for part in html.split("href=\"").skip(1) {
        let target = &part[..part.find('"').unwrap()];
        if target.starts_with('#') {
            continue;
        }
        assert!(target.starts_with("data/"), "unexpected link {target}");
        let meta = std::fs::metadata(report().join(target)).expect(target);
        assert!(meta.len() > 0, "{target} is empty");
        links += 1;
    }
    assert!(links >= FIGURE_IDS.len(), "only {links} data links");
    // The replay of the lane change, framed beside Fig. 11 (e) and linked (the link is
    // checked to resolve above).
    assert!(
        html.contains("src=\"data/fig11_replay.html\"")
            && html.contains("href=\"data/fig11_replay.html\""),
        "no replay of the Fig. 11 lane change"
    );
}

#[test]
fn report_renders_in_headless_chromium_with_every_figure() {
    if !chromium_available("the report browser test") {
        return;
    }
    let page = report().join("report.html");
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    let dom = chromium(&["--dump-dom".into(), url.clone()]);
    let dom = String::from_utf8_lossy(&dom.stdout).into_owned();
    assert!(
        dom.contains("id=\"claims-table\""),
        "no claims table in the DOM"
    );
    for id in FIGURE_IDS {
        let start = dom
            .find(&format!("id=\"{id}\""))
            .unwrap_or_else(|| panic!("figure {id} missing from the rendered DOM"));
        let end = start + dom[start..].find("</figure>").expect("figure closes");
        let fig = &dom[start..end];
        assert!(fig.contains("<svg"), "{id}: no svg");
        // Lines are polylines (or paths), measured points circles, bars rects beyond the
        // white background.
        let lines = fig.matches("<polyline").count() + fig.matches("<path").count();
        let marks = fig.matches("<circle").count();
        let rects = fig.matches("<rect").count();
        let data = if id.starts_with("fig12") || id.starts_with("fig13") || id.starts_with("wear") {
            rects >= 10
        } else {
            lines >= 1 && fig.contains("points=\"")
        };
        assert!(
            data,
            "{id}: no plotted data ({lines} lines, {marks} markers, {rects} rects)"
        );
    }
    let png = std::env::temp_dir().join(format!("multiaxle-paper-{}.png", std::process::id()));
    chromium(&[
        format!("--screenshot={}", png.display()),
        "--window-size=1280,2000".into(),
        url,
    ]);
    let bytes = std::fs::read(&png).expect("a screenshot");
    let _ = std::fs::remove_file(&png);
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    // Width and height from the IHDR chunk.
    let w = u32::from_be_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]);
    let h = u32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    assert_eq!((w, h), (1280, 2000));
    // A blank 1280×2000 page compresses to a few kB; text, tables and plots to far more.
    assert!(
        bytes.len() > 60_000,
        "screenshot looks blank: {} bytes",
        bytes.len()
    );
}

#[test]
fn the_allocation_section_has_the_comparison_and_the_whole_fault_study() {
    let dir = report();
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("Beyond the paper: allocation"));
    assert!(html.contains("multiaxle sweep plans/fault-study.toml"));
    let faults = std::fs::read_to_string(dir.join("data/allocation_faults.csv")).unwrap();
    let rows: Vec<&str> = faults.lines().skip(1).collect();
    for allocation in ["paper rules", "optimal (WLS)"] {
        let mine: Vec<&&str> = rows.iter().filter(|r| r.starts_with(allocation)).collect();
        // The fault-free run, 16 single failures, 120 pairs; every wheel fails alone once.
        assert_eq!(mine.len(), 1 + 16 + 120, "{allocation}");
        let singles = mine.iter().filter(|r| {
            let w = r.split(',').nth(1).unwrap_or("");
            !w.contains('+') && w != "none"
        });
        assert_eq!(singles.count(), 16, "{allocation}");
    }
    let compare = std::fs::read_to_string(dir.join("data/allocation_compare.csv")).unwrap();
    // Seven cases (the lane change, six step steers) × eight controllers.
    assert_eq!(compare.lines().count(), 1 + 7 * 8);
    for name in [
        "optimal (WLS)",
        "whole-grip bound",
        "wear-aware WLS",
        "friction-limited reference",
    ] {
        assert!(compare.contains(name), "{name}");
    }
}

/// A CSV table as (header, records).
fn read_csv(text: &str) -> (csv::StringRecord, Vec<csv::StringRecord>) {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header = r.headers().expect("a header").clone();
    let rows = r.records().map(|x| x.expect("a CSV record")).collect();
    (header, rows)
}

/// Field `name` of `row` under `header`.
fn field<'a>(header: &csv::StringRecord, row: &'a csv::StringRecord, name: &str) -> &'a str {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    &row[i]
}

/// An f64 field, or `None` when empty (no path).
fn number(text: &str, what: &str) -> Option<f64> {
    (!text.is_empty()).then(|| {
        text.parse()
            .unwrap_or_else(|e| panic!("{what}: `{text}` is not a number: {e}"))
    })
}

/// The fault study of the report and the shipped plan `plans/fault-study.toml` run through
/// the sweep are the same 274 runs: the plan's fault time is the report's lane-change start,
/// and every run's max lateral error, max yaw-rate error and max |β| are bit for bit those
/// of the report (two paths: the report builds its scenarios in code, the sweep from the
/// plan's files and settings).
#[test]
fn the_fault_study_is_the_shipped_sweep_plan() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../plans/fault-study.toml");
    let plan = multiaxle_sweep::Plan::from_file(&file).unwrap_or_else(|e| panic!("{e}"));
    let (rh, report) =
        read_csv(&std::fs::read_to_string(report().join("data/allocation_faults.csv")).unwrap());

    let at_s = plan
        .fixed
        .iter()
        .find(|(p, _)| p.name == "fault.at_s")
        .and_then(|(_, v)| v.as_float())
        .expect("the plan fixes fault.at_s to a number");
    let report_at: Vec<f64> = report
        .iter()
        .filter_map(|r| number(field(&rh, r, "fault_at_s"), "fault_at_s"))
        .collect();
    assert!(!report_at.is_empty());
    for t in report_at {
        // The report's time is an output sample (k · 0.01 s in floating point), the plan's
        // is written in decimal: equal to far below one plant step.
        assert!(
            (t - at_s).abs() < 1e-9,
            "plans/fault-study.toml has fault.at_s = {at_s}, the report's lane change starts at {t} s"
        );
    }

    let ids: Vec<usize> = (0..plan.run_count()).collect();
    let header = multiaxle_sweep::header_line(&plan);
    let table = format!("{header}\n{}", multiaxle_sweep::rows(&plan, &ids).concat());
    let (sh, swept) = read_csv(&table);
    assert_eq!(swept.len(), report.len(), "runs of the plan and the report");
    // Controller names of the plan and allocation labels of the report.
    let allocation = |controller: &str| match controller {
        "edrive" => "paper rules",
        "edrive-wls" => "optimal (WLS)",
        other => panic!("the fault plan runs {other}, the report does not"),
    };
    for s in &swept {
        let (a, set) = (
            allocation(field(&sh, s, "controller")),
            field(&sh, s, "faults"),
        );
        let r = report
            .iter()
            .find(|r| field(&rh, r, "allocation") == a && field(&rh, r, "failed_wheels") == set)
            .unwrap_or_else(|| panic!("{a} with {set} failed is not in the report"));
        for (sweep_col, report_col) in [
            ("max_lateral_error_m", "max_lateral_error_m"),
            ("max_yaw_rate_error_radps", "max_yaw_rate_error_radps"),
            ("max_abs_sideslip_rad", "max_abs_sideslip_rad"),
        ] {
            let x = number(field(&sh, s, sweep_col), sweep_col).map(f64::to_bits);
            let y = number(field(&rh, r, report_col), report_col).map(f64::to_bits);
            assert_eq!(x, y, "{a}, {set} failed: {sweep_col}");
        }
    }
}
