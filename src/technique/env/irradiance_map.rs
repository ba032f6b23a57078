//! `env-irradiance-map:R`: a prefiltered irradiance cube of `R x R` per
//! face (the exact irradiance at each texel centre, built once and cached
//! on disk by [`Environment::irradiance_map`]), looked up bilinearly
//! (docs/math.md section 6). GLSL: `shaders/inc/env_irradiance_map.glsl`,
//! `sample_bilinear`; f64 twin [`crate::env::cubemap::sample_bilinear`].

use super::{Coefficients, EnvMethod, EnvTechnique, Eval, clamped, rgb_vec4};
use crate::env::cubemap::sample_bilinear;
use crate::env::{EnvError, Environment};

pub struct IrradianceMap;

fn gpu_key(r: usize) -> String {
    format!("irradiance-map-gpu-r{r}")
}

/// The irradiance cube of `env-irradiance-map:R`: the GPU's direct sum
/// where [`make_on`] made it for this map (below the exact sum; 1.7e-4 of
/// the RMS texel on the forest, docs/math.md section 5.7), else the exact
/// one. `prepare_at` (a budget's measurement) reads the exact one: no
/// budget takes a map that `make_on` made.
fn map(env: &Environment, r: usize) -> Result<std::sync::Arc<Vec<[f64; 3]>>, EnvError> {
    match env.derived_made(&gpu_key(r)) {
        Some(v) => Ok(v),
        None => env.irradiance_map(r, &mut |_, _, _| {}),
    }
}

/// How a caller makes an `r`-sized irradiance cube of a cube on its device.
pub type Make<'a> =
    &'a dyn Fn(&crate::env::cubemap::Cubemap, usize) -> Result<Vec<[f64; 3]>, EnvError>;

/// Makes the irradiance cube of `method`, if it is `env-irradiance-map:R`,
/// for `env` by `make` (`render --precompute gpu`), kept in memory only:
/// the disk cache holds the exact cube. Whether the map now has one
/// (made here or before); an `R` outside `1..=MAX_IRRADIANCE_SIZE` is an
/// error, as for the exact cube.
pub fn make_on(env: &Environment, method: EnvMethod, make: Make) -> Result<bool, EnvError> {
    let EnvMethod::IrradianceMap(r) = method else {
        return Ok(false);
    };
    if r == 0 || r > crate::env::MAX_IRRADIANCE_SIZE {
        return Err(EnvError::Invalid(format!(
            "an irradiance map of {r} a side is outside 1..={}",
            crate::env::MAX_IRRADIANCE_SIZE
        )));
    }
    env.derived(&gpu_key(r), None, |cube| make(cube, r))
        .map(|_| true)
}

/// `E(n)` read bilinearly from the `r`-sized `map`.
fn lookup<'a>(r: usize, map: std::sync::Arc<Vec<[f64; 3]>>) -> Eval<'a> {
    Box::new(move |n, _| clamped(sample_bilinear(r, &map, n)))
}

impl EnvTechnique for IrradianceMap {
    fn name(&self) -> &'static str {
        "env-irradiance-map"
    }
    fn method(&self, p: Option<usize>) -> EnvMethod {
        EnvMethod::IrradianceMap(p.unwrap_or(1))
    }
    fn prepare<'a>(&self, env: &'a Environment, p: Option<usize>) -> Result<Eval<'a>, EnvError> {
        let r = p.unwrap_or(1);
        Ok(lookup(r, map(env, r)?))
    }
    fn prepare_at<'a>(
        &self,
        env: &'a Environment,
        p: Option<usize>,
        normals: &[glam::DVec3],
    ) -> Result<Eval<'a>, EnvError> {
        let r = p.unwrap_or(1);
        Ok(lookup(r, env.irradiance_map_at(r, normals)?))
    }
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        Ok(rgb_vec4(&map(env, p.unwrap_or(1))?))
    }
    fn coefficients(&self, p: usize) -> Coefficients {
        Coefficients::Count(6 * p * p)
    }
    fn stiff_params(&self) -> &'static [usize] {
        &[8, 16, 32, 64]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use crate::env::Environment;
    use crate::geometry::cube::random_test_cube;
    use crate::technique::env::EnvMethod;

    /// What a budget measures the map with reads the same values as the
    /// map built whole, bit for bit, at every normal it was made for.
    #[test]
    fn the_map_at_normals_is_the_whole_map_there() {
        let env = Environment::from_cubemap(random_test_cube(8, 3), "random");
        let mut rng = crate::rng::Rng::new(9);
        let normals: Vec<glam::DVec3> = (0..200).map(|_| rng.unit_vector()).collect();
        let m = EnvMethod::IrradianceMap(12);
        let at = env.prepare_at(m, &normals).unwrap();
        let whole = env.prepare(m).unwrap();
        for &n in &normals {
            let (a, b) = (at.eval_unit(n, 0).rgb, whole.eval_unit(n, 0).rgb);
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{n}");
        }
    }
}
