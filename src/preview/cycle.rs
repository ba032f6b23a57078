//! Maps cross-faded over time (`view --env a.exr,b.exr,... --env-cycle
//! SECONDS`; docs/math.md section 5.8): every frame mixes two neighbours
//! of the sequence by the wall clock, their data mixed with them
//! ([`Environment::mix`]), so no precompute runs while it plays.

use super::app::App;
use anyhow::Result;
use closedlight::env::Environment;
use closedlight::technique::data::linear_in_the_map;
use std::sync::Arc;
use std::time::Instant;

/// The sequence and where it stands.
pub struct Cycle {
    pub maps: Vec<Arc<Environment>>,
    /// Seconds from one map to the next.
    pub seconds: f64,
    /// Seconds played so far, and when they were last counted.
    clock: f64,
    last: Option<Instant>,
    /// The pair mixed now (`i` and `i + 1`, wrapping) and the second's weight.
    pub at: (usize, f64),
}

impl Cycle {
    pub fn new(maps: Vec<Arc<Environment>>, seconds: f64) -> Cycle {
        Cycle {
            maps,
            seconds,
            clock: 0.0,
            last: None,
            at: (0, 0.0),
        }
    }

    /// The pair and weight now: the wall clock since the first frame, a
    /// map every `seconds`.
    fn advance(&mut self) -> (usize, f64) {
        let now = Instant::now();
        if let Some(last) = self.last {
            self.clock += now.duration_since(last).as_secs_f64();
        }
        self.last = Some(now);
        phase(self.clock, self.seconds, self.maps.len())
    }
}

/// The pair and weight `clock` seconds into a cycle of `n` maps, one every
/// `seconds`: map `i` to map `i + 1` (the last to the first) at weight `t`.
fn phase(clock: f64, seconds: f64, n: usize) -> (usize, f64) {
    let p = (clock / seconds).rem_euclid(n as f64);
    let i = (p.floor() as usize).min(n - 1);
    (i, p - i as f64)
}

impl App {
    /// Before a frame: the cross-faded map of now, if the maps cycle (the
    /// still view's key holds the mix, so it does not accumulate while they
    /// do; the error view's holds the pair, so it is made again once a
    /// pair, not every frame).
    pub(super) fn advance_cycle(&mut self) -> Result<()> {
        let Some(c) = self.cycle.as_mut() else {
            return Ok(());
        };
        let (i, t) = c.advance();
        let next = (i + 1) % c.maps.len();
        let mixed = Environment::mix(&c.maps[i], &c.maps[next], t, &linear_in_the_map)?;
        c.at = (i, t);
        self.env = Some(Arc::new(mixed));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::phase;

    #[test]
    fn the_cycle_runs_through_every_pair_and_wraps() {
        let close = |a: (usize, f64), b: (usize, f64)| a.0 == b.0 && (a.1 - b.1).abs() < 1e-12;
        assert!(close(phase(0.0, 2.0, 3), (0, 0.0)));
        assert!(close(phase(1.0, 2.0, 3), (0, 0.5)));
        assert!(close(phase(3.0, 2.0, 3), (1, 0.5)));
        // The last map fades to the first, then it starts again.
        assert!(close(phase(5.5, 2.0, 3), (2, 0.75)));
        assert!(close(phase(6.5, 2.0, 3), (0, 0.25)));
        assert!(close(phase(601.0, 2.0, 3), (0, 0.5)));
        for k in 0..1000 {
            let (i, t) = phase(k as f64 * 0.0137, 0.05, 2);
            assert!(i < 2 && (0.0..1.0).contains(&t), "{k}: {i} {t}");
        }
    }
}
