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
    for id in 0..runs {
        let fresh = execute(&plan, id);
        let cached = execute_cached(&plan, id, &cache);
        assert_eq!(cached, fresh, "run {id}");
        assert!(
            !(fresh.contains(",error,") || fresh.contains(",panic,")),
            "run {id}: {fresh}"
        );
    }
    // Later runs of the same vehicle found their designs there.
    let (hits, misses) = cache.hits_and_misses();
    assert!(hits > 0 && misses > 0, "hits {hits}, misses {misses}");
    // Once more, every design is a hit and the rows are still the same.
    let before = cache.hits_and_misses();
    for id in 0..runs {
        assert_eq!(
            execute_cached(&plan, id, &cache),
            execute(&plan, id),
            "run {id}"
        );
    }
    assert_eq!(
        cache.hits_and_misses().1,
        before.1,
        "no new design on the second pass"
    );
}
