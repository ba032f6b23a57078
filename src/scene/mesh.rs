//! World-space triangle meshes: the interleaved vertex layout the G-buffer
//! pass reads, placement matrices, and the sphere and plane shapes.

use glam::{DMat4, DVec3};

/// World-space triangles: vertices `(position, normal, uv)`, indices,
/// and per-vertex tangents `(xyz, handedness)` when the material has a
/// normal map (empty otherwise; the G-buffer pass then reads zeros).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub vertices: Vec<[f32; 8]>,
    pub indices: Vec<u32>,
    pub tangents: Vec<[f32; 4]>,
}

/// `translation * Rz * Ry * Rx * scale` (rotations about X first, degrees).
pub fn placement_matrix(translation: DVec3, rotation_degrees: DVec3, scale: DVec3) -> DMat4 {
    let r = rotation_degrees * (std::f64::consts::PI / 180.0);
    DMat4::from_translation(translation)
        * DMat4::from_rotation_z(r.z)
        * DMat4::from_rotation_y(r.y)
        * DMat4::from_rotation_x(r.x)
        * DMat4::from_scale(scale)
}

/// UV sphere with `rings x segments` quads, smooth normals.
pub fn sphere_mesh(center: DVec3, radius: f64, rings: u32, segments: u32) -> Mesh {
    let mut m = Mesh::default();
    for i in 0..=rings {
        let theta = std::f64::consts::PI * i as f64 / rings as f64;
        for j in 0..=segments {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / segments as f64;
            let n = DVec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            let p = center + radius * n;
            let uv = [j as f32 / segments as f32, i as f32 / rings as f32];
            m.vertices.push([
                p.x as f32, p.y as f32, p.z as f32, n.x as f32, n.y as f32, n.z as f32, uv[0],
                uv[1],
            ]);
        }
    }
    let w = segments + 1;
    for i in 0..rings {
        for j in 0..segments {
            let (a, b, c, d) = (
                i * w + j,
                i * w + j + 1,
                (i + 1) * w + j,
                (i + 1) * w + j + 1,
            );
            m.indices.extend([a, c, b, b, c, d]);
        }
    }
    m
}

/// A square of side `size` centred at `point`, facing `normal` (unit).
pub fn plane_mesh(point: DVec3, normal: DVec3, size: f64) -> Mesh {
    let (t, b) = normal.any_orthonormal_pair();
    let h = size / 2.0;
    let corners = [
        point - h * t - h * b,
        point + h * t - h * b,
        point + h * t + h * b,
        point - h * t + h * b,
    ];
    let n = normal.as_vec3();
    let uvs = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    Mesh {
        vertices: corners
            .iter()
            .zip(uvs)
            .map(|(c, uv)| {
                [
                    c.x as f32, c.y as f32, c.z as f32, n.x, n.y, n.z, uv[0], uv[1],
                ]
            })
            .collect(),
        indices: vec![0, 1, 2, 0, 2, 3],
        tangents: Vec::new(),
    }
}
