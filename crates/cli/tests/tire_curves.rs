//! `tire curves` through the binary: a tire is shown as written unless `--mu` is given, the
//! grids and cambers follow the options, bad options are refused before any work, and the
//! output folder is replaced whole.

use std::path::{Path, PathBuf};

mod common;

use common::{multiaxle, ok};

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("tire-curves", name)
}

/// The rows of `dir/tire_curves.csv` as (column → value) lookups.
fn rows(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join("tire_curves.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let body = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, body)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// Half the spread of F_y over the pure lateral sweep at load `fz` \[N\]: the Magic Formula's
/// peak factor D_y when the sweep passes both peaks (D_y + S_Vy and −D_y + S_Vy).
fn lateral_half_spread(dir: &Path, fz: f64) -> f64 {
    let (h, body) = rows(dir);
    let (s, f, y) = (col(&h, "sweep"), col(&h, "fz_n"), col(&h, "fy_n"));
    let fy: Vec<f64> = body
        .iter()
        .filter(|r| r[s] == "pure_lateral" && r[f].parse::<f64>().unwrap() == fz)
        .map(|r| r[y].parse().unwrap())
        .collect();
    assert!(!fy.is_empty());
    let max = fy.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = fy.iter().cloned().fold(f64::INFINITY, f64::min);
    (max - min) / 2.0
}

#[test]
fn a_tir_file_is_shown_as_written_unless_mu_is_given() {
    let dir = temp_dir("as-written");
    // The shipped .tir with its friction scaled (PDY1 · LMUY = 1.1 · 0.9 = 0.99): as written,
    // the pure-lateral peak at F_z = FNOMIN (LFZO = 1, so dF_z = 0 and PDY2 drops out; no
    // camber terms) is D_y = PDY1 · LMUY · F_z (Pacejka, Tire and Vehicle Dynamics, 4.E23).
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tires/heavy-mf52.tir"
    ))
    .unwrap();
    let mut edited = String::new();
    for line in text.lines() {
        let key = line.split_whitespace().next().unwrap_or("");
        let line = match key {
            "PDY1" => "PDY1 = 1.1".to_string(),
            "LMUY" => "LMUY = 0.9".to_string(),
            _ => line.to_string(),
        };
        edited.push_str(&line);
        edited.push('\n');
    }
    let tir = dir.join("scaled.tir");
    std::fs::write(&tir, edited).unwrap();
    let fz = 50_000.0;
    let run = |sub: &str, mu: Option<&str>| {
        let out = dir.join(sub);
        let mut args = vec![
            "tire",
            "curves",
            "--tire",
            tir.to_str().unwrap(),
            "--fz",
            "50000",
            "--alpha-deg",
            "-30:30:0.02",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(m) = mu {
            args.extend(["--mu", m]);
        }
        let stdout = ok(&multiaxle(&args));
        (out, stdout)
    };
    let (written, stdout) = run("written", None);
    assert!(stdout.contains("as written"), "{stdout}");
    let d = lateral_half_spread(&written, fz);
    assert!((d / (1.1 * 0.9 * fz) - 1.0).abs() < 1e-3, "D_y = {d} N");
    // On a road of μ 0.5 the friction scales by μ / (PDY1 · LMUY): D_y = 0.5 F_z.
    let (road, _) = run("road", Some("0.5"));
    let d = lateral_half_spread(&road, fz);
    assert!((d / (0.5 * fz) - 1.0).abs() < 1e-3, "D_y = {d} N");
    let (h, body) = rows(&road);
    assert!(body.iter().all(|r| r[col(&h, "mu")] == "0.5"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn grids_and_cambers_follow_the_options() {
    let dir = temp_dir("grid");
    let out = dir.join("out");
    ok(&multiaxle(&[
        "tire",
        "curves",
        "--tire",
        "heavy-ua",
        "--fz",
        "40000",
        "--kappa",
        "-0.3:0.3:0.1",
        "--alpha-deg",
        "-5:5:2.5",
        "--combined-kappa-step",
        "0.3",
        "--combined-alpha-step-deg",
        "5",
        "--camber-deg",
        "-3,0,3",
        "--out",
        out.to_str().unwrap(),
    ]));
    let (h, body) = rows(&out);
    let num = |r: &Vec<String>, c: &str| r[col(&h, c)].parse::<f64>().unwrap();
    let sweep = |r: &Vec<String>| r[col(&h, "sweep")].clone();
    for (i, gamma_deg) in [-3.0f64, 0.0, 3.0].into_iter().enumerate() {
        let of = |kind: &str| -> Vec<&Vec<String>> {
            body.iter()
                .filter(|r| {
                    sweep(r) == kind && (num(r, "gamma_rad") - gamma_deg.to_radians()).abs() < 1e-6
                })
                .collect()
        };
        let kappas: Vec<f64> = of("pure_longitudinal")
            .iter()
            .map(|r| num(r, "kappa"))
            .collect();
        let expected = [-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3];
        assert_eq!(kappas.len(), expected.len(), "γ = {gamma_deg}°");
        for (k, e) in kappas.iter().zip(expected) {
            assert!((k - e).abs() < 1e-6, "{kappas:?}");
        }
        let alphas: Vec<f64> = of("pure_lateral")
            .iter()
            .map(|r| num(r, "alpha_rad").to_degrees())
            .collect();
        assert_eq!(alphas.len(), 5, "{alphas:?}");
        assert!((alphas[0] + 5.0).abs() < 1e-3 && (alphas[4] - 5.0).abs() < 1e-3);
        // Combined: κ −0.3, 0, 0.3 × α −5°, 0°, 5°.
        assert_eq!(of("combined").len(), 9);
        // Zero slip: the camber thrust alone, toward the side the tire leans to (ISO:
        // γ > 0, top toward −y, gives F_y < 0).
        let fy0 = of("pure_lateral")[2];
        assert!(num(fy0, "alpha_rad").abs() < 1e-12);
        let fy = num(fy0, "fy_n");
        match i {
            0 => assert!(fy > 0.0, "γ < 0: F_y = {fy}"),
            1 => assert_eq!(fy, 0.0),
            _ => assert!(fy < 0.0, "γ > 0: F_y = {fy}"),
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_grids_are_refused_before_any_work() {
    let dir = temp_dir("refused");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let cases: &[(&[&str], &[&str])] = &[
        (&["--kappa", "1:-1:0.1"], &["--kappa", "STOP"]),
        (&["--kappa", "-20:1:0.1"], &["--kappa", "within"]),
        (&["--kappa", "-1:1"], &["--kappa", "START:STOP:STEP"]),
        (&["--alpha-deg", "-10:10:0"], &["--alpha-deg", "STEP"]),
        (&["--alpha-deg", "-10:10:nan"], &["--alpha-deg", "finite"]),
        (&["--camber-deg", "45"], &["--camber-deg", "30"]),
        (
            &["--camber-deg", "0,1,2,3,4,5,6,7,8"],
            &["--camber-deg", "at most", "8"],
        ),
        (&["--combined-kappa-step", "0"], &["--combined-kappa-step"]),
        (&["--kappa", "-1:1:0.000001"], &["points", "at most"]),
        (&["--mu", "2"], &["--mu"]),
    ];
    for (extra, words) in cases {
        let mut args = vec!["tire", "curves", "--out", o];
        args.extend_from_slice(extra);
        let r = multiaxle(&args);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        for w in *words {
            assert!(stderr.contains(w), "{extra:?}: `{w}` missing from {stderr}");
        }
        assert!(!out.exists(), "{extra:?}: nothing written");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_output_folder_is_replaced_whole() {
    let dir = temp_dir("staged");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let args = ["tire", "curves", "--out", out.to_str().unwrap()];
    let r = multiaxle(&args);
    assert_eq!(r.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("tire_curves.csv"),
        "a folder of other files is refused, naming the marker file"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    std::fs::remove_file(out.join("notes.txt")).unwrap();
    ok(&multiaxle(&args));
    // An earlier output is replaced whole: a stale file of it does not survive.
    std::fs::write(out.join("stale.svg"), "old").unwrap();
    ok(&multiaxle(&args));
    assert!(out.join("tire_curves.svg").exists() && !out.join("stale.svg").exists());
    let hidden: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "no staging leftovers: {hidden:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
