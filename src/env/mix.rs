//! Two environments cross-faded, `(1 - t) A + t B` (docs/math.md section
//! 5.8): the maps of `view --env a.exr,b.exr,... --env-cycle SECONDS`.
//!
//! Every precompute a frame reads is linear in the map's texels: the DCT
//! tables (of `L`, of `L / |q|^4` and of its residual after the face
//! mean), the faces' exact parts, the SH projection, an irradiance cube's
//! convolution, the glossy prefilter and block means. So the mix's data
//! is the mix of theirs, made in the time of a few array passes instead
//! of a precompute. What is not linear is made again from the mixed cube
//! when a frame asks for it: the environment shadow rays' alias table
//! (the frame makes it from the cube), and the measurements behind the
//! budgeted methods, which the caller's `linear` test keeps out.

use super::{EnvError, Environment};
use crate::shading::env_dct::FaceCoefficients;
use std::sync::Arc;

type Held<K> = std::sync::Mutex<std::collections::HashMap<K, Arc<Vec<[f64; 3]>>>>;

/// A copy of what `x` holds.
fn pairs<K: Clone + Eq + std::hash::Hash>(
    x: &Held<K>,
) -> std::collections::HashMap<K, Arc<Vec<[f64; 3]>>> {
    x.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

fn lerp(t: f64, a: &[[f64; 3]], b: &[[f64; 3]]) -> Vec<[f64; 3]> {
    a.iter()
        .zip(b)
        .map(|(x, y)| std::array::from_fn(|c| (1.0 - t) * x[c] + t * y[c]))
        .collect()
}

impl Environment {
    /// `(1 - t) a + t b`, with every datum both hold whose key `linear`
    /// passes (derived data; the irradiance cubes always) mixed too. The
    /// maps must share a cube size; the mix has no cache and no source
    /// image, and is named after `a`.
    pub fn mix(
        a: &Environment,
        b: &Environment,
        t: f64,
        linear: &dyn Fn(&str) -> bool,
    ) -> Result<Environment, EnvError> {
        if a.cube.size != b.cube.size {
            return Err(EnvError::Invalid(format!(
                "maps cross-faded must share a cube size: {} has {}, {} has {}",
                a.source, a.cube.size, b.source, b.cube.size
            )));
        }
        let mut cube = a.cube.clone();
        cube.texels = lerp(t, &a.cube.texels, &b.cube.texels);
        let coeffs = |x: &FaceCoefficients, y: &FaceCoefficients| FaceCoefficients {
            k: x.k,
            c: lerp(t, &x.c, &y.c),
        };
        let env = Self::assemble(
            &a.source,
            String::new(),
            cube,
            [
                coeffs(&a.radiance_dct, &b.radiance_dct),
                coeffs(&a.folded_dct, &b.folded_dct),
                coeffs(&a.residual_dct, &b.residual_dct),
            ],
            lerp(t, &a.sh, &b.sh),
            0,
            false,
            None,
        );
        let (ia, ib) = (pairs(&a.irradiance_maps), pairs(&b.irradiance_maps));
        let mut maps = env
            .irradiance_maps
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        for (r, x) in &ia {
            if let Some(y) = ib.get(r) {
                maps.insert(*r, Arc::new(lerp(t, x, y)));
            }
        }
        drop(maps);
        let (da, db) = (pairs(&a.derived), pairs(&b.derived));
        let mut derived = env.derived.lock().unwrap_or_else(|e| e.into_inner());
        for (key, x) in da.iter().filter(|(k, _)| linear(k)) {
            if let Some(y) = db.get(key).filter(|y| y.len() == x.len()) {
                derived.insert(key.clone(), Arc::new(lerp(t, x, y)));
            }
        }
        drop(derived);
        Ok(env)
    }
}
