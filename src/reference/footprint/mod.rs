//! The pixel's reference (docs/math.md section 10.2): the f64 reference
//! shading integrated over each pixel's footprint with the reconstruction
//! filter `render --spp` draws from, the geometry found by rays through
//! the scene's own triangles ([`SceneSurfaces`]), not the G-buffer. What
//! `render --error-vs exact --footprint M` and the picture panel of
//! `report gpu-error` measure an accumulated frame against.
//!
//! Each pixel is the mean of `M x M` rays, one uniform point in each cell
//! of a grid of the unit square ([`footprint_points`]), each coordinate
//! carried through the filter's inverse distribution
//! ([`PixelFilter::inverse_cdf`]): a stratified estimate of the
//! filter-weighted mean over the pixel. A pixel whose
//! footprint's `(M + 1)^2` lattice (corners included: [`footprint_lattice`])
//! sees more than one surface (some rays miss, several objects, or a step
//! off the first hit's tangent plane) is a silhouette pixel, and is shaded
//! at `(4M)^2` rays instead: there the integrand jumps, and stratified
//! error falls as `M^-1.5` across an edge, against `M^-2` or better where
//! the shading is smooth.

use super::image::{EnvLight, ErrorSummary, image_error, reference_peak, surface_radiance};
use super::surface::{SceneSurfaces, SurfaceHit};
use super::visibility::{Occlusion, Receiver};
use crate::pixel_filter::PixelFilter;
use crate::scene::Scene;
use crate::technique::{AreaMethod, TexturedMethod};
use glam::DVec3;

/// How finely a pixel's footprint is integrated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// `M`: rays per pixel are `M x M` (`(4M)^2` on silhouettes).
    pub grid: u32,
    pub filter: PixelFilter,
}

/// Silhouette pixels are traced again at this many times `M` per axis.
pub const SILHOUETTE_REFINE: u32 = 4;

/// What a pixel's footprint covers, for the error by region.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Region {
    /// No ray hit anything.
    Background,
    /// The rays saw more than one surface (or a surface and the
    /// background); a fold or crease of one object steeper than about 30
    /// degrees within the footprint counts as one too.
    Silhouette,
    /// One surface, where a rectangle light is partly blocked at the
    /// pixel's central ray (its exact visibility strictly between 0.001 and
    /// 0.999; the map's light, blocked somewhere almost everywhere, does
    /// not count).
    Penumbra,
    /// One surface, each rectangle light wholly seen or wholly blocked at
    /// its central ray.
    Interior,
}

impl Region {
    pub const MEASURED: [Region; 3] = [Region::Silhouette, Region::Penumbra, Region::Interior];
    pub fn name(self) -> &'static str {
        match self {
            Region::Background => "background",
            Region::Silhouette => "silhouette",
            Region::Penumbra => "penumbra",
            Region::Interior => "interior",
        }
    }
}

/// The reference image of a frame: per pixel (row-major) the filtered
/// radiance, the fraction of the filter's weight on surfaces, and the region.
#[derive(Clone, Debug)]
pub struct FootprintImage {
    pub width: u32,
    pub radiance: Vec<[f64; 3]>,
    pub coverage: Vec<f64>,
    pub region: Vec<Region>,
    /// Per pixel and channel, an estimate of `radiance`'s standard error
    /// by collapsed strata: the rays of each grid row paired with their
    /// right-hand neighbours, `sqrt(sum (y_a - y_b)^2 n / 2P) / n` over the
    /// `P` pairs (an odd row's last ray unpaired; NaN at one ray a pixel).
    /// A smooth gradient between the two cells of a pair counts as noise,
    /// so it errs high: a bound on the stratified estimate's error more
    /// than a measure of it.
    pub std_error: Vec<[f64; 3]>,
    /// Rays shaded in all.
    pub rays: usize,
}

/// The lights a footprint reference shades, as [`super::image`] names them.
#[derive(Clone, Copy)]
pub struct Lights<'a> {
    pub area: Option<AreaMethod>,
    pub textured: Option<TexturedMethod>,
    pub env: Option<EnvLight<'a>>,
    /// Exact visibility ([`super::visibility::Occluders::exact`]), or unshadowed.
    pub shadow: Option<Occlusion<'a>>,
}

/// The image points (pixels from the top-left corner) of pixel `(x, y)`'s
/// `g x g` rays through `filter`: one uniform point in each cell of a
/// `g x g` grid of the unit square (stratified: the pixel's own random
/// stream, `seed`), each coordinate through the filter's inverse
/// distribution. Unbiased for the filter-weighted mean; across a straight
/// edge its error falls as `g^-1.5`, where the cells' centres would leave
/// an error of up to `1 / 2g` on an edge along the grid.
pub fn footprint_points(x: u32, y: u32, g: u32, filter: PixelFilter, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = crate::rng::Rng::new(seed);
    (0..g * g)
        .map(|k| {
            let u = [k % g, k / g].map(|a| (a as f64 + rng.uniform()) / g as f64);
            [
                x as f64 + 0.5 + filter.inverse_cdf(u[0]),
                y as f64 + 0.5 + filter.inverse_cdf(u[1]),
            ]
        })
        .collect()
}

/// The `(g + 1) x (g + 1)` lattice of pixel `(x, y)`'s footprint, its
/// corners included: the points that decide whether a pixel is a
/// silhouette. A straight edge that crosses a footprint leaves a corner
/// on each side of it (a convex polygon is the hull of its corners), so no
/// such crossing is missed; a surface thinner than the lattice's spacing
/// can be.
pub fn footprint_lattice(x: u32, y: u32, g: u32, filter: PixelFilter) -> Vec<[f64; 2]> {
    let n = g + 1;
    (0..n * n)
        .map(|k| {
            let u = [k % n, k / n].map(|a| a as f64 / g as f64);
            [
                x as f64 + 0.5 + filter.inverse_cdf(u[0]),
                y as f64 + 0.5 + filter.inverse_cdf(u[1]),
            ]
        })
        .collect()
}

/// Whether the hits of one pixel's rays lie on more than one surface:
/// some rays miss and some hit, they hit several objects, or a hit lies
/// off the first hit's tangent plane by more than half its distance from
/// it (a fold or an overlap of one object; a curved surface within a
/// pixel stays well inside that).
pub fn sees_several_surfaces(hits: &[Option<SurfaceHit>]) -> bool {
    let Some(first) = hits.iter().flatten().next() else {
        return false;
    };
    hits.iter().any(|h| match h {
        None => true,
        Some(h) => {
            let d = h.surface.p - first.surface.p;
            h.object != first.object || d.dot(first.surface.ng).abs() > 0.5 * d.length()
        }
    })
}

/// The footprint reference of `scene` at `width x height` (see the module
/// docs); `background` gives the radiance a ray that hits nothing sees
/// (its unit direction). Shading runs on two threads, the rays of the
/// image interleaved between them; each ray draws its own Monte Carlo and
/// shadow samples (the exact reference seeds its shadow draws from the
/// pixel it is given: each ray is given its own).
pub fn footprint_image(
    scene: &Scene,
    surfaces: &SceneSurfaces,
    (width, height): (u32, u32),
    fp: Footprint,
    lights: Lights<'_>,
    background: &(dyn Fn(DVec3) -> [f64; 3] + Sync),
) -> FootprintImage {
    let camera = &scene.camera;
    let trace = |at: [f64; 2]| {
        let (o, d) = camera.image_ray((width, height), at);
        (d, surfaces.trace(o, d))
    };
    // Geometry first (cheap): each pixel's lattice decides whether its
    // footprint is traced at M x M or, on a silhouette, (4M)^2.
    let pixels = (width * height) as usize;
    let rays: Vec<Vec<(DVec3, Option<SurfaceHit>)>> = (0..pixels)
        .map(|i| {
            let (x, y) = (i as u32 % width, i as u32 / width);
            let lattice: Vec<Option<SurfaceHit>> = footprint_lattice(x, y, fp.grid, fp.filter)
                .into_iter()
                .map(|at| trace(at).1)
                .collect();
            let edge = sees_several_surfaces(&lattice);
            let g = if edge {
                fp.grid * SILHOUETTE_REFINE
            } else {
                fp.grid
            };
            footprint_points(x, y, g, fp.filter, i as u64)
                .into_iter()
                .map(trace)
                .collect()
        })
        .collect();
    let silhouette: Vec<bool> = rays
        .iter()
        .map(|r| r.len() > (fp.grid * fp.grid) as usize)
        .collect();
    let tasks: Vec<(usize, usize)> = rays
        .iter()
        .enumerate()
        .flat_map(|(i, r)| (0..r.len()).map(move |k| (i, k)))
        .collect();
    let methods = (lights.area, lights.textured);
    // Even tasks on one thread, odd on the other: silhouettes, 16 times
    // the rays of their neighbours, split evenly.
    let half = tasks.len().div_ceil(2);
    let order = |j: usize| {
        if j < half { 2 * j } else { 2 * (j - half) + 1 }
    };
    let interleaved = crate::parallel::parallel_map(tasks.len(), |j| {
        let t = order(j);
        let (i, k) = tasks[t];
        // The shadow reference's seed: this ray's own (pixel, ray) pair.
        let px = (i as u32, k as u32);
        match &rays[i][k] {
            (_, Some(h)) => surface_radiance(
                &h.surface,
                px,
                scene,
                methods,
                lights.env,
                lights.shadow,
                t as u64,
            ),
            (d, None) => background(*d),
        }
    });
    let mut shaded = vec![[0.0; 3]; tasks.len()];
    for (j, v) in interleaved.into_iter().enumerate() {
        shaded[order(j)] = v;
    }
    let mut out = FootprintImage {
        width,
        radiance: vec![[0.0; 3]; pixels],
        coverage: vec![0.0; pixels],
        region: vec![Region::Background; pixels],
        std_error: vec![[0.0; 3]; pixels],
        rays: tasks.len(),
    };
    let mut first = vec![0usize; pixels];
    for (t, &(i, k)) in tasks.iter().enumerate() {
        let n = rays[i].len() as f64;
        if k == 0 {
            first[i] = t;
        }
        for c in 0..3 {
            out.radiance[i][c] += shaded[t][c] / n;
        }
    }
    for i in 0..pixels {
        let (t0, n) = (first[i], rays[i].len());
        let g = (n as f64).sqrt().round() as usize;
        // Horizontal neighbours (2j, 2j + 1) of each row; an odd row's last
        // ray unpaired, the sum scaled to all n (one ray: no estimate).
        let pairs: Vec<(usize, usize)> = (0..g)
            .flat_map(|row| (0..g / 2).map(move |j| (row * g + 2 * j, row * g + 2 * j + 1)))
            .collect();
        out.std_error[i] = std::array::from_fn(|c| {
            if pairs.is_empty() {
                return f64::NAN;
            }
            let sum: f64 = pairs
                .iter()
                .map(|&(a, b)| (shaded[t0 + a][c] - shaded[t0 + b][c]).powi(2))
                .sum();
            (sum * n as f64 / (2 * pairs.len()) as f64).sqrt() / n as f64
        });
    }
    for (i, r) in rays.iter().enumerate() {
        let hits: Vec<Option<SurfaceHit>> = r.iter().map(|r| r.1).collect();
        out.coverage[i] = hits.iter().flatten().count() as f64 / hits.len() as f64;
        let (x, y) = (i as u32 % width, i as u32 / width);
        out.region[i] = if silhouette[i] {
            Region::Silhouette
        } else if out.coverage[i] == 0.0 {
            Region::Background
        } else {
            // The central ray, or where it misses a surface thinner than
            // the lattice, the first hit.
            let centre = trace([x as f64 + 0.5, y as f64 + 0.5]).1;
            match centre.or_else(|| hits.iter().flatten().next().copied()) {
                Some(h) if in_penumbra(scene, &h, (x, y), &lights) => Region::Penumbra,
                _ => Region::Interior,
            }
        };
    }
    out
}

/// A picture's error against its footprint reference: over every pixel a
/// surface covers at all, and by region, each judged against the whole
/// image's scale (the floor `1e-3 peak` of docs/math.md section 10).
#[derive(Clone, Debug, serde::Serialize)]
pub struct PictureError {
    #[serde(flatten)]
    pub all: ErrorSummary,
    /// [`Region::MEASURED`]'s, by name.
    pub regions: std::collections::BTreeMap<&'static str, ErrorSummary>,
    /// The reference's own uncertainty in the same measure: the RMS over
    /// the pixels of `max_c std_error_c / (|r_c| + 1e-3 peak)`, over all
    /// covered pixels (`"all"`) and per region. An error near it is the
    /// reference's noise, not the picture's.
    pub reference_noise: std::collections::BTreeMap<&'static str, f64>,
    /// `M`, the filter, and the rays the reference shaded.
    pub footprint: u32,
    pub filter: String,
    pub rays: usize,
}

/// `beauty` (an HDR image, row-major) against `reference`: the per-pixel
/// errors (`None` where nothing is covered) and the summaries.
pub fn picture_error(
    beauty: &[[f32; 4]],
    reference: &FootprintImage,
    fp: Footprint,
    name: &str,
) -> (Vec<Option<f64>>, PictureError) {
    let covered = |i: usize| reference.coverage[i] > 0.0;
    let peak = reference_peak(&reference.radiance, &covered);
    let (per_pixel, all) = image_error(beauty, &reference.radiance, &covered, peak, name);
    let regions = Region::MEASURED
        .iter()
        .map(|&r| {
            let is = |i: usize| reference.region[i] == r;
            (
                r.name(),
                image_error(beauty, &reference.radiance, &is, peak, name).1,
            )
        })
        .collect();
    let floor = 1e-3 * peak;
    let noise = |is: &dyn Fn(usize) -> bool| {
        let v: Vec<f64> = (0..reference.radiance.len())
            .filter(|&i| is(i))
            .map(|i| {
                let (r, s) = (reference.radiance[i], reference.std_error[i]);
                (0..3)
                    .map(|c| s[c] / (r[c].abs() + floor))
                    .fold(0.0, f64::max)
            })
            .collect();
        (v.iter().map(|e| e * e).sum::<f64>() / v.len().max(1) as f64).sqrt()
    };
    let mut reference_noise = std::collections::BTreeMap::new();
    reference_noise.insert("all", noise(&covered));
    for r in Region::MEASURED {
        reference_noise.insert(r.name(), noise(&|i| reference.region[i] == r));
    }
    let error = PictureError {
        all,
        regions,
        reference_noise,
        footprint: fp.grid,
        filter: fp.filter.to_string(),
        rays: reference.rays,
    };
    (per_pixel, error)
}

/// Whether any rectangle light is partly blocked from `h` (exact
/// visibility strictly between 0.001 and 0.999).
fn in_penumbra(scene: &Scene, h: &SurfaceHit, px: (u32, u32), lights: &Lights<'_>) -> bool {
    let Some(o) = lights.shadow else {
        return false;
    };
    let s = &h.surface;
    let x = Receiver {
        p: s.p,
        ng: s.ng,
        n: s.n,
        r: s.n,
        shininess: s.shininess,
        eye: scene.camera.position.as_vec3().as_dvec3(),
    };
    scene.lights.iter().zip(0u32..).any(|(l, k)| {
        let v = o.area_visibility(l, &x, px, k)[0];
        v > 1e-3 && v < 1.0 - 1e-3
    })
}

#[cfg(test)]
mod tests;
