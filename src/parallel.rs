//! A parallel map over the machine's two cores, for the CPU precomputes
//! and references (std's scoped threads; a leaf module).

/// `f(0..count)` on two threads.
pub fn parallel_map(count: usize, f: impl Fn(usize) -> [f64; 3] + Sync) -> Vec<[f64; 3]> {
    let half = count / 2;
    std::thread::scope(|sc| {
        let a = sc.spawn(|| (0..half).map(&f).collect::<Vec<_>>());
        let b: Vec<[f64; 3]> = (half..count).map(&f).collect();
        let mut v = a.join().expect("a parallel_map thread");
        v.extend(b);
        v
    })
}
