//! A sweep's rows are the same bytes with the driver's gain designs shared through a
//! `DesignCache` as with every run designing its own.

use std::path::Path;
use std::sync::Arc;

use multiaxle_sim::DesignCache;
use multiaxle_sweep::exec::{execute, execute_cached};
use multiaxle_sweep::Plan;

#[test]
fn rows_with_and_without_the_design_cache_are_identical() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dlc-cache.toml");
    let plan = Plan::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let cache = Arc::new(DesignCache::default());
    let runs = plan.run_count();
    assert_eq!(runs, 8);
    // Each run designed on its own, once: the reference for both passes below.
    let fresh: Vec<String> = (0..runs).map(|id| execute(&plan, id)).collect();
    for (id, row) in fresh.iter().enumerate() {
        assert!(
            !(row.contains(",error,") || row.contains(",panic,")),
            "run {id}: {row}"
        );
    }
    for (id, row) in fresh.iter().enumerate() {
        assert_eq!(execute_cached(&plan, id, &cache), *row, "run {id}");
    }
    // Later runs of the same vehicle found their designs there.
    let (hits, misses) = cache.hits_and_misses();
    assert!(hits > 0 && misses > 0, "hits {hits}, misses {misses}");
    // Once more, every design is a hit and the rows are still the same.
    for (id, row) in fresh.iter().enumerate() {
        assert_eq!(
            execute_cached(&plan, id, &cache),
            *row,
            "second pass, run {id}"
        );
    }
    let (hits_after, misses_after) = cache.hits_and_misses();
    assert_eq!(misses_after, misses, "no new design on the second pass");
    assert!(hits_after > hits, "the second pass looked its designs up");
}
