//! Embeds the shipped scenario files (`scenarios/*.toml` at the repository root) as the
//! package's built-in scenarios, so that `multiaxle.simulate("dlc-80kmh-mu04")` works from any
//! folder. The list is read from the folder at build time: a scenario added there becomes a
//! built-in without an edit here. Built outside the repository (no such folder), the package
//! has no built-in scenarios.

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    let dir = manifest.join("../../scenarios");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect()
        })
        .unwrap_or_default();
    // Sorted, so that the generated file (and the binary) does not depend on the order the
    // file system lists the folder in.
    files.sort();
    let mut out = String::from("/// (name, file text) of each shipped scenario, by name.\n");
    out.push_str("pub const SHIPPED: &[(&str, &str)] = &[\n");
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
        let stem = f.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        let path = f.canonicalize().unwrap_or_else(|_| f.clone());
        let _ = writeln!(
            out,
            "    ({stem:?}, include_str!({:?})),",
            path.display().to_string()
        );
    }
    out.push_str("];\n");
    let dir_text = dir.canonicalize().unwrap_or(dir).display().to_string();
    let _ = writeln!(
        out,
        "/// The folder the shipped scenarios were read from at build time (resolves the table \
         files a scenario names).\npub const SHIPPED_DIR: &str = {dir_text:?};"
    );
    let dest =
        PathBuf::from(std::env::var_os("OUT_DIR").expect("set by cargo")).join("scenarios.rs");
    std::fs::write(dest, out).expect("OUT_DIR is writable");
}
