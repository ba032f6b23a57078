//! Shadows by ray-traced visibility on the CPU (docs/math.md section
//! 12.2): the twins of `shaders/inc/visibility.glsl` and
//! `shaders/inc/bvh.glsl`'s `offset_ray` (the same samples, the same ratio
//! estimator, in f64 through [`crate::bvh::Bvh`]), and the exact shadowed
//! reference ([`Samples::Reference`]): each light's visibility from a
//! 32 x 32 jittered grid over it and the map's from 2048 independent
//! draws, independent of the lattice the GPU samples.

use crate::bvh::Bvh;
use crate::env::importance::EnvSampler;
use crate::env::rotation::{UNTURNED, env_to_map, env_to_world};
use crate::rng::Rng;
use crate::scene::{Punctual, PunctualLight};
use crate::shading::Emitter;
use glam::{DVec2, DVec3};

/// The exact reference's grid: `REFERENCE_GRID^2` jittered samples per light.
pub const REFERENCE_GRID: usize = 32;

/// PCG-RXS-M-XS, as `pcg_hash` in shaders/inc/common.glsl.
pub fn pcg_hash(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// `i g` as a 32-bit fraction (exact mod 1), to 2^-24 (`lattice_coord`).
pub fn lattice_coord(i: u32, g: u32) -> f64 {
    (i.wrapping_mul(g) >> 8) as f64 / 16_777_216.0
}

/// Point `i` of the R2 sequence shifted by `shift` on the unit torus.
pub fn r2_point(i: u32, shift: DVec2) -> DVec2 {
    (shift
        + DVec2::new(
            lattice_coord(i, 3_242_174_889),
            lattice_coord(i, 2_447_445_414),
        ))
    .fract()
}

/// The alias table's keep-or-alias uniform of sample `i` at the pixel
/// whose index hashes to `pixel` (`alias_draw`; `seed` as the shader's
/// frame block).
pub fn alias_draw(pixel: u32, seed: u32, i: u32) -> f64 {
    let mut state = pixel ^ pcg_hash(i ^ seed.wrapping_mul(0x9e37_79b9));
    state = pcg_hash(state);
    (state >> 8) as f64 / 16_777_216.0
}

/// The per-pixel shift of light `key` in frame `seed` (`width`: the
/// image's, as the shader's `frame.counts.z`).
pub fn sample_shift(px: (u32, u32), width: u32, key: u32, seed: u32) -> DVec2 {
    let h = pcg_hash(
        px.1.wrapping_mul(width).wrapping_add(px.0)
            ^ pcg_hash(key ^ seed.wrapping_mul(0x9e37_79b9)),
    );
    let h2 = pcg_hash(h);
    DVec2::new((h >> 8) as f64, (h2 >> 8) as f64) / 16_777_216.0
}

/// Wachter and Binder's origin offset in f32, as the shader (the
/// geometry and the G-buffer's positions are f32, so the offset must
/// cover f32 rounding; f64 ulps would not).
pub fn offset_ray(p: DVec3, n: DVec3) -> DVec3 {
    let (p, n) = (p.as_vec3(), n.as_vec3());
    let one = |p: f32, n: f32| {
        let k = (256.0 * n) as i32;
        let q =
            f32::from_bits((p.to_bits() as i32).wrapping_add(if p < 0.0 { -k } else { k }) as u32);
        if p.abs() < 1.0 / 32.0 {
            p + n / 65536.0
        } else {
            q
        }
    };
    DVec3::new(
        one(p.x, n.x) as f64,
        one(p.y, n.y) as f64,
        one(p.z, n.z) as f64,
    )
}

/// How far past [`offset_ray`]'s a ray's origin is lifted off its surface,
/// per unit of distance to the eye (`DEPTH_SLACK` in the shader): the
/// G-buffer's position, reconstructed from depth, can lie behind its
/// surface by more than f32 rounding. On llvmpipe, pixels whose centres
/// fall on an edge two triangles share had 8.4e-5 of their distance
/// (`assets/scenes/flush.toml`'s wall diagonal); elsewhere 4e-7.
pub const DEPTH_SLACK: f64 = 2e-4;

/// The length of a ray to infinity (an environment direction).
pub const INFINITE_RAY: f64 = 1e30;

/// A shading point as the shadow rays see it: position, geometric normal
/// (the facet's, oriented as the shading normal), shading normal, mirror
/// direction, and the eye it was seen from (the camera's position as the
/// shader reads it, rounded to f32), whose distance sets the origin's lift.
#[derive(Clone, Copy, Debug)]
pub struct Receiver {
    pub p: DVec3,
    pub ng: DVec3,
    pub n: DVec3,
    pub r: DVec3,
    pub shininess: f64,
    pub eye: DVec3,
}

/// Whether the segment from the receiver along unit `d` for `dist`
/// reaches its end (the shader's rule: offset origin lifted by
/// [`DEPTH_SLACK`] times the distance to the eye, aimed from there at the
/// end of a finite segment, 1e-4 short of it,
/// the receiver's own solid crossed near a smooth terminator).
pub fn segment_visible(bvh: &Bvh, x: &Receiver, d: DVec3, dist: f64) -> bool {
    let side = d.dot(x.ng);
    let lift = if side >= 0.0 { x.ng } else { -x.ng };
    // In f32, as the shader adds it; only off the surface's front.
    let slack = if side >= 0.0 {
        DEPTH_SLACK as f32 * (x.p.as_vec3() - x.eye.as_vec3()).length()
    } else {
        0.0
    };
    let mut o = (offset_ray(x.p, lift).as_vec3() + lift.as_vec3() * slack).as_dvec3();
    let (d, mut tmax) = if dist < INFINITE_RAY {
        // Aimed again from the lifted origin (the shader's comment).
        let w = x.p + dist * d - o;
        (w.normalize(), w.length() * (1.0 - 1e-4))
    } else {
        (d, dist)
    };
    if side < 0.0 && d.dot(x.n) > 0.0 {
        let Some(hit) = bvh.closest(o, d, tmax) else {
            return true;
        };
        let hn = bvh.triangles[hit.triangle].normal();
        if hn.dot(d) <= 0.0 {
            return false;
        }
        o = offset_ray(o + hit.t * d, hn.normalize());
        tmax -= hit.t;
    }
    !bvh.occluded(o, d, tmax)
}

/// `max(0, x)^s`, `0^0 = 1`.
fn lobe_power(x: f64, s: f64) -> f64 {
    if s == 0.0 {
        1.0
    } else if x > 0.0 {
        x.powf(s)
    } else {
        0.0
    }
}

/// Where a light's samples come from.
#[derive(Clone, Copy, Debug)]
pub enum Samples {
    /// The GPU's: `count` R2 (R3) points shifted per pixel (`px`, image
    /// `width`) in frame `seed`: the shader's twin.
    Twin { count: u32, width: u32, seed: u32 },
    /// The exact reference: a jittered `REFERENCE_GRID^2` grid over each
    /// rectangle, [`REFERENCE_ENV_SAMPLES`] independent draws for the map.
    Reference,
}

/// Draws per pixel of the exact reference for each environment term.
pub const REFERENCE_ENV_SAMPLES: usize = 2048;

/// What shadows a reference: the scene's BVH, the map's sampler (its
/// light unshadowed without one), and the samples.
#[derive(Clone, Copy, Debug)]
pub struct Occlusion<'a> {
    pub bvh: &'a Bvh,
    pub env: Option<&'a EnvSampler>,
    pub samples: Samples,
    /// The map's turn about +y as a cosine and sine: the environment's
    /// directions are drawn in the map's frame and traced turned into the
    /// world's ([`crate::env::rotation`]).
    pub turn: (f64, f64),
}

/// Sample weight `f` into the sums (`add_sample` in the shader).
fn add_sample(
    f: [f64; 3],
    reached: bool,
    lit: &mut [f64; 3],
    total: &mut [f64; 3],
    blocked: &mut bool,
) {
    for k in 0..3 {
        total[k] += f[k];
        if reached {
            lit[k] += f[k];
        }
    }
    *blocked |= !reached;
}

/// What the exact shadowed reference of a scene traces against, owned:
/// the scene's BVH and its map's sampler (the truth shadows the map too,
/// whatever the frame's mode).
pub struct Occluders {
    pub bvh: Bvh,
    pub env: Option<EnvSampler>,
}

impl Occluders {
    /// Those of `scene` under `env`.
    pub fn new(
        scene: &crate::scene::Scene,
        env: Option<&crate::env::Environment>,
    ) -> Result<Occluders, crate::bvh::BvhError> {
        Ok(Occluders {
            bvh: Bvh::from_scene(scene)?,
            env: env.map(|e| EnvSampler::new(&e.cube)),
        })
    }

    /// The exact reference's occlusion ([`Samples::Reference`]).
    pub fn exact(&self) -> Occlusion<'_> {
        Occlusion {
            bvh: &self.bvh,
            env: self.env.as_ref(),
            samples: Samples::Reference,
            turn: UNTURNED,
        }
    }
}

/// Per channel `sum V f / sum f` (`channel_ratios` in the shader).
pub fn channel_ratios(lit: [f64; 3], total: [f64; 3], blocked: bool) -> [f64; 3] {
    if !blocked {
        return [1.0; 3];
    }
    std::array::from_fn(|c| {
        if total[c] > 0.0 {
            lit[c] / total[c]
        } else {
            1.0
        }
    })
}

/// Point `i` of the R3 sequence shifted by `shift`.
pub fn r3_point(i: u32, shift: DVec3) -> DVec3 {
    (shift
        + DVec3::new(
            lattice_coord(i, 3_518_319_155),
            lattice_coord(i, 2_882_110_345),
            lattice_coord(i, 2_360_945_575),
        ))
    .fract()
}

/// The sample-shift keys of the environment's rays (`ENV_SHADOW_KEY`,
/// `ENV_LOBE_SHADOW_KEY` in the shader).
const ENV_SHADOW_KEY: u32 = 0x51ed5;
const ENV_LOBE_SHADOW_KEY: u32 = 0x10be5;

impl Occlusion<'_> {
    /// The same, under a map turned by the cosine and sine `turn`.
    pub fn turned(self, turn: (f64, f64)) -> Self {
        Occlusion { turn, ..self }
    }

    fn rng(px: (u32, u32), key: u32) -> Rng {
        Rng::new(((px.1 as u64) << 32 | px.0 as u64) ^ (key as u64) << 20)
    }

    /// The visibility ratios `(V_E, V_S)` of rectangle light `light`
    /// (index `key`) at the receiver seen in pixel `px`
    /// (`area_visibility` in shaders/inc/visibility.glsl).
    pub fn area_visibility(
        &self,
        light: &Emitter,
        x: &Receiver,
        px: (u32, u32),
        key: u32,
    ) -> [f64; 2] {
        let (corner, e1, e2) = (light.corner(), light.edge1(), light.edge2());
        let nl = e1.cross(e2).normalize();
        let points: Vec<DVec2> = match self.samples {
            Samples::Twin { count, width, seed } => {
                let shift = sample_shift(px, width, key, seed);
                (0..count).map(|i| r2_point(i, shift)).collect()
            }
            Samples::Reference => {
                let g = REFERENCE_GRID;
                let mut rng = Self::rng(px, key);
                (0..g * g)
                    .map(|k| {
                        let (i, j) = (k % g, k / g);
                        DVec2::new(
                            (i as f64 + rng.uniform()) / g as f64,
                            (j as f64 + rng.uniform()) / g as f64,
                        )
                    })
                    .collect()
            }
        };
        let (mut lit, mut total) = ([0.0; 2], [0.0; 2]);
        let mut blocked = false;
        for uv in points {
            let w = corner + uv.x * e1 + uv.y * e2 - x.p;
            let dist = w.length();
            let d = w / dist;
            let (cl, cn) = (-nl.dot(d), x.n.dot(d));
            if !(cl > 0.0 && cn > 0.0) {
                continue;
            }
            let g = cl / (dist * dist);
            let f = [cn * g, lobe_power(x.r.dot(d), x.shininess) * g];
            total = [total[0] + f[0], total[1] + f[1]];
            if segment_visible(self.bvh, x, d, dist) {
                lit = [lit[0] + f[0], lit[1] + f[1]];
            } else {
                blocked = true;
            }
        }
        if !blocked {
            return [1.0, 1.0];
        }
        let ve = if total[0] > 0.0 {
            lit[0] / total[0]
        } else {
            1.0
        };
        [
            ve,
            if total[1] > 0.0 {
                lit[1] / total[1]
            } else {
                ve
            },
        ]
    }

    /// A punctual light's visibility, 0 or 1: one ray to its position,
    /// or against a directional light's travel.
    pub fn punctual_visibility(&self, light: &PunctualLight, x: &Receiver) -> f64 {
        let (w, dist) = match light.kind {
            Punctual::Directional { direction } => (-direction, INFINITE_RAY),
            _ => {
                let w = light.position - x.p;
                (w, w.length())
            }
        };
        if segment_visible(self.bvh, x, w.normalize(), dist) {
            1.0
        } else {
            0.0
        }
    }

    /// The uniform points of one environment term, each with its alias
    /// draw: the shader's shifted lattice and hashed draws, or independent
    /// draws.
    fn env_points(&self, px: (u32, u32), key: u32, dims: usize) -> Vec<(DVec3, f64)> {
        match self.samples {
            Samples::Twin { count, width, seed } => {
                let pixel = pcg_hash(px.1.wrapping_mul(width).wrapping_add(px.0));
                let a = sample_shift(px, width, key, seed);
                let shift = if dims == 3 {
                    DVec3::new(a.x, a.y, sample_shift(px, width, key + 1, seed).x)
                } else {
                    DVec3::new(a.x, a.y, 0.0)
                };
                (0..count)
                    .map(|i| {
                        let u = if dims == 3 {
                            r3_point(i, shift)
                        } else {
                            r2_point(i, shift.truncate()).extend(0.0)
                        };
                        (u, alias_draw(pixel, seed, i))
                    })
                    .collect()
            }
            Samples::Reference => {
                let mut rng = Self::rng(px, key);
                (0..REFERENCE_ENV_SAMPLES)
                    .map(|_| {
                        let u = DVec3::new(rng.uniform(), rng.uniform(), rng.uniform());
                        (u, rng.uniform())
                    })
                    .collect()
            }
        }
    }

    /// The environment's visibility ratios per channel for `E_env`
    /// (`env_visibility` in the shader); 1 without a sampler.
    pub fn env_visibility(&self, x: &Receiver, px: (u32, u32)) -> [f64; 3] {
        let Some(sampler) = self.env else {
            return [1.0; 3];
        };
        let (mut lit, mut total, mut blocked) = ([0.0; 3], [0.0; 3], false);
        let n_map = env_to_map(x.n, self.turn);
        for (u, keep) in self.env_points(px, ENV_SHADOW_KEY, 3) {
            let smp = sampler.sample(u, keep);
            let c = n_map.dot(smp.w);
            if !(c > 0.0) {
                continue;
            }
            let l = sampler.radiance[smp.texel];
            let f: [f64; 3] = std::array::from_fn(|k| l[k] * c / smp.pdf);
            let world = env_to_world(smp.w, self.turn);
            let reached = segment_visible(self.bvh, x, world, INFINITE_RAY);
            add_sample(f, reached, &mut lit, &mut total, &mut blocked);
        }
        channel_ratios(lit, total, blocked)
    }

    /// The same for `S_env`, directions from the lobe about `R`
    /// (`env_lobe_visibility`).
    pub fn env_lobe_visibility(&self, x: &Receiver, px: (u32, u32)) -> [f64; 3] {
        let Some(sampler) = self.env else {
            return [1.0; 3];
        };
        // The lobe's frame in the map's frame, as the shader.
        let (r, n_map) = (env_to_map(x.r, self.turn), env_to_map(x.n, self.turn));
        let a = if r.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let tx = r.cross(a).normalize();
        let ty = r.cross(tx);
        let s = x.shininess;
        let (mut lit, mut total, mut blocked) = ([0.0; 3], [0.0; 3], false);
        for (u, _) in self.env_points(px, ENV_LOBE_SHADOW_KEY, 2) {
            let z = u.x.max(1e-30).powf(1.0 / (s + 1.0));
            let sr = (1.0 - z * z).max(0.0).sqrt();
            let phi = std::f64::consts::TAU * u.y;
            let d = (sr * phi.cos() * tx + sr * phi.sin() * ty + z * r).normalize();
            if !(n_map.dot(d) > 0.0) {
                continue;
            }
            let f = sampler.radiance[sampler.texel_of(d)];
            let world = env_to_world(d, self.turn);
            let reached = segment_visible(self.bvh, x, world, INFINITE_RAY);
            add_sample(f, reached, &mut lit, &mut total, &mut blocked);
        }
        channel_ratios(lit, total, blocked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The offset moves each coordinate off the surface on the side of n
    /// by 256 f32 ulps (1/65536 of n near zero), and the moved point is
    /// on n's side of the plane through p.
    #[test]
    fn offset_ray_leaves_the_surface_on_the_normals_side() {
        let mut rng = Rng::new(5);
        for _ in 0..10_000 {
            let p = DVec3::new(
                rng.range(-50.0, 50.0),
                rng.range(-50.0, 50.0),
                rng.range(-50.0, 50.0),
            )
            .as_vec3()
            .as_dvec3();
            let n = rng.unit_vector();
            let o = offset_ray(p, n);
            assert!((o - p).dot(n) > 0.0, "{p} {n}");
            // At most 256 ulps of the largest coordinate (2^-23 relative
            // each), or 1/65536 near zero.
            let bound = (256.0 * p.abs().max_element() * 2f64.powi(-23)).max(1.0 / 65536.0) * 2.0;
            assert!((o - p).length() < bound, "{p} {n} {}", (o - p).length());
        }
    }

    /// The R2 points of a shifted lattice are equidistributed: the mean of
    /// a smooth function over 4096 of them is within 1e-3 of its integral.
    #[test]
    fn r2_points_integrate_smooth_functions() {
        let shift = sample_shift((3, 7), 64, 2, 1);
        let f = |p: DVec2| (std::f64::consts::PI * p.x).sin() * (1.0 + p.y * p.y);
        let mean = (0..4096).map(|i| f(r2_point(i, shift))).sum::<f64>() / 4096.0;
        let exact = 2.0 / std::f64::consts::PI * (4.0 / 3.0);
        assert!((mean - exact).abs() < 1e-3, "{mean} vs {exact}");
    }
}
