//! HDR environments: loading (EXR, Radiance HDR, six faces), the cubemap,
//! and the precomputed data of every environment method (DCT coefficients,
//! SH coefficients, prefiltered irradiance maps), cached on disk.
//!
//! [`Environment::load`] is the entry point; each method's use of this
//! data is its technique's (`crate::technique::env`), and
//! `Environment::evaluate` gives the irradiance `E(n)` for an `EnvMethod`.

pub mod alias;
pub mod cache;
pub mod cubemap;
pub mod dct;
pub mod importance;
pub mod irradiance_direct;
mod keys;
pub mod load;
pub mod mix;
pub mod prefilter;
pub mod prefilter_plan;
mod replace;
pub mod resample;
pub mod rotation;
pub mod sh;
pub mod sky;
pub mod source;

use crate::shading::env_dct::{FaceCoefficients, FaceExactParts};
use crate::shading::env_reference::{env_reference, face_moments, row_moment_sums};
use crate::shading::env_sh::{SH_MAX_ORDER, sh_count};
use cache::Cache;
use cubemap::Cubemap;
use dct::DctImage;
use glam::DVec3;
use keys::{content_id, env_key, flatten, irradiance_key, read_source, unflatten};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use thiserror::Error;

/// Default cube face size `M`: 6 x 64^2 texels resolve everything an
/// irradiance (a low-pass quantity) sees, and match the experiments quoted in docs/math.md section 5.3.
pub const DEFAULT_CUBE_SIZE: usize = 64;
/// Largest cube face size accepted (6 x 1024^2 texels, ~150 MB of f64).
pub const MAX_CUBE_SIZE: usize = 1024;
/// Largest prefiltered irradiance map size accepted.
pub const MAX_IRRADIANCE_SIZE: usize = 256;

#[derive(Debug, Error)]
pub enum EnvError {
    /// A file that could not be read or decoded (each names the file).
    #[error(transparent)]
    Image(#[from] crate::image_io::ImageError),
    #[error("{0}")]
    Invalid(String),
}

/// Where an environment comes from.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum EnvSource {
    /// An equirectangular map (Mitsuba convention, see [`cubemap`]).
    Equirect(PathBuf),
    /// Six square faces in the order and orientation of [`cubemap`].
    Faces(Box<[PathBuf; 6]>),
    /// The procedural daylight sky of [`sky`], made at the cube's size.
    Sky(sky::Sky),
}

impl fmt::Display for EnvSource {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            EnvSource::Equirect(p) => write!(f, "{}", p.display()),
            EnvSource::Faces(ps) => write!(f, "{} (+5 faces)", ps[0].display()),
            EnvSource::Sky(sky) => write!(f, "{sky}"),
        }
    }
}

/// A loaded environment with everything its methods need.
#[derive(Debug)]
pub struct Environment {
    pub source: EnvSource,
    /// SHA-256 of the source file(s), hex.
    pub hash: String,
    /// A 64-bit fingerprint of the cube's size and texels, computed once:
    /// tells one map from another without comparing them (the renderer
    /// keys its GPU copies by it; in-memory maps have no `hash`).
    pub content_id: u64,
    pub cube: Cubemap,
    /// Full `M x M` coefficients of `L_f`, `L_f/|q|^4`, `(L_f - Lbar_f)/|q|^4`.
    pub radiance_dct: FaceCoefficients,
    pub folded_dct: FaceCoefficients,
    pub residual_dct: FaceCoefficients,
    pub exact: FaceExactParts,
    /// SH coefficients to order [`SH_MAX_ORDER`].
    pub sh: Vec<[f64; 3]>,
    /// Messages for the user (e.g. clamped negative texels).
    pub warnings: Vec<String>,
    /// Whether the precomputed data came from the cache.
    pub from_cache: bool,
    cache: Option<Cache>,
    irradiance_maps: Mutex<HashMap<usize, Arc<Vec<[f64; 3]>>>>,
    /// What the glossy methods derive from the cube (prefiltered cubes,
    /// block means), by key, made once per process.
    derived: Mutex<HashMap<String, Arc<Vec<[f64; 3]>>>>,
    /// The decoded source equirect (`env-reference-source`), kept once read.
    source_image: Mutex<Option<Arc<load::HdrImage>>>,
    /// [`row_moment_sums`] of the cube, made on the first exact
    /// evaluation.
    row_sums: std::sync::OnceLock<Vec<[DVec3; 3]>>,
    /// The shadow rays' importance table made elsewhere (`replace.rs`).
    importance: Option<Vec<[f32; 4]>>,
    /// Tables replaced by ones made elsewhere (`replace.rs`): what is
    /// derived from them is not read from or written to the disk cache.
    tables_replaced: bool,
}

/// What [`Environment::load`] reports as it goes: `(stage, done, total)`.
pub type Progress<'a> = &'a mut dyn FnMut(&str, u64, u64);

/// An equirect's cube made elsewhere ([`Environment::load_with`]), `None`
/// to resample it flux-exactly, or an error that ends the load (no device).
pub type Gather<'a> = &'a dyn Fn(&load::HdrImage, usize) -> Result<Option<Cubemap>, EnvError>;

fn source_paths(source: &EnvSource) -> Vec<&Path> {
    match source {
        EnvSource::Equirect(p) => vec![p],
        EnvSource::Faces(ps) => ps.iter().map(|p| p.as_path()).collect(),
        EnvSource::Sky(_) => Vec::new(),
    }
}

/// An irradiance map size `irradiance_map` builds: `1..=MAX_IRRADIANCE_SIZE`.
fn check_irradiance_size(r: usize) -> Result<(), EnvError> {
    if r == 0 || r > MAX_IRRADIANCE_SIZE {
        return Err(EnvError::Invalid(format!(
            "irradiance map size must be 1..={MAX_IRRADIANCE_SIZE}, got {r}"
        )));
    }
    Ok(())
}

fn build_cubemap(
    source: &EnvSource,
    images: &[load::HdrImage],
    m: usize,
) -> Result<Cubemap, EnvError> {
    match source {
        EnvSource::Equirect(_) => Ok(Cubemap::from_equirect(&images[0], m)),
        EnvSource::Sky(sky) => Ok(sky.cubemap(m)),
        EnvSource::Faces(ps) => {
            let side = images[0].width;
            for (img, p) in images.iter().zip(ps.iter()) {
                if img.width != img.height || img.width != side {
                    return Err(EnvError::from(crate::image_io::ImageError::Decode {
                        path: p.clone(),
                        reason: format!(
                            "cube faces must be square and of one size; this face is {}x{}, the first {side}x{side}",
                            img.width, img.height
                        ),
                    }));
                }
            }
            let faces: [load::HdrImage; 6] = std::array::from_fn(|i| images[i].clone());
            Ok(Cubemap::from_faces(&faces, m))
        }
    }
}

impl Environment {
    /// Loads `source` resampled to faces of `cube_size`, with its DCT and SH
    /// data, from `cache` when it holds them (then the source is only hashed,
    /// not decoded).
    pub fn load(
        source: &EnvSource,
        cube_size: usize,
        cache: Option<Cache>,
        progress: Progress,
    ) -> Result<Self, EnvError> {
        Self::load_with(source, cube_size, cache, progress, None)
    }

    /// [`Environment::load`], an equirect's cube made by `gather` (the GPU's
    /// pass, `crate::render::env_compute`; docs/math.md section 7.1) rather
    /// than flux-exactly where it gives one. A gathered cube has its own
    /// hash (`keys::gathered_hash`), so its cache files are its own.
    pub fn load_with(
        source: &EnvSource,
        cube_size: usize,
        cache: Option<Cache>,
        progress: Progress,
        gather: Option<Gather>,
    ) -> Result<Self, EnvError> {
        if cube_size == 0 || cube_size > MAX_CUBE_SIZE {
            return Err(EnvError::Invalid(format!(
                "cube size must be 1..={MAX_CUBE_SIZE}, got {cube_size}"
            )));
        }
        let m = cube_size;
        let (bytes, source_hash) = read_source(source)?;
        let gather = gather.filter(|_| matches!(source, EnvSource::Equirect(_)));
        // A gathered cube is looked for first, then the flux-exact one (a
        // map too large for the GPU is resampled on the CPU).
        let hashes = match gather {
            Some(_) => vec![keys::gathered_hash(&source_hash), source_hash.clone()],
            None => vec![source_hash.clone()],
        };
        let n3 = 6 * m * m * 3;
        let found = hashes.iter().find_map(|h| {
            let arrays = cache.as_ref()?.load(&env_key(h, m))?;
            Some((h.clone(), arrays))
        });
        if let Some((hash, arrays)) = found {
            let parts = (
                cache::get(&arrays, "texels", n3),
                cache::get(&arrays, "radiance_dct", n3),
                cache::get(&arrays, "folded_dct", n3),
                cache::get(&arrays, "residual_dct", n3),
                cache::get(&arrays, "sh", sh_count(SH_MAX_ORDER) * 3),
                cache::get(&arrays, "clamped", 1),
            );
            if let (Some(t), Some(r), Some(f), Some(res), Some(sh), Some(cl)) = parts {
                progress("loaded from cache", 1, 1);
                let cube = Cubemap::from_texels(m, unflatten(t));
                let coeffs = |v: &[f64]| FaceCoefficients {
                    k: m,
                    c: unflatten(v),
                };
                return Ok(Self::assemble(
                    source,
                    hash,
                    cube,
                    [coeffs(r), coeffs(f), coeffs(res)],
                    unflatten(sh),
                    cl[0] as usize,
                    true,
                    cache,
                ));
            }
        }
        progress("decode", 0, 4);
        let images = source_paths(source)
            .into_iter()
            .zip(&bytes)
            .map(|(p, b)| load::decode_hdr_image(p, b))
            .collect::<Result<Vec<_>, _>>()?;
        let clamped: usize = images.iter().map(|i| i.clamped_negative).sum();
        progress("resample", 1, 4);
        let gathered = match gather {
            Some(g) => g(&images[0], m)?,
            None => None,
        };
        let (cube, hash) = match gathered {
            Some(cube) => (cube, hashes[0].clone()),
            None => (build_cubemap(source, &images, m)?, source_hash),
        };
        let key = env_key(&hash, m);
        progress("dct", 2, 4);
        let dcts = dct::all_images(&cube);
        progress("sh", 3, 4);
        let sh = sh::sh_project(&cube);
        progress("done", 4, 4);
        let env = Self::assemble(source, hash, cube, dcts, sh, clamped, false, cache);
        if let Some(c) = &env.cache {
            let (t, r, f, res, s) = (
                flatten(&env.cube.texels),
                flatten(&env.radiance_dct.c),
                flatten(&env.folded_dct.c),
                flatten(&env.residual_dct.c),
                flatten(&env.sh),
            );
            // A cache that cannot be written costs time, not correctness.
            let _ = c.store(
                &key,
                &[
                    ("texels", &t),
                    ("radiance_dct", &r),
                    ("folded_dct", &f),
                    ("residual_dct", &res),
                    ("sh", &s),
                    ("clamped", &[clamped as f64]),
                ],
            );
        }
        Ok(env)
    }

    /// An environment from an equirect in memory (tests, synthetic maps),
    /// resampled flux-exactly to faces of `m`; no cache. Its source image
    /// is kept for `env-reference-source`.
    pub fn from_equirect_image(img: load::HdrImage, m: usize, name: &str) -> Self {
        let env = Self::from_cubemap(Cubemap::from_equirect(&img, m), name);
        *env.source_image.lock().unwrap_or_else(|e| e.into_inner()) = Some(Arc::new(img));
        env
    }

    /// The source equirect, decoded (once) for `env-reference-source`;
    /// six-face and in-memory cube sources have none.
    pub fn source_image(&self) -> Result<Arc<load::HdrImage>, EnvError> {
        let mut slot = self.source_image.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(img) = slot.as_ref() {
            return Ok(img.clone());
        }
        let path = match &self.source {
            EnvSource::Equirect(p) if !self.hash.is_empty() => p,
            _ => {
                return Err(EnvError::Invalid(format!(
                    "env-reference-source needs an equirect file; {} has none",
                    self.source
                )));
            }
        };
        let (img, _) = load::read_hdr_image(path)?;
        let img = Arc::new(img);
        *slot = Some(img.clone());
        Ok(img)
    }

    /// An environment from a cubemap in memory (tests, synthetic maps); no cache.
    pub fn from_cubemap(cube: Cubemap, name: &str) -> Self {
        let dcts = dct::all_images(&cube);
        let sh = sh::sh_project(&cube);
        Self::assemble(
            &EnvSource::Equirect(PathBuf::from(name)),
            String::new(),
            cube,
            dcts,
            sh,
            0,
            false,
            None,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble(
        source: &EnvSource,
        hash: String,
        cube: Cubemap,
        [radiance_dct, folded_dct, residual_dct]: [FaceCoefficients; 3],
        sh: Vec<[f64; 3]>,
        clamped: usize,
        from_cache: bool,
        cache: Option<Cache>,
    ) -> Self {
        let exact = FaceExactParts {
            mean: std::array::from_fn(|f| cube.face_mean(f)),
            moment: face_moments(&cube),
        };
        let mut warnings = Vec::new();
        if clamped > 0 {
            warnings.push(format!(
                "{source}: clamped {clamped} negative texel values to 0"
            ));
        }
        Environment {
            source: source.clone(),
            hash,
            content_id: content_id(&cube),
            cube,
            radiance_dct,
            folded_dct,
            residual_dct,
            exact,
            sh,
            warnings,
            from_cache,
            cache,
            irradiance_maps: Mutex::new(HashMap::new()),
            derived: Mutex::new(HashMap::new()),
            source_image: Mutex::new(None),
            row_sums: std::sync::OnceLock::new(),
            importance: None,
            tables_replaced: false,
        }
    }

    /// The cache files that hold this environment's data, with their sizes.
    pub fn cache_files(&self) -> Vec<(PathBuf, u64)> {
        let Some(cache) = &self.cache else {
            return Vec::new();
        };
        let mut keys = vec![env_key(&self.hash, self.cube.size)];
        let mut sizes: Vec<usize> = self
            .irradiance_maps
            .lock()
            .unwrap()
            .keys()
            .copied()
            .collect();
        sizes.sort();
        keys.extend(
            sizes
                .iter()
                .map(|&r| irradiance_key(&self.hash, self.cube.size, r)),
        );
        keys.iter()
            .filter_map(|k| {
                let p = cache.path(k);
                std::fs::metadata(&p).ok().map(|md| (p, md.len()))
            })
            .collect()
    }

    /// The DCT coefficients of `image`, truncated to `k` (checked against `M`).
    pub fn dct(&self, image: DctImage, k: usize) -> Result<FaceCoefficients, EnvError> {
        let m = self.cube.size;
        if k > m {
            return Err(EnvError::Invalid(format!(
                "DCT truncation K={k} exceeds the cube face size {m}"
            )));
        }
        let full = match image {
            DctImage::Radiance => &self.radiance_dct,
            DctImage::Folded => &self.folded_dct,
            DctImage::FoldedResidual => &self.residual_dct,
        };
        Ok(dct::truncate(full, k))
    }

    /// `E` averaged over all normals, per channel: `pi` times the map's
    /// solid-angle mean radiance (`sum_t L_t omega_t / 4`).
    pub fn mean_irradiance(&self) -> [f64; 3] {
        let c = &self.cube;
        std::array::from_fn(|ch| {
            c.texels
                .iter()
                .zip(&c.solid_angle)
                .map(|(t, w)| t[ch] * w)
                .sum::<f64>()
                / 4.0
        })
    }

    /// The data [`Environment::derived`] made under `key` in this process,
    /// if it did.
    pub fn derived_made(&self, key: &str) -> Option<Arc<Vec<[f64; 3]>>> {
        self.derived.lock().unwrap().get(key).cloned()
    }

    /// RGB data derived from this map under `key` (unique per kind and
    /// parameter): made by `make` once per process, and kept on disk with
    /// the map's other precomputation when `on_disk` gives its length (for
    /// data that takes seconds, such as prefiltered cubes).
    pub fn derived(
        &self,
        key: &str,
        on_disk: Option<usize>,
        make: impl FnOnce(&Cubemap) -> Result<Vec<[f64; 3]>, EnvError>,
    ) -> Result<Arc<Vec<[f64; 3]>>, EnvError> {
        if let Some(v) = self.derived.lock().unwrap().get(key) {
            return Ok(v.clone());
        }
        let file_key = format!(
            "{key}-{}-m{}",
            self.hash.get(..32).unwrap_or("mem"),
            self.cube.size
        );
        let disk = self.cache.as_ref().filter(|_| {
            on_disk.is_some()
                && !self.hash.is_empty()
                && (!self.tables_replaced || replace::from_cube_alone(key))
        });
        let cached = disk
            .and_then(|c| c.load(&file_key))
            .and_then(|a| cache::get(&a, "data", 3 * on_disk.unwrap_or(0)).map(unflatten));
        let v = match cached {
            Some(v) => v,
            None => {
                let v = make(&self.cube)?;
                if let Some(c) = disk {
                    let _ = c.store(&file_key, &[("data", &flatten(&v))]);
                }
                v
            }
        };
        let v = Arc::new(v);
        self.derived
            .lock()
            .unwrap()
            .insert(key.to_string(), v.clone());
        Ok(v)
    }

    /// The exact irradiance at normal `n` (see [`env_reference`]).
    pub fn reference(&self, n: DVec3) -> [f64; 3] {
        let rows = self.row_sums.get_or_init(|| row_moment_sums(&self.cube));
        env_reference(n, &self.cube, &self.exact.moment, rows)
    }

    /// The prefiltered irradiance map of size `r`: the exact irradiance at
    /// each texel centre of an `r`-sized cube. Computed once per process and
    /// cached on disk.
    pub fn irradiance_map(
        &self,
        r: usize,
        progress: Progress,
    ) -> Result<Arc<Vec<[f64; 3]>>, EnvError> {
        check_irradiance_size(r)?;
        if let Some(map) = self.stored_irradiance_map(r) {
            progress("irradiance map from cache", 1, 1);
            return Ok(map);
        }
        let m = self.compute_irradiance_map(r, progress);
        if let Some(c) = self.cache.as_ref().filter(|_| !self.hash.is_empty()) {
            let key = irradiance_key(&self.hash, self.cube.size, r);
            let _ = c.store(&key, &[("irradiance", &flatten(&m))]);
        }
        let map = Arc::new(m);
        self.irradiance_maps.lock().unwrap().insert(r, map.clone());
        Ok(map)
    }

    /// The irradiance map of size `r` if this process or the disk cache
    /// holds it.
    fn stored_irradiance_map(&self, r: usize) -> Option<Arc<Vec<[f64; 3]>>> {
        if let Some(map) = self.irradiance_maps.lock().unwrap().get(&r) {
            return Some(map.clone());
        }
        let key = irradiance_key(&self.hash, self.cube.size, r);
        let map = self
            .cache
            .as_ref()
            .filter(|_| !self.hash.is_empty())
            .and_then(|c| c.load(&key))
            .and_then(|a| cache::get(&a, "irradiance", 6 * r * r * 3).map(unflatten))?;
        let map = Arc::new(map);
        self.irradiance_maps.lock().unwrap().insert(r, map.clone());
        Some(map)
    }

    /// The irradiance map of size `r` where bilinear lookups along
    /// `normals` read it, zero elsewhere: the same texels as
    /// [`Environment::irradiance_map`]'s, for a budget that measures the map
    /// at a few thousand normals (at `r = 256`, 16k of its 393k texels).
    /// Not kept: a map the budget chooses is then built whole.
    pub fn irradiance_map_at(
        &self,
        r: usize,
        normals: &[DVec3],
    ) -> Result<Arc<Vec<[f64; 3]>>, EnvError> {
        check_irradiance_size(r)?;
        if let Some(map) = self.stored_irradiance_map(r) {
            return Ok(map);
        }
        let mut taps: Vec<usize> = normals
            .iter()
            .flat_map(|&n| crate::geometry::cube::cube_bilinear_taps(n, r).0)
            .collect();
        taps.sort_unstable();
        taps.dedup();
        let grid = Cubemap::uniform(r, [0.0; 3]);
        let values = crate::parallel::parallel_map(taps.len(), |k| {
            self.reference(grid.texel_direction(taps[k]))
        });
        let mut map = vec![[0.0; 3]; 6 * r * r];
        for (&i, v) in taps.iter().zip(values) {
            map[i] = v;
        }
        Ok(Arc::new(map))
    }

    fn compute_irradiance_map(&self, r: usize, progress: Progress) -> Vec<[f64; 3]> {
        let grid = Cubemap::uniform(r, [0.0; 3]);
        let len = 6 * r * r;
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(16);
        let mut out = vec![[0.0; 3]; len];
        // Rows of texels in chunks, spread over threads; progress per chunk.
        let chunk = r.max(1);
        let total = len.div_ceil(chunk) as u64;
        let mut done = 0u64;
        for block in out.chunks_mut(chunk * threads).enumerate() {
            let (b, slice) = block;
            std::thread::scope(|scope| {
                for (t, part) in slice.chunks_mut(chunk).enumerate() {
                    let start = (b * threads + t) * chunk;
                    let grid = &grid;
                    scope.spawn(move || {
                        for (o, e) in part.iter_mut().enumerate() {
                            *e = self.reference(grid.texel_direction(start + o));
                        }
                    });
                }
            });
            done += slice.len().div_ceil(chunk) as u64;
            progress("irradiance map", done, total);
        }
        out
    }
}
