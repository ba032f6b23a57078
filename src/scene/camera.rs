//! The camera: a perspective or orthographic view and its world-to-clip matrix.

use glam::{DMat4, DVec3, Mat4};

/// A pinhole or orthographic camera.
#[derive(Clone, Debug)]
pub struct Camera {
    pub position: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub projection: Projection,
}

#[derive(Clone, Copy, Debug)]
pub enum Projection {
    Perspective { fov_y_degrees: f64 },
    Orthographic { height: f64 },
}

/// Near and far distances along the view axis when nothing bounds the
/// scene.
pub const DEFAULT_DEPTH_RANGE: (f64, f64) = (1e-2, 1e4);

impl Camera {
    /// World to Vulkan clip space (y down, reversed depth: 1 at the near
    /// plane, 0 at the far one, so f32 depth keeps ~7 significant digits of
    /// distance at every range) for `aspect = width/height`, between the
    /// distances `depth = (near, far)` along the view axis
    /// ([`Camera::depth_range`]).
    pub fn world_to_clip(&self, aspect: f64, depth: (f64, f64)) -> Mat4 {
        self.world_to_clip_f64(aspect, depth).as_mat4()
    }

    /// [`Camera::world_to_clip`] in f64 for a `width x height` image whose
    /// samples sit `offset` pixels from the pixel centres (x right, y down
    /// the image): a translation in clip space after the projection, the
    /// sub-pixel jitter of `render --spp`. A zero offset leaves the matrix
    /// as it is, bit for bit.
    pub fn world_to_clip_jittered(
        &self,
        (width, height): (u32, u32),
        depth: (f64, f64),
        offset: [f64; 2],
    ) -> DMat4 {
        let m = self.world_to_clip_f64(width as f64 / height as f64, depth);
        if offset == [0.0, 0.0] {
            return m;
        }
        // Moving the image by -d moves the sample that a pixel centre
        // takes by +d (Vulkan's clip y points down the image).
        let d = DVec3::new(
            -2.0 * offset[0] / width as f64,
            -2.0 * offset[1] / height as f64,
            0.0,
        );
        DMat4::from_translation(d) * m
    }

    /// The inverse of [`Camera::world_to_clip`], inverted in f64.
    pub fn clip_to_world(&self, aspect: f64, depth: (f64, f64)) -> DMat4 {
        self.world_to_clip_f64(aspect, depth).inverse()
    }

    /// Near and far planes fit to the box `bounds` (the scene's), padded
    /// by 1e-3 of its diagonal, so that depth's resolution is spent on the
    /// scene: an orthographic camera's depth is linear, so a position
    /// rebuilt from f32 depth is within about 6e-8 of the box's depth
    /// extent instead of the default range's 1e4. A perspective near plane
    /// stays in front of the camera (at least 1e-5 of the far one: a camera
    /// inside the box). Without a box, or with it wholly behind a
    /// perspective camera, [`DEFAULT_DEPTH_RANGE`].
    pub fn depth_range(&self, bounds: Option<(DVec3, DVec3)>) -> (f64, f64) {
        let Some((lo, hi)) = bounds else {
            return DEFAULT_DEPTH_RANGE;
        };
        let f = (self.target - self.position).normalize();
        let (mut near, mut far) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..8 {
            let c = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let z = (c - self.position).dot(f);
            near = near.min(z);
            far = far.max(z);
        }
        let pad = 1e-3 * (hi - lo).length().max(1e-6);
        let (near, far) = (near - pad, far + pad);
        if !(near.is_finite() && far.is_finite()) {
            return DEFAULT_DEPTH_RANGE;
        }
        match self.projection {
            Projection::Perspective { .. } if far <= 0.0 => DEFAULT_DEPTH_RANGE,
            Projection::Perspective { .. } => (near.max(1e-5 * far), far),
            Projection::Orthographic { .. } => (near, far),
        }
    }

    /// The world-space direction of the ray through normalised device
    /// coordinates `ndc` (Vulkan: x right, y down, in [-1, 1]): from its
    /// point on the near plane (depth 1) to its point on the far plane
    /// (depth 0).
    pub fn ray_direction(&self, aspect: f64, ndc: glam::DVec2) -> DVec3 {
        let inv = self.clip_to_world(aspect, DEFAULT_DEPTH_RANGE);
        let near = inv.project_point3(DVec3::new(ndc.x, ndc.y, 1.0));
        let far = inv.project_point3(DVec3::new(ndc.x, ndc.y, 0.0));
        (far - near).normalize()
    }

    /// The ray of a `width x height` image through the image point `at`
    /// (pixels from the top-left corner, x right, y down: a pixel's centre
    /// is `(x + 0.5, y + 0.5)`): its origin on the near plane (depth 1 of
    /// the default range) and its unit direction toward the far plane. For a
    /// jittered frame ([`Camera::world_to_clip_jittered`]) the sample a
    /// pixel centre takes is the ray through the centre plus the offset.
    pub fn image_ray(&self, (width, height): (u32, u32), at: [f64; 2]) -> (DVec3, DVec3) {
        let ndc = glam::DVec2::new(
            at[0] / width as f64 * 2.0 - 1.0,
            at[1] / height as f64 * 2.0 - 1.0,
        );
        let inv = self.clip_to_world(width as f64 / height as f64, DEFAULT_DEPTH_RANGE);
        let near = inv.project_point3(DVec3::new(ndc.x, ndc.y, 1.0));
        let far = inv.project_point3(DVec3::new(ndc.x, ndc.y, 0.0));
        (near, (far - near).normalize())
    }

    /// The unit direction from `p` toward the eye, along which `p` is seen:
    /// toward the camera's position for a perspective camera, and for an
    /// orthographic one the camera's axis reversed, the same at every
    /// point (its view rays are parallel). The shading's `V` (and so its
    /// mirror direction `R`) in the lighting pass (`to_eye` in
    /// `shaders/lighting.frag`) and every CPU twin and oracle.
    pub fn to_eye(&self, p: DVec3) -> DVec3 {
        match self.projection {
            Projection::Perspective { .. } => (self.position - p).normalize(),
            Projection::Orthographic { .. } => (self.position - self.target).normalize(),
        }
    }

    fn world_to_clip_f64(&self, aspect: f64, (near, far): (f64, f64)) -> DMat4 {
        // View (right-handed, looking down -z in view space).
        let f = (self.target - self.position).normalize();
        let side = f.cross(self.up).normalize();
        let u = side.cross(f);
        let e = self.position;
        let view = DMat4::from_cols_array(&[
            side.x,
            u.x,
            -f.x,
            0.0,
            side.y,
            u.y,
            -f.y,
            0.0,
            side.z,
            u.z,
            -f.z,
            0.0,
            -side.dot(e),
            -u.dot(e),
            f.dot(e),
            1.0,
        ]);
        // Projections to Vulkan clip space: y pointing down, reversed depth
        // (near 1, far 0).
        let proj = match self.projection {
            Projection::Perspective { fov_y_degrees } => {
                let h = 1.0 / (fov_y_degrees.to_radians() / 2.0).tan();
                DMat4::from_cols_array(&[
                    h / aspect,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    -h,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    near / (far - near),
                    -1.0,
                    0.0,
                    0.0,
                    near * far / (far - near),
                    0.0,
                ])
            }
            Projection::Orthographic { height } => {
                let (hh, hw) = (height / 2.0, height * aspect / 2.0);
                DMat4::from_cols_array(&[
                    1.0 / hw,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    -1.0 / hh,
                    0.0,
                    0.0,
                    0.0,
                    0.0,
                    1.0 / (far - near),
                    0.0,
                    0.0,
                    0.0,
                    far / (far - near),
                    1.0,
                ])
            }
        };
        proj * view
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(projection: Projection) -> Camera {
        Camera {
            position: DVec3::new(1.0, 2.0, 5.0),
            target: DVec3::new(0.2, 0.1, -0.3),
            up: DVec3::Y,
            projection,
        }
    }

    /// `to_eye` is the reverse of the ray the projection itself casts
    /// through the point's pixel (`ray_direction`, from the inverse of the
    /// clip matrix: an independent computation), off-centre as well, for
    /// both projections. An orthographic camera's rays are parallel, so
    /// toward-the-position would be wrong off-centre (up to 0.2 rad here).
    #[test]
    fn to_eye_is_the_reverse_of_the_projections_own_ray() {
        for projection in [
            Projection::Perspective {
                fov_y_degrees: 50.0,
            },
            Projection::Orthographic { height: 6.0 },
        ] {
            let cam = camera(projection);
            let aspect = 1.5;
            let to_clip = cam.world_to_clip_f64(aspect, DEFAULT_DEPTH_RANGE);
            for p in [
                DVec3::new(0.2, 0.1, -0.3),
                DVec3::new(-2.0, 1.5, 0.5),
                DVec3::new(2.5, -1.0, -1.0),
            ] {
                let ndc = to_clip.project_point3(p);
                let ray = cam.ray_direction(aspect, glam::DVec2::new(ndc.x, ndc.y));
                let err = (cam.to_eye(p) + ray).length();
                // Both are unit vectors from f64 matrices: 1e-9 is rounding.
                assert!(err < 1e-9, "{projection:?} at {p}: {err}");
            }
        }
    }
}
