//! `env-phong-blocks:K`: the faces as `K x K` constant rectangles (block
//! means), each by the exact lobe closed form with both clips, blocks
//! beyond the lobe's reach skipped (docs/math.md section 14.3). GLSL:
//! `shaders/inc/env_phong.glsl`, `env_phong_blocks`; f64 twin
//! [`crate::shading::env_phong::env_phong_blocks`].

use super::{EnvPhongMethod, EnvPhongTechnique, LobeEval};
use crate::env::{EnvError, Environment};
use crate::geometry::cube::{face_point, texel_edge};
use crate::shading::Estimate;
use crate::shading::env_phong::{block_means, env_phong_blocks, patch_cone};
use std::sync::Arc;

pub struct Blocks;

/// The largest `K` whose shader stays within llvmpipe's loop limit: Mesa's
/// gallivm ends every loop of an invocation once they have run 65535
/// iterations together (`LP_MAX_TGSI_LOOP_ITERATIONS`), without an error
/// (docs/math.md section 14.3). Measured: `K = 16` holds its sweep, `K =
/// 32` was 36% low and `K = 64` 0 for 1.76e-4.
pub const LLVMPIPE_MAX_K: usize = 16;

fn means(env: &Environment, k: usize) -> Result<Arc<Vec<[f64; 3]>>, EnvError> {
    env.derived(&format!("phong-blocks-k{k}"), None, |cube| {
        block_means(cube, k).map_err(EnvError::Invalid)
    })
}

impl EnvPhongTechnique for Blocks {
    fn name(&self) -> &'static str {
        "env-phong-blocks"
    }
    fn method(&self, p: Option<usize>) -> EnvPhongMethod {
        EnvPhongMethod::Blocks(p.unwrap_or(1))
    }
    fn prepare<'a>(
        &self,
        env: &'a Environment,
        p: Option<usize>,
    ) -> Result<LobeEval<'a>, EnvError> {
        let k = p.unwrap_or(1);
        let blocks = means(env, k)?;
        Ok(Box::new(move |n, r, s, _| Estimate {
            rgb: env_phong_blocks(n, r, s, &blocks, k),
            stderr: None,
        }))
    }
    /// Two vec4s a block: (radiance, -), (unit centre direction, angular
    /// radius), the cone the shader's skip test reads.
    fn gpu_data(&self, env: &Environment, p: Option<usize>) -> Result<Vec<[f32; 4]>, EnvError> {
        let k = p.unwrap_or(1);
        let blocks = means(env, k)?;
        let mut out = Vec::with_capacity(2 * blocks.len());
        for face in 0..6 {
            for row in 0..k {
                for col in 0..k {
                    let l = blocks[(face * k + row) * k + col];
                    let (s0, s1) = (texel_edge(col, k), texel_edge(col + 1, k));
                    let (t0, t1) = (texel_edge(row, k), texel_edge(row + 1, k));
                    let c = [
                        face_point(face, s0, t0),
                        face_point(face, s1, t0),
                        face_point(face, s1, t1),
                        face_point(face, s0, t1),
                    ];
                    let (centre, rho) = patch_cone(&c);
                    out.push([l[0] as f32, l[1] as f32, l[2] as f32, 0.0]);
                    let cv = centre.as_vec3();
                    // Rounded up so that f32 never skips a block f64 keeps.
                    out.push([cv.x, cv.y, cv.z, (rho * (1.0 + 1e-6)) as f32]);
                }
            }
        }
        Ok(out)
    }
    fn stiff_params(&self) -> &'static [usize] {
        &[1, 4, 16]
    }
    fn is_monte_carlo(&self) -> bool {
        false
    }
    fn clips_horizon(&self) -> bool {
        true
    }
    fn driver_limit(&self, p: Option<usize>, device: &str) -> Option<String> {
        let k = p.unwrap_or(1);
        (device.starts_with("llvmpipe") && k > LLVMPIPE_MAX_K).then(|| {
            format!(
                "K above {LLVMPIPE_MAX_K} passes llvmpipe's 65535 loop iterations an invocation, \
                 after which its loops end without an error and the frame is wrong \
                 (docs/math.md section 14.3); use env-phong-blocks:{LLVMPIPE_MAX_K} or less on this driver"
            )
        })
    }
}
