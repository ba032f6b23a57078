//! An environment's data made elsewhere (the GPU's compute passes,
//! `crate::render::env_compute`) put in place of the CPU's, the
//! fingerprint the renderer keys its GPU copies by changed with it, and
//! what was derived from the old data, and the disk cache, let go.

use super::Environment;
use crate::shading::env_dct::FaceCoefficients;

/// `id` with every value of `values` mixed in (FNV-1a's step on the bits).
fn mixed<'a>(id: u64, values: impl Iterator<Item = &'a f64>) -> u64 {
    values.fold(id, |h, v| {
        (h ^ v.to_bits()).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl Environment {
    /// What was derived from the data being replaced goes (the budgets'
    /// measurements, anything made through `derived`), and so does the
    /// disk cache: the new data is not what is cached under the map's hash.
    fn forget_derived(&mut self) {
        self.cache = None;
        self.derived.lock().unwrap().clear();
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
