//! Maps cross-faded over time (`view --env a.exr,b.exr,... --env-cycle
//! SECONDS`; docs/math.md section 5.8): every frame mixes two neighbours
//! of the sequence by the wall clock, their data mixed with them
//! ([`Environment::mix`]), so no precompute runs while it plays.

use super::app::App;
use anyhow::Result;
use closedlight::env::Environment;
use closedlight::technique::env::budget::linear_in_the_map;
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
        let phase = (self.clock / self.seconds).rem_euclid(self.maps.len() as f64);
        let i = (phase.floor() as usize).min(self.maps.len() - 1);
        (i, phase - i as f64)
    }
}

impl App {
    /// Before a frame: the cross-faded map of now, if the maps cycle (the
    /// still view does not accumulate while they do).
    pub(super) fn advance_cycle(&mut self) -> Result<()> {
        let Some(c) = self.cycle.as_mut() else {
            return Ok(());
        };
        let (i, t) = c.advance();
        let next = (i + 1) % c.maps.len();
        let mixed = Environment::mix(&c.maps[i], &c.maps[next], t, &linear_in_the_map)?;
        c.at = (i, t);
        self.env = Some(Arc::new(mixed));
        self.reloads += 1;
        Ok(())
    }
}
