//! The importance table of the environment's shadow rays, built in
//! parallel (docs/math.md section 12.3.1): the twin of the GPU's passes
//! (`shaders/alias_sums.comp`, `alias_fixed.comp`, `alias_prefix.comp`,
//! `alias_table.comp`; same names here), and the oracle they are tested
//! against.
//!
//! Vose's construction ([`super::importance::EnvSampler::new`]) pairs
//! buckets through two stacks, one step after another. The sweep pairs
//! them in index order instead (light texels in order, each filled by the
//! heavy one whose excess is being spent; a heavy one whose excess runs
//! out becomes light and is filled by the next heavy one), and that order
//! gives every bucket in closed form from two prefix sums: `D`, the light
//! texels' deficits `1 - s` up to a texel, and `E`, the heavy texels'
//! excesses `s - 1`. Each texel then finds its partner by a binary search,
//! with no step waiting on another. The shares `s` (`n` times the
//! texel's probability, a bucket's worth each on average) are fixed-point
//! integers with 32 fractional bits, so the sums are exact in any order
//! and the GPU's table is this one to the bit, for the same shares.

use crate::geometry::cube::Cubemap;

/// One bucket, 1.0 in the shares' fixed point.
pub const ONE: u64 = 1 << 32;

/// A texel's weight: its mean radiance times its solid angle, or the solid
/// angle alone where the map is black (`by_area`), in f32 as the GPU
/// makes it; negative (or NaN) radiance counts as none.
pub fn texel_weight(rgb: [f32; 3], solid_angle: f32, by_area: bool) -> f32 {
    if by_area {
        solid_angle
    } else {
        ((rgb[0] + rgb[1] + rgb[2]) / 3.0 * solid_angle).max(0.0)
    }
}

/// `s` (at least 0, under 2^32) in fixed point, the fraction rounded
/// toward zero (exact where `s >= 2^-9`, whose f32 spacing is at least
/// 2^-32).
pub fn to_fixed(s: f32) -> u64 {
    let s = s.max(0.0);
    let whole = s.floor();
    ((whole as u64) << 32) | ((s - whole) * 4_294_967_296.0) as u32 as u64
}

/// The shares of `cube`'s texels in f64, each `n w / W` in fixed point
/// (rounded to nearest): what the GPU's f32 shares approximate.
pub fn exact_shares(cube: &Cubemap) -> Vec<u64> {
    let w = super::importance::texel_weights(cube);
    let scale = w.len() as f64 / w.iter().sum::<f64>();
    w.iter()
        .map(|x| (x * scale * ONE as f64).round() as u64)
        .collect()
}

/// Inclusive prefix sums `(D, E)` of the light texels' deficits (`q <=
/// ONE`: `ONE - q`) and the heavy texels' excesses (`q - ONE`), in texel
/// order. Exact, so the order of the GPU's block sums does not matter.
pub fn sweep_prefix(q: &[u64]) -> Vec<(u64, u64)> {
    let (mut d, mut e) = (0u64, 0u64);
    q.iter()
        .map(|&v| {
            if v <= ONE {
                d += ONE - v;
            } else {
                e += v - ONE;
            }
            (d, e)
        })
        .collect()
}

/// The first texel whose `E` is over `y` (necessarily a heavy one, where
/// `E` rises), or `None`.
pub fn first_e_above(prefix: &[(u64, u64)], y: u64) -> Option<usize> {
    let j = prefix.partition_point(|p| p.1 <= y);
    (j < prefix.len()).then_some(j)
}

/// The least `D` at or over `y`, or `None`.
pub fn first_d_reaching(prefix: &[(u64, u64)], y: u64) -> Option<u64> {
    let k = prefix.partition_point(|p| p.0 < y);
    prefix.get(k).map(|p| p.0)
}

/// A bucket of the table: it keeps its own texel below `threshold` (in
/// [`ONE`]s) and gives `alias` above; `owned` is the share of the fraction
/// line its texel owns over all buckets, so the texel's probability is
/// `owned / (n ONE)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AliasEntry {
    pub threshold: u64,
    pub alias: u32,
    pub owned: u64,
}

/// Texel `i`'s bucket from the shares `q` and their [`sweep_prefix`]:
/// - a light texel keeps its share and takes as alias the heavy texel
///   spending its excess where the texel's deficit starts on the `D` line;
/// - a heavy texel has spent its excess at the end of the light texel
///   that crosses its `E` (the least `D` at or over it); what that light
///   texel took beyond is this texel's own deficit, filled by the next
///   heavy texel.
///
/// Where the shares do not add to `n` buckets (they are rounded), the
/// sweep's end keeps what is left: the last heavy texel keeps its bucket
/// whole and owns what it filled, and light texels past the heavy ones'
/// excess keep their buckets whole. `owned` says so, and it is exact: the
/// table draws texel `i` with probability `owned / (n ONE)`.
pub fn alias_entry(i: usize, q: &[u64], prefix: &[(u64, u64)]) -> AliasEntry {
    let (d, e) = prefix[i];
    let d_total = prefix[prefix.len() - 1].0;
    let whole = AliasEntry {
        threshold: ONE,
        alias: i as u32,
        owned: ONE,
    };
    if q[i] <= ONE {
        let start = d - (ONE - q[i]);
        return match first_e_above(prefix, start) {
            Some(j) => AliasEntry {
                threshold: q[i],
                alias: j as u32,
                owned: q[i],
            },
            None => whole,
        };
    }
    let start = e - (q[i] - ONE);
    match (first_e_above(prefix, e), first_d_reaching(prefix, e)) {
        (Some(next), Some(end)) => AliasEntry {
            threshold: ONE - (end - e),
            alias: next as u32,
            owned: q[i],
        },
        (_, end) => AliasEntry {
            owned: ONE + end.unwrap_or(d_total).saturating_sub(start),
            ..whole
        },
    }
}

/// The whole table of the shares `q`.
pub fn sweep_table(q: &[u64]) -> Vec<AliasEntry> {
    let prefix = sweep_prefix(q);
    (0..q.len()).map(|i| alias_entry(i, q, &prefix)).collect()
}

/// A fixed-point value in buckets, in f32 as the GPU reads it back.
pub fn fixed_buckets(v: u64) -> f32 {
    (v >> 32) as f32 + (v & 0xffff_ffff) as u32 as f32 * 2.328_306_4e-10
}

/// The table in [`super::importance::EnvSampler::gpu_data`]'s layout:
/// per texel `(radiance, P_t), (threshold, alias, 0, 0)`, with `P_t =
/// owned / (n ONE)`.
pub fn sweep_gpu_data(cube: &Cubemap, table: &[AliasEntry]) -> Vec<[f32; 4]> {
    let n = table.len() as f32;
    cube.texels
        .iter()
        .zip(table)
        .flat_map(|(l, t)| {
            [
                [
                    l[0] as f32,
                    l[1] as f32,
                    l[2] as f32,
                    fixed_buckets(t.owned) / n,
                ],
                [fixed_buckets(t.threshold), t.alias as f32, 0.0, 0.0],
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Shares of `n` texels: some empty, some tiny, one heavy by far,
    /// the rest random, in fixed point; `exact` makes them add to `n`
    /// buckets (the last texel takes the rounding).
    fn shares(n: usize, seed: u64, exact: bool) -> Vec<u64> {
        let mut rng = Rng::new(seed);
        let s: Vec<f64> = (0..n)
            .map(|i| match i % 11 {
                _ if i == n / 3 => 40.0,
                0 => 0.0,
                1 => 1e-9 * rng.uniform(),
                _ => 2.0 * rng.uniform(),
            })
            .collect();
        let scale = n as f64 / s.iter().sum::<f64>();
        let mut q: Vec<u64> = s.iter().map(|x| (x * scale * ONE as f64) as u64).collect();
        if exact {
            let sum: u64 = q.iter().sum();
            q[n - 1] += n as u64 * ONE - sum;
        }
        q
    }

    /// Each texel's share of the fraction line, summed over the buckets
    /// that keep it or give it: what the table draws, counted directly.
    fn owned_by_buckets(table: &[AliasEntry]) -> Vec<u64> {
        let mut owned = vec![0u64; table.len()];
        for (k, t) in table.iter().enumerate() {
            owned[k] += t.threshold;
            owned[t.alias as usize] += ONE - t.threshold;
        }
        owned
    }

    /// The sweep one step after another (the sequential algorithm the
    /// closed form restates): light texels in order, the heavy one
    /// spending its excess on them until it turns light itself.
    fn sequential_sweep(q: &[u64]) -> Vec<(u64, u32)> {
        let n = q.len();
        let mut table: Vec<(u64, u32)> = (0..n).map(|i| (ONE, i as u32)).collect();
        let mut lights = (0..n).filter(|&i| q[i] <= ONE);
        let mut heavies = (0..n).filter(|&i| q[i] > ONE);
        let Some(mut h) = heavies.next() else {
            return table;
        };
        // The heavy texel's weight left, in fixed point (over ONE while
        // it is heavy).
        let mut left = q[h];
        loop {
            if left > ONE {
                let Some(l) = lights.next() else { break };
                table[l] = (q[l], h as u32);
                left -= ONE - q[l];
            } else {
                let Some(next) = heavies.next() else { break };
                table[h] = (left, next as u32);
                left = q[next] - (ONE - left);
                h = next;
            }
        }
        table
    }

    /// The closed form against the sequential sweep, bucket for bucket,
    /// and what its buckets draw, counted over them, against `owned`.
    fn check(q: &[u64], what: &str) -> Vec<AliasEntry> {
        let table = sweep_table(q);
        let seq = sequential_sweep(q);
        for (i, (t, s)) in table.iter().zip(&seq).enumerate() {
            assert_eq!((t.threshold, t.alias), *s, "{what}: bucket {i}");
            assert!(t.threshold > 0 || q[i] == 0, "{what}: bucket {i}");
        }
        let owned: Vec<u64> = table.iter().map(|t| t.owned).collect();
        assert_eq!(owned_by_buckets(&table), owned, "{what}");
        table
    }

    /// Where the shares add to `n` buckets the closed form is the
    /// sequential sweep, bucket for bucket, and every texel owns exactly
    /// its share: the table draws texel `t` with probability `q_t / (n
    /// ONE)`, counted over the buckets, with integer equality. The hand-made
    /// cases hold a share of exactly one bucket among others, a heavy
    /// texel whose `E` equals a light one's `D` (the excess spent to the
    /// end of a light texel), no heavy texel, and one texel.
    #[test]
    fn the_closed_form_is_the_sweep_and_draws_each_share() {
        let h = ONE / 2;
        let hand: [(&str, Vec<u64>); 5] = [
            ("a share of one bucket", vec![ONE, 2 * ONE, 0, ONE]),
            ("E equal to D", vec![h, 2 * ONE - h, h, ONE + h, 0, 2 * ONE]),
            ("no heavy texel", vec![ONE; 5]),
            ("all on one texel", vec![0, 0, 3 * ONE]),
            ("one texel", vec![ONE]),
        ];
        let random = [(7, 2), (500, 3), (6 * 16 * 16, 4)].map(|(n, seed)| {
            let q = shares(n, seed, true);
            assert!(q.iter().any(|&v| v > 5 * ONE), "n = {n}: a heavy texel");
            (format!("random, n = {n}"), q)
        });
        let cases = hand.into_iter().map(|(w, q)| (w.to_string(), q));
        for (what, q) in cases.chain(random) {
            assert_eq!(q.iter().sum::<u64>(), q.len() as u64 * ONE, "{what}");
            let table = check(&q, &what);
            for (i, t) in table.iter().enumerate() {
                assert_eq!(t.owned, q[i], "{what}: texel {i}");
            }
        }
    }

    /// Where the shares miss `n` buckets (over or under, as rounded
    /// shares do), the closed form is still the sequential sweep, `owned`
    /// is exactly what the buckets draw, and only the sweep's end is off
    /// its share: by the miss exactly, all of it gained (under) or lost
    /// (over).
    #[test]
    fn rounded_shares_own_what_the_table_draws() {
        let n = 600;
        for (seed, miss) in [
            (5, 0i64),
            (6, 1 << 20),
            (7, -(1 << 20)),
            (8, 3 * ONE as i64),
        ] {
            let mut q = shares(n, seed, true);
            q[n / 3] = (q[n / 3] as i64 + miss) as u64;
            let table = check(&q, &format!("miss {miss}"));
            let (gained, lost) = table.iter().zip(&q).fold((0, 0), |(g, l), (t, &s)| {
                (g + t.owned.saturating_sub(s), l + s.saturating_sub(t.owned))
            });
            let want = if miss < 0 { (-miss, 0) } else { (0, miss) };
            assert_eq!((gained as i64, lost as i64), want, "miss {miss}");
        }
    }

    /// Fixed point: whole buckets and fractions to 2^-32, toward zero;
    /// negative shares count as none.
    #[test]
    fn shares_in_fixed_point() {
        assert_eq!(to_fixed(1.0), ONE);
        assert_eq!(to_fixed(2.5), 2 * ONE + ONE / 2);
        assert_eq!(to_fixed(-3.0), 0);
        assert_eq!(to_fixed(1e-12), 0);
        assert_eq!(fixed_buckets(3 * ONE + ONE / 4), 3.25);
        assert_eq!(texel_weight([-1.0, 0.0, 0.0], 0.5, false), 0.0);
        assert_eq!(texel_weight([0.0; 3], 0.5, true), 0.5);
    }
}
