//! An environment's data made elsewhere (the GPU's compute passes,
//! `crate::render::env_compute`) put in place of the CPU's, the
//! fingerprint the renderer keys its GPU copies by changed with it, and
//! what was derived from the old data let go and kept off the disk cache.
//! The cube stays, and so does what the cube alone gives.

use super::Environment;
use super::importance::{EnvSampler, SAMPLER_VEC4S};
use crate::shading::env_dct::FaceCoefficients;

/// Whether the data `Environment::derived` keeps under `key` comes from the
/// cube alone, by the key's prefix: the glossy bakes and blocks
/// (`crate::technique::env_phong`: `phong-prefiltered-r`,
/// `phong-prefiltered-gpu-r`, `phong-blocks-k`) and the GPU's irradiance
/// cubes (`crate::technique::env::irradiance_map`: `irradiance-map-gpu-r`).
/// Not the budgets' measurements (`measured-`, `dct-auto-`, `budget-`),
/// which read the tables.
pub(crate) fn from_cube_alone(key: &str) -> bool {
    key.starts_with("phong-") || key.starts_with("irradiance-map-")
}

/// `id` with every value of `values` mixed in (FNV-1a's step on the bits).
fn mixed<'a>(id: u64, values: impl Iterator<Item = &'a f64>) -> u64 {
    values.fold(id, |h, v| {
        (h ^ v.to_bits()).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl Environment {
    /// What was derived from the data being replaced goes (the budgets'
    /// measurements), and from now on is made without the disk cache: the
    /// new data is not what is cached under the map's hash. What the cube
    /// alone gives stays, in memory and on disk ([`from_cube_alone`]): the
    /// cube is not replaced.
    fn forget_derived(&mut self) {
        self.tables_replaced = true;
        self.derived
            .lock()
            .unwrap()
            .retain(|key, _| from_cube_alone(key));
    }

    /// This environment with the shadow rays' importance table made
    /// elsewhere (the GPU's sweep), in [`EnvSampler::gpu_data`]'s layout.
    /// Nothing is derived from it, so nothing else changes.
    pub fn with_importance(mut self, data: Vec<[f32; 4]>) -> Self {
        let len = self.cube.texels.len() * SAMPLER_VEC4S;
        assert_eq!(data.len(), len, "importance table");
        self.content_id = data.iter().flatten().fold(self.content_id, |h, v| {
            (h ^ u64::from(v.to_bits())).wrapping_mul(0x0000_0100_0000_01b3)
        });
        self.importance = Some(data);
        self
    }

    /// The importance table the frame's shadow rays read (a copy, for the
    /// frame's upload): the one made elsewhere, or Vose's from the cube.
    pub fn importance_data(&self) -> Vec<[f32; 4]> {
        match &self.importance {
            Some(data) => data.clone(),
            None => EnvSampler::new(&self.cube).gpu_data(),
        }
    }

    /// This environment with SH coefficients made elsewhere (the GPU's
    /// projection).
    pub fn with_sh(mut self, sh: Vec<[f64; 3]>) -> Self {
        assert_eq!(sh.len(), self.sh.len(), "SH coefficient count");
        self.forget_derived();
        self.content_id = mixed(self.content_id, sh.iter().flatten());
        self.sh = sh;
        self
    }

    /// This environment with the faces' DCT tables made elsewhere (the
    /// GPU's passes), in [`super::dct::all_images`]'s order.
    pub fn with_dcts(mut self, [radiance, folded, residual]: [FaceCoefficients; 3]) -> Self {
        for t in [&radiance, &folded, &residual] {
            let size = (t.k, t.c.len());
            assert_eq!(
                size,
                (self.radiance_dct.k, self.radiance_dct.c.len()),
                "DCT tables"
            );
        }
        self.forget_derived();
        let tables = [&radiance, &folded, &residual];
        self.content_id = mixed(
            self.content_id,
            tables.iter().flat_map(|t| t.c.iter().flatten()),
        );
        (self.radiance_dct, self.folded_dct, self.residual_dct) = (radiance, folded, residual);
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::cube::Cubemap;

    fn env() -> Environment {
        let texels = (0..6 * 4 * 4).map(|i| [i as f64 * 0.1, 1.0, 0.5]).collect();
        Environment::from_cubemap(Cubemap::from_texels(4, texels), "test")
    }

    /// New SH coefficients forget the budgets' measurements but keep what
    /// the cube alone gives (a glossy block table, a GPU irradiance cube),
    /// and change the fingerprint.
    #[test]
    fn replaced_tables_keep_what_the_cube_alone_gives() {
        let e = env();
        for key in ["phong-blocks-k1", "irradiance-map-gpu-r2", "measured-sh_2"] {
            e.derived(key, None, |_| Ok(vec![[1.0; 3]])).unwrap();
        }
        let (id, sh) = (
            e.content_id,
            e.sh.iter().map(|c| c.map(|x| x * 2.0)).collect(),
        );
        let e = e.with_sh(sh);
        assert_ne!(e.content_id, id);
        assert!(e.derived_made("phong-blocks-k1").is_some());
        assert!(e.derived_made("irradiance-map-gpu-r2").is_some());
        assert!(e.derived_made("measured-sh_2").is_none());
    }

    /// The frame's importance table is Vose's from the cube until one is
    /// given, then the one given, under a new fingerprint.
    #[test]
    fn the_importance_table_given_is_the_one_read() {
        let e = env();
        assert_eq!(e.importance_data(), EnvSampler::new(&e.cube).gpu_data());
        let id = e.content_id;
        let table = vec![[0.25, 0.5, 0.75, 1.0]; e.cube.texels.len() * SAMPLER_VEC4S];
        let e = e.with_importance(table.clone());
        assert_eq!(e.importance_data(), table);
        assert_ne!(e.content_id, id);
    }
}
