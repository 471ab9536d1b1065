//! Headless Chromium for the browser tests of the report, the replay and the paper (the paper
//! crate's tests include this file by path).
#![allow(dead_code)]

use std::io::Write;
use std::process::{Command, Output};

/// Runs chromium headless with the flags a CI box needs, a fresh profile and console logging
/// on stderr (so a test can see script errors); asserts that it succeeded.
pub fn chromium(args: &[String]) -> Output {
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let profile =
        std::env::temp_dir().join(format!("multiaxle-chromium-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&profile);
    let out = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .output()
        .expect("chromium runs");
    let _ = std::fs::remove_dir_all(&profile);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Whether the browser tests can run. Under CI (`CI` set to `true` or `1`) a missing chromium
/// fails; elsewhere it is a skip printed straight to stderr (the harness captures `println!`
/// of a passing test, and a skip nobody sees reads as a pass). `what` names the skipped test.
pub fn chromium_available(what: &str) -> bool {
    let ok = Command::new("chromium")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") {
            panic!("chromium is not installed, and CI is set: install it (apt-get install -y chromium)");
        }
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED: chromium not found, {what} did not run (set CI=true to make this a failure); install with apt-get install -y chromium"
        );
    }
    ok
}
