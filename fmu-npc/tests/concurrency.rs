//! Many instances in one process, stepped from several threads at once, give
//! the same results as when run one after another: no state is shared.

mod common;

use common::{Channel, LoopConfig, NpcLoop, Trace};

fn config(seed: i32) -> LoopConfig {
    LoopConfig::example1(Channel::uniform(25, seed), Channel::uniform(25, seed + 100))
}

fn run(seed: i32) -> Trace {
    let step = 10 + seed as i64;
    NpcLoop::new(&config(seed)).run(400, |t| if t >= step { 1.0 } else { -0.5 })
}

#[test]
fn concurrent_loops_match_sequential_ones() {
    let seeds: Vec<i32> = (1..=6).collect();
    let sequential: Vec<Trace> = seeds.iter().map(|&s| run(s)).collect();
    let concurrent: Vec<Trace> = std::thread::scope(|scope| {
        let handles: Vec<_> = seeds.iter().map(|&s| scope.spawn(move || run(s))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (s, (a, b)) in seeds.iter().zip(sequential.iter().zip(&concurrent)) {
        assert_eq!(a.y, b.y, "seed {s}");
        assert_eq!(a.u, b.u, "seed {s}");
        assert_eq!(a.age, b.age, "seed {s}");
    }
    // Different seeds gave different delay realisations.
    assert_ne!(sequential[0].age, sequential[1].age);
}
