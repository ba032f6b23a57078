//! A rendered frame's error against a reference computed in f64 from the
//! G-buffer values the lighting pass read (docs/math.md section 10): the
//! per-pixel relative error, its summary figures, and a false-colour image
//! of it with a colour bar and its scale. What `render --error-vs` prints
//! and writes, and what the GPU tests' oracle is. It reads a frame
//! through [`Aovs`] only, so that nothing here depends on the GPU layer.

use crate::env::Environment;
use crate::scene::Scene;
use crate::shading::shade::{Incident, SurfaceMaterial, shade};
use crate::shading::{Lobe, point_light::punctual_kernels};
use crate::technique::{AreaMethod, evaluate_area};
use crate::technique::{EnvMethod, EnvPhongMethod, TexturedMethod, evaluate_textured};

/// What a reference reads of a rendered frame: its width and the AOVs the
/// lighting pass read (`render::Frame` implements it), one `[f32; 4]` per
/// pixel, row-major.
pub trait Aovs {
    fn width(&self) -> u32;
    /// Linear HDR radiance (what is compared).
    fn beauty(&self) -> &[[f32; 4]];
    /// World position (w: 1 covered, 0 background).
    fn position(&self) -> &[[f32; 4]];
    /// Shading normal (w: the geometric normal's first octahedral coordinate).
    fn normal(&self) -> &[[f32; 4]];
    /// Albedo and ambient occlusion (w).
    fn albedo(&self) -> &[[f32; 4]];
    /// Specular colour and shininess (w).
    fn specular(&self) -> &[[f32; 4]];
    /// Emitted radiance (w: the geometric normal's second octahedral coordinate).
    fn emission(&self) -> &[[f32; 4]];
}

/// The environment's light a reference computes: its map, the diffuse
/// method for `E_env` and the glossy one for `S_env` (`None`: left out).
#[derive(Clone, Copy)]
pub struct EnvLight<'a> {
    pub env: &'a Environment,
    pub diffuse: Option<EnvMethod>,
    pub glossy: Option<EnvPhongMethod>,
    /// The map's turn about +y as a cosine and sine
    /// ([`crate::env::rotation`]; the frame's `env_rotation_deg`).
    pub turn: (f64, f64),
}

impl<'a> EnvLight<'a> {
    /// The diffuse term alone, by `method`.
    pub fn diffuse(env: &'a Environment, method: EnvMethod) -> Self {
        EnvLight {
            env,
            diffuse: Some(method),
            glossy: None,
            turn: crate::env::rotation::UNTURNED,
        }
    }
}
use super::surface::Surface;
use super::visibility::{Occlusion, Receiver};
use crate::env::rotation::env_to_map;

/// The outgoing radiance at pixel `i` of `frame` (whose G-buffer AOVs were
/// read back) by `area` for the scene's rectangle lights (its Lambert
/// method for `E`, itself for the lobe; punctual lights exactly) and `env`
/// for the environment (diffuse and glossy): section 9's composition, in f64. `None` leaves that
/// light out. A method that cannot evaluate a pixel contributes 0 there.
/// Monte Carlo methods draw the same samples at every pixel (seed 0); see
/// [`reference_image`] for independent ones.
pub fn reference_radiance(
    frame: &(dyn Aovs + Sync),
    i: usize,
    scene: &Scene,
    area: Option<AreaMethod>,
    env: Option<EnvLight<'_>>,
) -> [f64; 3] {
    radiance_at(frame, i, scene, (area, None), env, None, 0)
}

/// [`reference_radiance`] with the textured rectangles by `textured`
/// (docs/math.md section 17; `None` leaves them out, as the untextured
/// ones without `area`).
pub fn reference_radiance_textured(
    frame: &(dyn Aovs + Sync),
    i: usize,
    scene: &Scene,
    area: Option<AreaMethod>,
    textured: Option<TexturedMethod>,
    env: Option<EnvLight<'_>>,
) -> [f64; 3] {
    radiance_at(frame, i, scene, (area, textured), env, None, 0)
}

/// [`reference_radiance`] of every pixel in `pixels` (all pixels if
/// `None`; background pixels are 0), on two threads, pixel `i` seeding
/// Monte Carlo with `i` so that its noise is independent between pixels;
/// with `shadow`, each rectangle and punctual light scaled by its
/// visibility from the pixel (docs/math.md section 12.2).
pub fn reference_image(
    frame: &(dyn Aovs + Sync),
    scene: &Scene,
    area: Option<AreaMethod>,
    env: Option<EnvLight<'_>>,
    shadow: Option<Occlusion<'_>>,
    pixels: Option<&[usize]>,
) -> Vec<[f64; 3]> {
    reference_image_textured(frame, scene, (area, None), env, shadow, pixels)
}

/// [`reference_image`] with the textured rectangles by the second method
/// of `methods` (see [`reference_radiance_textured`]).
pub fn reference_image_textured(
    frame: &(dyn Aovs + Sync),
    scene: &Scene,
    methods: (Option<AreaMethod>, Option<TexturedMethod>),
    env: Option<EnvLight<'_>>,
    shadow: Option<Occlusion<'_>>,
    pixels: Option<&[usize]>,
) -> Vec<[f64; 3]> {
    let all: Vec<usize>;
    let pixels = match pixels {
        Some(p) => p,
        None => {
            all = (0..frame.position().len()).collect();
            &all
        }
    };
    let one = |&i: &usize| {
        if frame.position()[i][3] == 1.0 {
            radiance_at(frame, i, scene, methods, env, shadow, i as u64)
        } else {
            [0.0; 3]
        }
    };
    let (lo, hi) = pixels.split_at(pixels.len() / 2);
    std::thread::scope(|s| {
        let a = s.spawn(|| lo.iter().map(one).collect::<Vec<_>>());
        let b: Vec<[f64; 3]> = hi.iter().map(one).collect();
        let mut v = a.join().expect("reference thread");
        v.extend(b);
        v
    })
}

fn radiance_at(
    frame: &(dyn Aovs + Sync),
    i: usize,
    scene: &Scene,
    methods: (Option<AreaMethod>, Option<TexturedMethod>),
    env: Option<EnvLight<'_>>,
    shadow: Option<Occlusion<'_>>,
    seed: u64,
) -> [f64; 3] {
    let px = (i as u32 % frame.width(), i as u32 / frame.width());
    surface_radiance(
        &Surface::of_frame(frame, i),
        px,
        scene,
        methods,
        env,
        shadow,
        seed,
    )
}

/// The outgoing radiance toward the camera of surface `x` seen in pixel
/// `px` (which draws the shadow reference's samples): section 9's
/// composition in f64, each light by the methods given, `None` left out.
pub fn surface_radiance(
    surf: &Surface,
    px: (u32, u32),
    scene: &Scene,
    (area, textured): (Option<AreaMethod>, Option<TexturedMethod>),
    env: Option<EnvLight<'_>>,
    shadow: Option<Occlusion<'_>>,
    seed: u64,
) -> [f64; 3] {
    let (p, n) = (surf.p, surf.n);
    let shininess = surf.shininess;
    // As the shader: the camera's position rounded to f32.
    let mut camera = scene.camera.clone();
    camera.position = camera.position.as_vec3().as_dvec3();
    camera.target = camera.target.as_vec3().as_dvec3();
    let to_eye = camera.to_eye(p);
    let r = (-to_eye) - 2.0 * (-to_eye).dot(n) * n;
    let mut incident = Incident::default();
    let add = |acc: &mut [f64; 3], v: [f64; 3], k: f64| {
        for c in 0..3 {
            acc[c] += k * v[c];
        }
    };
    let x = Receiver {
        p,
        ng: surf.ng,
        n,
        r,
        shininess,
        eye: camera.position,
    };
    if area.is_some() || textured.is_some() {
        let lobe = Some(Lobe { r, shininess });
        for (k, l) in scene.lights.iter().enumerate() {
            let (e, s) = match (l.texture(), area, textured) {
                (Some(_), _, Some(t)) => (
                    evaluate_textured(t.irradiance_method(), l, p, n, None).ok(),
                    t.is_phong()
                        .then(|| evaluate_textured(t, l, p, n, lobe).ok())
                        .flatten(),
                ),
                (None, Some(m), _) => (
                    evaluate_area(m.irradiance_method(), l, p, n, None, seed).ok(),
                    m.is_phong()
                        .then(|| evaluate_area(m, l, p, n, lobe, seed).ok())
                        .flatten(),
                ),
                _ => continue,
            };
            let lit = |v: &Option<crate::shading::Estimate>| {
                v.as_ref().is_some_and(|v| v.rgb.iter().any(|&c| c > 0.0))
            };
            let vis = match shadow {
                Some(o) if lit(&e) || lit(&s) => o.area_visibility(l, &x, px, k as u32),
                _ => [1.0, 1.0],
            };
            if let Some(e) = e {
                add(&mut incident.e_area, e.rgb, vis[0]);
            }
            if let Some(s) = s {
                add(&mut incident.s_area, s.rgb, vis[1]);
            }
        }
        // Punctual lights are shaded with the untextured method's frame.
        for l in scene.punctual_lights.iter().filter(|_| area.is_some()) {
            let (ke, ks) = punctual_kernels(l.kind, l.position, p, n, r, shininess);
            let vis = match shadow {
                Some(o) if ke > 0.0 || ks > 0.0 => o.punctual_visibility(l, &x),
                _ => 1.0,
            };
            add(&mut incident.e_area, l.intensity, ke * vis);
            if area.is_some_and(|m| m.is_phong()) {
                add(&mut incident.s_area, l.intensity, ks * vis);
            }
        }
    }
    if let (Some(light), Some(e)) = (env, scene.environment.as_ref()) {
        incident.env_intensity = e.intensity;
        if let Some(m) = light.diffuse {
            let n_map = env_to_map(n, light.turn);
            incident.e_env = light
                .env
                .evaluate(m, n_map, seed)
                .map_or([0.0; 3], |x| x.rgb);
            if let Some(o) = shadow.filter(|_| incident.e_env.iter().any(|&c| c > 0.0)) {
                let v = o.env_visibility(&x, px);
                incident.e_env = std::array::from_fn(|c| incident.e_env[c] * v[c]);
            }
        }
        // As the shader: no glossy term without a specular colour.
        if let Some(m) = light
            .glossy
            .filter(|_| surf.specular.iter().any(|&c| c != 0.0))
        {
            incident.s_env = light
                .env
                .prepare_lobe(m)
                .and_then(|p| {
                    let t = light.turn;
                    p.eval(env_to_map(n, t), env_to_map(r, t), shininess, seed)
                })
                .map_or([0.0; 3], |x| x.rgb);
            if let Some(o) = shadow.filter(|_| incident.s_env.iter().any(|&c| c > 0.0)) {
                // At the shininess the shader takes S_env at (rounded, clamped).
                let s_env = shininess
                    .round()
                    .clamp(0.0, crate::shading::env_phong::MAX_SHININESS as f64);
                let v = o.env_lobe_visibility(
                    &Receiver {
                        shininess: s_env,
                        ..x
                    },
                    px,
                );
                incident.s_env = std::array::from_fn(|c| incident.s_env[c] * v[c]);
            }
        }
    }
    shade(
        &SurfaceMaterial {
            albedo: surf.albedo,
            specular: surf.specular,
            shininess,
            occlusion: surf.occlusion,
            emission: surf.emission,
        },
        &incident,
    )
}

/// A frame's error against a reference image (docs/math.md section 10).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ErrorSummary {
    /// `sqrt(mean e_i^2)` over covered pixels, `e_i` the pixel's relative error.
    pub rel_rms: f64,
    pub rel_p99: f64,
    pub rel_max: f64,
    /// `10 log10(peak^2 / MSE)`, peak the reference's largest value, MSE
    /// over covered pixels and channels.
    pub psnr_db: f64,
    /// The reference, as methods are written on the CLI.
    pub reference: String,
    /// Covered pixels compared.
    pub pixels: usize,
}

/// A pixel's relative error `max_c |x_c - r_c| / (|r_c| + floor)`
/// (docs/math.md section 10).
pub fn pixel_error(x: [f64; 3], r: &[f64; 3], floor: f64) -> f64 {
    (0..3)
        .map(|c| (x[c] - r[c]).abs() / (r[c].abs() + floor))
        .fold(0.0, f64::max)
}

/// Per-pixel relative errors `e_i = max_c |g - r| / (|r| + 1e-3 peak)` of
/// `frame`'s HDR image against `reference` (one value per pixel, covered
/// pixels only; the floor judges dark pixels against the image's scale),
/// `None` for background, and the summary.
pub fn frame_error(
    frame: &(dyn Aovs + Sync),
    reference: &[[f64; 3]],
    name: &str,
) -> (Vec<Option<f64>>, ErrorSummary) {
    let covered = |i: usize| frame.position()[i][3] == 1.0;
    image_error(
        frame.beauty(),
        reference,
        &covered,
        reference_peak(reference, &covered),
        name,
    )
}

/// The largest channel of `reference` over the pixels `covered` selects:
/// the scale of [`image_error`]'s floor.
pub fn reference_peak(reference: &[[f64; 3]], covered: &dyn Fn(usize) -> bool) -> f64 {
    (0..reference.len())
        .filter(|&i| covered(i))
        .flat_map(|i| reference[i])
        .fold(0.0f64, f64::max)
}

/// [`frame_error`] of an HDR image over the pixels `covered` selects,
/// the floor `1e-3 peak` and the PSNR's peak given (a region of an image
/// is judged against the whole image's scale).
pub fn image_error(
    beauty: &[[f32; 4]],
    reference: &[[f64; 3]],
    covered: &dyn Fn(usize) -> bool,
    peak: f64,
    name: &str,
) -> (Vec<Option<f64>>, ErrorSummary) {
    let floor = 1e-3 * peak;
    let mut per_pixel = vec![None; reference.len()];
    let mut errs = Vec::new();
    let mut sq = 0.0;
    let mut count = 0usize;
    for (i, r) in reference.iter().enumerate() {
        if !covered(i) {
            continue;
        }
        let g = beauty[i];
        let x = [g[0] as f64, g[1] as f64, g[2] as f64];
        sq += (0..3).map(|c| (x[c] - r[c]).powi(2)).sum::<f64>();
        let e = pixel_error(x, r, floor);
        count += 3;
        per_pixel[i] = Some(e);
        errs.push(e);
    }
    errs.sort_by(|a, b| a.total_cmp(b));
    let pick = |q: f64| {
        errs.get(((errs.len() as f64 - 1.0) * q).round() as usize)
            .copied()
            .unwrap_or(0.0)
    };
    let mse = sq / count.max(1) as f64;
    let summary = ErrorSummary {
        rel_rms: (errs.iter().map(|e| e * e).sum::<f64>() / errs.len().max(1) as f64).sqrt(),
        rel_p99: pick(0.99),
        rel_max: errs.last().copied().unwrap_or(0.0),
        psnr_db: if mse > 0.0 {
            10.0 * (peak * peak / mse).log10()
        } else {
            f64::INFINITY
        },
        reference: name.to_string(),
        pixels: errs.len(),
    };
    (per_pixel, summary)
}

/// The false-colour scale: `log10 e` from `LOG_LO` (dark blue) to `LOG_HI`
/// (white through yellow and red).
const LOG_LO: f64 = -7.0;
const LOG_HI: f64 = 0.0;

/// A colour ramp over `[0, 1]`: blue, cyan, green, yellow, red, white.
fn ramp(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 6] = [
        [0.05, 0.05, 0.35],
        [0.0, 0.6, 0.9],
        [0.1, 0.75, 0.2],
        [0.95, 0.85, 0.1],
        [0.85, 0.1, 0.1],
        [1.0, 1.0, 1.0],
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    std::array::from_fn(|c| ((STOPS[k][c] * (1.0 - f) + STOPS[k + 1][c] * f) * 255.0).round() as u8)
}

/// 3x5 glyphs for the scale's labels.
fn glyph(ch: char) -> [u8; 5] {
    match ch {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'e' => [0, 7, 7, 4, 7],
        '-' => [0, 0, 7, 0, 0],
        _ => [0; 5],
    }
}

/// The error image: each covered pixel coloured by `log10 e` on the ramp
/// (background grey), and below it a colour bar from `1e-7` to `1e0` with
/// a tick and a label at every decade.
pub fn error_image(per_pixel: &[Option<f64>], width: u32, height: u32) -> image::RgbImage {
    let bar = 28u32;
    let mut img =
        image::RgbImage::from_pixel(width.max(96), height + bar, image::Rgb([40, 40, 40]));
    let t_of = |e: f64| (e.max(1e-300).log10() - LOG_LO) / (LOG_HI - LOG_LO);
    for y in 0..height {
        for x in 0..width {
            if let Some(e) = per_pixel[(y * width + x) as usize] {
                img.put_pixel(x, y, image::Rgb(ramp(t_of(e))));
            }
        }
    }
    let w = img.width();
    let (x0, x1) = (8u32, w - 8);
    for x in x0..x1 {
        let t = (x - x0) as f64 / (x1 - x0 - 1) as f64;
        for y in height + 3..height + 11 {
            img.put_pixel(x, y, image::Rgb(ramp(t)));
        }
    }
    let decades = (LOG_HI - LOG_LO) as i32;
    // Labels 16 pixels wide: every decade where they fit, else every other.
    let spacing = (x1 - x0) as f64 / decades as f64;
    let every = (18.0 / spacing).ceil().max(1.0) as i32;
    for k in 0..=decades {
        let x = x0 + ((x1 - x0 - 1) as f64 * k as f64 / decades as f64).round() as u32;
        for y in height + 11..height + 14 {
            img.put_pixel(x, y, image::Rgb([230, 230, 230]));
        }
        if k % every != 0 {
            continue;
        }
        let label = format!("1e{}", LOG_LO as i32 + k);
        let lw = label.len() as u32 * 4;
        let lx = x.saturating_sub(lw / 2).min(w - lw);
        for (n, ch) in label.chars().enumerate() {
            for (row, bits) in glyph(ch).iter().enumerate() {
                for col in 0..3 {
                    if bits & (4 >> col) != 0 {
                        img.put_pixel(
                            lx + n as u32 * 4 + col,
                            height + 16 + row as u32,
                            image::Rgb([230, 230, 230]),
                        );
                    }
                }
            }
        }
    }
    img
}
