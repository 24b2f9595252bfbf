//! The same seed gives the same table, bit for bit, whatever the number of threads.

use twinworm::lab::experiment::{Controllers, Protocol, run_table};
use twinworm::plant::Params;

fn table_with_threads(threads: usize, seed: u64) -> twinworm::lab::experiment::Table {
    let protocol = Protocol {
        targets_per_class: 2,
        repeats: 2,
        seed,
        ..Protocol::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        run_table(
            &Params::default(),
            &Controllers::default(),
            &protocol,
            &|| {},
        )
        .unwrap()
    })
}

#[test]
fn same_seed_same_table_across_thread_counts() {
    let one = table_with_threads(1, 42);
    let three = table_with_threads(3, 42);
    assert_eq!(one, three);
    assert_eq!(one.render(), three.render());
}

#[test]
fn another_seed_gives_another_table() {
    assert_ne!(table_with_threads(2, 1), table_with_threads(2, 2));
}
