//! The BVH against brute force over random triangle soups, on axis rays and degenerate input, and its triangle limit.

use super::*;
use crate::rng::Rng;

fn random_soup(rng: &mut Rng, n: usize) -> Vec<Triangle> {
    (0..n)
        .map(|_| {
            let c = DVec3::new(
                rng.range(-4.0, 4.0),
                rng.range(-4.0, 4.0),
                rng.range(-4.0, 4.0),
            );
            let s = rng.range(0.01, 0.6);
            Triangle {
                v: [
                    c + s * rng.unit_vector(),
                    c + s * rng.unit_vector(),
                    c + s * rng.unit_vector(),
                ],
                outward: 1.0,
            }
        })
        .collect()
}

/// Every traversal answers as testing every triangle would: the same
/// any-hit verdict and the same nearest distance (bit for bit: the same
/// Moller-Trumbore on the same triangle) on 4000 random segments
/// through a soup of 3000 random triangles, whose hierarchy is also
/// checked: every box holds its triangles and its children.
#[test]
fn traversal_matches_brute_force() {
    let mut rng = Rng::new(7);
    let soup = random_soup(&mut rng, 3000);
    let bvh = Bvh::build(soup).unwrap();
    assert_eq!(bvh.dropped, 0);
    assert!(bvh.depth <= MAX_DEPTH);
    for n in &bvh.nodes {
        if n.count == 0 {
            for c in [n.index, n.index + 1] {
                let c = bvh.nodes[c as usize];
                assert!(c.lo.cmpge(n.lo).all() && c.hi.cmple(n.hi).all());
            }
        } else {
            for t in &bvh.triangles[n.index as usize..(n.index + n.count) as usize] {
                assert!(t.lo().cmpge(n.lo).all() && t.hi().cmple(n.hi).all());
            }
        }
    }
    let mut hits = 0;
    for _ in 0..4000 {
        let o = DVec3::new(
            rng.range(-5.0, 5.0),
            rng.range(-5.0, 5.0),
            rng.range(-5.0, 5.0),
        );
        let d = rng.unit_vector();
        let tmax = rng.range(0.1, 12.0);
        let brute = bvh
            .triangles
            .iter()
            .filter_map(|t| intersect(t, o, d, tmax))
            .fold(None, |a: Option<f64>, t| Some(a.map_or(t, |a| a.min(t))));
        assert_eq!(bvh.occluded(o, d, tmax), brute.is_some());
        assert_eq!(bvh.closest(o, d, tmax).map(|h| h.t), brute);
        hits += brute.is_some() as usize;
    }
    // The test means something only if both verdicts occur often.
    assert!(hits > 400 && hits < 3600, "{hits} hits of 4000");
}

/// Rays along the axes (zero direction components, origins on box
/// planes) and degenerate input: zero-area triangles are dropped,
/// thousands of identical triangles end as leaves without an endless
/// split, and an empty scene is one empty leaf that nothing hits.
#[test]
fn axis_rays_and_degenerate_input() {
    let quad = |z: f64| {
        [
            Triangle {
                v: [
                    DVec3::new(0.0, 0.0, z),
                    DVec3::new(1.0, 0.0, z),
                    DVec3::new(1.0, 1.0, z),
                ],
                outward: 1.0,
            },
            Triangle {
                v: [
                    DVec3::new(0.0, 0.0, z),
                    DVec3::new(1.0, 1.0, z),
                    DVec3::new(0.0, 1.0, z),
                ],
                outward: 1.0,
            },
        ]
    };
    let mut tris: Vec<Triangle> = (0..50).flat_map(|k| quad(k as f64 * 0.1)).collect();
    let line = Triangle {
        v: [DVec3::ZERO, DVec3::X, DVec3::X * 2.0],
        outward: 1.0,
    };
    tris.extend(std::iter::repeat_n(line, 10));
    tris.extend(std::iter::repeat_n(quad(9.0)[0], 5000));
    let bvh = Bvh::build(tris).unwrap();
    assert_eq!(bvh.dropped, 10);
    assert!(bvh.depth <= MAX_DEPTH);
    // Straight up through the stack of quads at x = 0.5 (inside) and
    // along the quads' shared edge x = y: both hit the first quad at z = 0.1.
    for (x, y) in [(0.5, 0.25), (0.3, 0.3)] {
        let h = bvh
            .closest(DVec3::new(x, y, 0.05), DVec3::Z, 100.0)
            .unwrap();
        assert!((h.t - 0.05).abs() < 1e-12, "{}", h.t);
    }
    // Along x at the height of a quad's plane: in the plane, no hit
    // (det = 0), and the traversal still ends.
    assert!(!bvh.occluded(DVec3::new(-1.0, 0.5, 0.3), DVec3::X, 10.0));
    // Beside everything.
    assert!(!bvh.occluded(DVec3::new(2.0, 2.0, -1.0), DVec3::Z, 100.0));
    let empty = Bvh::build(Vec::new()).unwrap();
    assert!(!empty.occluded(DVec3::ZERO, DVec3::Z, 1.0));
    assert_eq!(empty.gpu_data().len(), NODE_VEC4S);
}

#[test]
fn too_many_triangles_is_an_error() {
    assert!(check_count(MAX_TRIANGLES).is_ok());
    let e = check_count(MAX_TRIANGLES + 1).err().unwrap();
    assert_eq!(
        e.to_string(),
        "8388609 triangles: the shadow BVH holds at most 8388608 (use --shadows pcss or off)"
    );
}
