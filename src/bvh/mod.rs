//! A bounding volume hierarchy over a scene's world-space triangles, for
//! shadow rays (docs/math.md section 12.2): built on the CPU when the scene
//! loads by binned SAH (Wald, "On fast construction of SAH-based bounding
//! volume hierarchies", 2007), traversed here in f64 (the exact shadowed
//! reference, `crate::reference::visibility`) and in
//! `shaders/inc/bvh.glsl` from the words of [`Bvh::gpu_data`], uploaded
//! once per scene. Every triangle blocks light from both sides; triangles
//! of zero area are left out (they cannot block a ray), so no degenerate
//! triangle reaches a traversal.

use crate::scene::Scene;
use glam::DVec3;
use thiserror::Error;

/// The deepest a node may be: the GPU traversal's stack holds this many
/// entries (`BVH_STACK` in shaders/layout.txt), and a range still too large
/// at this depth becomes one leaf.
pub const MAX_DEPTH: usize = crate::layout::BVH_STACK as usize;
/// At most this many triangles: node and triangle indices travel to the
/// GPU as f32, exact below 2^24 (and a node count below twice this).
pub const MAX_TRIANGLES: usize = 1 << 23;
/// Centroid bins per axis of the SAH sweep.
const BINS: usize = 16;
/// A range this small becomes a leaf when no split is cheaper.
const MAX_LEAF: usize = 4;
/// Words per node and per triangle in [`Bvh::gpu_data`].
pub const NODE_VEC4S: usize = crate::layout::BVH_NODE_VEC4S as usize;
pub const TRIANGLE_VEC4S: usize = crate::layout::BVH_TRIANGLE_VEC4S as usize;

#[derive(Debug, Error, PartialEq)]
pub enum BvhError {
    #[error(
        "{triangles} triangles: the shadow BVH holds at most {MAX_TRIANGLES} (use --shadows pcss or off)"
    )]
    TooLarge { triangles: usize },
    #[error("object {object}: triangle {triangle} has a NaN or infinite vertex")]
    NonFinite { object: String, triangle: usize },
}

/// One node: its box and either two children (`count == 0`: `index` and
/// `index + 1`) or a leaf's `count` triangles from `index`.
#[derive(Clone, Copy, Debug)]
pub struct Node {
    pub lo: DVec3,
    pub hi: DVec3,
    pub index: u32,
    pub count: u32,
}

/// A triangle: its corners, and which way it faces: `outward` is +1 when
/// `(v1 - v0) x (v2 - v0)` points the way its vertex normals do, -1 when
/// against them (a mesh wound either way), so `outward (e1 x e2)` is the
/// side its surface shades.
#[derive(Clone, Copy, Debug)]
pub struct Triangle {
    pub v: [DVec3; 3],
    pub outward: f64,
}

impl Triangle {
    fn lo(&self) -> DVec3 {
        self.v[0].min(self.v[1]).min(self.v[2])
    }
    fn hi(&self) -> DVec3 {
        self.v[0].max(self.v[1]).max(self.v[2])
    }
    fn centroid(&self) -> DVec3 {
        (self.v[0] + self.v[1] + self.v[2]) / 3.0
    }
    /// The outward geometric normal (not unit).
    pub fn normal(&self) -> DVec3 {
        self.outward * (self.v[1] - self.v[0]).cross(self.v[2] - self.v[0])
    }
}

/// A hit: the distance along the ray and the triangle (in [`Bvh::triangles`]).
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f64,
    pub triangle: usize,
}

#[derive(Debug)]
pub struct Bvh {
    /// The root is node 0 (for a scene without triangles, a box at the
    /// origin that no traversal opens: `count == 0` there is no leaf).
    pub nodes: Vec<Node>,
    /// In leaf order.
    pub triangles: Vec<Triangle>,
    /// The deepest leaf's depth (the root is 0).
    pub depth: usize,
    /// Triangles of zero area, left out.
    pub dropped: usize,
    /// Each triangle's index in the list it was built from, in leaf order
    /// (for [`scene_triangles`], the scene's triangles in object order).
    pub source: Vec<u32>,
}

/// What a build made, for users: counts, depth and time.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BvhStats {
    pub triangles: usize,
    pub dropped: usize,
    pub nodes: usize,
    pub depth: usize,
    pub build_ms: f64,
    /// Bytes on the GPU.
    pub bytes: usize,
}

fn area(lo: DVec3, hi: DVec3) -> f64 {
    let d = (hi - lo).max(DVec3::ZERO);
    2.0 * (d.x * d.y + d.y * d.z + d.z * d.x)
}

/// The triangles of `scene`'s objects, in object order, each facing the
/// way its vertex normals do.
pub fn scene_triangles(scene: &Scene) -> Result<Vec<Triangle>, BvhError> {
    let mut out = Vec::new();
    for o in &scene.objects {
        let vs = &o.mesh.vertices;
        for (k, t) in o.mesh.indices.chunks_exact(3).enumerate() {
            let at = |i: u32| {
                let v = vs[i as usize];
                (
                    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64),
                    DVec3::new(v[3] as f64, v[4] as f64, v[5] as f64),
                )
            };
            let (p0, n0) = at(t[0]);
            let (p1, n1) = at(t[1]);
            let (p2, n2) = at(t[2]);
            if !(p0.is_finite() && p1.is_finite() && p2.is_finite()) {
                return Err(BvhError::NonFinite {
                    object: o.name.clone(),
                    triangle: k,
                });
            }
            let g = (p1 - p0).cross(p2 - p0);
            let outward = if g.dot(n0 + n1 + n2) < 0.0 { -1.0 } else { 1.0 };
            out.push(Triangle {
                v: [p0, p1, p2],
                outward,
            });
        }
    }
    Ok(out)
}

impl Bvh {
    /// The hierarchy of `scene`'s triangles.
    pub fn from_scene(scene: &Scene) -> Result<Bvh, BvhError> {
        Bvh::build(scene_triangles(scene)?)
    }

    /// Binned SAH over `triangles` (zero-area ones dropped): each range is
    /// split where `A_L N_L + A_R N_R` is least over 16 centroid bins on
    /// each axis, kept as a leaf when that is no cheaper than the range
    /// itself and it holds at most 4 triangles, split at the median of its
    /// widest centroid axis when the bins cannot separate it.
    pub fn build(triangles: Vec<Triangle>) -> Result<Bvh, BvhError> {
        check_count(triangles.len())?;
        let before = triangles.len();
        let (tris, kept): (Vec<Triangle>, Vec<u32>) = triangles
            .into_iter()
            .zip(0u32..)
            .filter(|(t, _)| t.normal().length_squared() > 0.0)
            .unzip();
        let dropped = before - tris.len();
        let prims: Vec<Prim> = tris
            .iter()
            .map(|t| Prim {
                lo: t.lo(),
                hi: t.hi(),
                c: t.centroid(),
            })
            .collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut b = Builder {
            prims: &prims,
            order: &mut order,
            nodes: vec![Node {
                lo: DVec3::ZERO,
                hi: DVec3::ZERO,
                index: 0,
                count: 0,
            }],
            depth: 0,
        };
        b.split(0, 0, tris.len(), 0);
        let (nodes, depth) = (b.nodes, b.depth);
        let triangles = order.iter().map(|&i| tris[i as usize]).collect();
        let source = order.iter().map(|&i| kept[i as usize]).collect();
        Ok(Bvh {
            nodes,
            triangles,
            depth,
            dropped,
            source,
        })
    }

    /// Its counts, with the build time the caller measured.
    pub fn stats(&self, build_ms: f64) -> BvhStats {
        BvhStats {
            triangles: self.triangles.len(),
            dropped: self.dropped,
            nodes: self.nodes.len(),
            depth: self.depth,
            build_ms,
            bytes: 16 * (self.nodes.len() * NODE_VEC4S + self.triangles.len() * TRIANGLE_VEC4S),
        }
    }

    /// Whether anything lies on the ray `o + t d` for `t in (0, tmax)`.
    pub fn occluded(&self, o: DVec3, d: DVec3, tmax: f64) -> bool {
        self.trace(o, d, tmax, false).is_some()
    }

    /// The nearest hit on `o + t d`, `t in (0, tmax)`.
    pub fn closest(&self, o: DVec3, d: DVec3, tmax: f64) -> Option<Hit> {
        self.trace(o, d, tmax, true)
    }

    /// The traversal both share: a stack of nodes, boxes by slabs,
    /// triangles by Moller-Trumbore from both sides; any hit ends it
    /// unless `nearest`, which shortens the ray to each hit instead.
    fn trace(&self, o: DVec3, d: DVec3, mut tmax: f64, nearest: bool) -> Option<Hit> {
        // No triangles: the root is an empty box, not a node with children.
        if self.triangles.is_empty() {
            return None;
        }
        let inv = DVec3::ONE / d;
        let mut stack = [0u32; MAX_DEPTH + 1];
        let mut sp = 1;
        let mut best = None;
        while sp > 0 {
            sp -= 1;
            let node = self.nodes[stack[sp] as usize];
            if !slab(node.lo, node.hi, o, inv, tmax) {
                continue;
            }
            if node.count == 0 {
                stack[sp] = node.index;
                stack[sp + 1] = node.index + 1;
                sp += 2;
                continue;
            }
            for k in node.index..node.index + node.count {
                if let Some(t) = intersect(&self.triangles[k as usize], o, d, tmax) {
                    let hit = Hit {
                        t,
                        triangle: k as usize,
                    };
                    if !nearest {
                        return Some(hit);
                    }
                    tmax = t;
                    best = Some(hit);
                }
            }
        }
        best
    }

    /// The hierarchy as vec4s for `shaders/inc/bvh.glsl`: each node as
    /// `(lo, index), (hi, count)` with its box rounded outward to f32,
    /// then each triangle as `(v0, outward), (v1 - v0, 0), (v2 - v0, 0)`
    /// (f32 vertices are exact: the meshes are f32); indices are exact in
    /// f32 below [`MAX_TRIANGLES`].
    pub fn gpu_data(&self) -> Vec<[f32; 4]> {
        let down = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32].map(|x| x.next_down());
        let up = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32].map(|x| x.next_up());
        let mut out = Vec::with_capacity(
            self.nodes.len() * NODE_VEC4S + self.triangles.len() * TRIANGLE_VEC4S,
        );
        for n in &self.nodes {
            let (lo, hi) = (down(n.lo), up(n.hi));
            out.push([lo[0], lo[1], lo[2], n.index as f32]);
            out.push([hi[0], hi[1], hi[2], n.count as f32]);
        }
        let f = |v: DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        for t in &self.triangles {
            out.push(f(t.v[0], t.outward));
            out.push(f(t.v[1] - t.v[0], 0.0));
            out.push(f(t.v[2] - t.v[0], 0.0));
        }
        out
    }
}

/// Refuses more than [`MAX_TRIANGLES`] triangles.
pub fn check_count(triangles: usize) -> Result<(), BvhError> {
    if triangles > MAX_TRIANGLES {
        return Err(BvhError::TooLarge { triangles });
    }
    Ok(())
}

/// Whether the ray `o + t d` (`inv = 1/d`) meets the box for some
/// `t in [0, tmax]`. A zero component of `d` gives infinite slab
/// distances, and NaN where the origin lies on the slab's plane: `max`
/// and `min` ignore NaN, so that axis then does not cut the interval.
fn slab(lo: DVec3, hi: DVec3, o: DVec3, inv: DVec3, tmax: f64) -> bool {
    let t0 = (lo - o) * inv;
    let t1 = (hi - o) * inv;
    let near = t0.min(t1);
    let far = t0.max(t1);
    let enter = near.x.max(near.y).max(near.z).max(0.0);
    let exit = far.x.min(far.y).min(far.z).min(tmax);
    enter <= exit
}

/// Moller-Trumbore ("Fast, minimum storage ray/triangle intersection",
/// 1997), both faces: the hit distance in `(0, tmax)`, if any.
pub fn intersect(tri: &Triangle, o: DVec3, d: DVec3, tmax: f64) -> Option<f64> {
    let e1 = tri.v[1] - tri.v[0];
    let e2 = tri.v[2] - tri.v[0];
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - tri.v[0];
    let u = s.dot(pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if !(v >= 0.0 && u + v <= 1.0) {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0 && t < tmax).then_some(t)
}

struct Prim {
    lo: DVec3,
    hi: DVec3,
    c: DVec3,
}

struct Builder<'a> {
    prims: &'a [Prim],
    order: &'a mut [u32],
    nodes: Vec<Node>,
    depth: usize,
}

impl Builder<'_> {
    /// Makes node `at` over `order[start..end]`.
    fn split(&mut self, at: usize, start: usize, end: usize, depth: usize) {
        let ids = &self.order[start..end];
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let (mut clo, mut chi) = (lo, hi);
        for &i in ids {
            let p = &self.prims[i as usize];
            lo = lo.min(p.lo);
            hi = hi.max(p.hi);
            clo = clo.min(p.c);
            chi = chi.max(p.c);
        }
        if ids.is_empty() {
            (lo, hi) = (DVec3::ZERO, DVec3::ZERO);
        }
        self.depth = self.depth.max(depth);
        let n = end - start;
        let leaf = |nodes: &mut Vec<Node>| {
            nodes[at] = Node {
                lo,
                hi,
                index: start as u32,
                count: n as u32,
            }
        };
        let extent = chi - clo;
        if n <= 1 || depth >= MAX_DEPTH || extent.max_element() <= 0.0 {
            return leaf(&mut self.nodes);
        }
        let mid = match self.best_split(start, end, clo, extent) {
            Some((axis, bin, cost)) if cost < n as f64 * area(lo, hi) || n > MAX_LEAF => {
                let k = BINS as f64 / extent[axis];
                let prims = self.prims;
                let ids = &mut self.order[start..end];
                let mut m = 0;
                for j in 0..ids.len() {
                    let b =
                        (((prims[ids[j] as usize].c[axis] - clo[axis]) * k) as usize).min(BINS - 1);
                    if b <= bin {
                        ids.swap(j, m);
                        m += 1;
                    }
                }
                start + m
            }
            Some(_) => return leaf(&mut self.nodes),
            None if n <= MAX_LEAF => return leaf(&mut self.nodes),
            None => {
                // The bins put everything on one side (centroids packed
                // into one bin): the median of the widest axis.
                let axis = extent.max_position();
                let prims = self.prims;
                let ids = &mut self.order[start..end];
                ids.select_nth_unstable_by(n / 2, |&a, &b| {
                    prims[a as usize].c[axis].total_cmp(&prims[b as usize].c[axis])
                });
                start + n / 2
            }
        };
        let left = self.nodes.len();
        self.nodes[at] = Node {
            lo,
            hi,
            index: left as u32,
            count: 0,
        };
        let blank = self.nodes[at];
        self.nodes.push(blank);
        self.nodes.push(blank);
        self.split(left, start, mid, depth + 1);
        self.split(left + 1, mid, end, depth + 1);
    }

    /// The cheapest bin boundary: `(axis, last bin on the left, cost)`,
    /// cost `A_L N_L + A_R N_R`; `None` if no boundary has both sides
    /// non-empty.
    fn best_split(
        &self,
        start: usize,
        end: usize,
        clo: DVec3,
        extent: DVec3,
    ) -> Option<(usize, usize, f64)> {
        let mut best: Option<(usize, usize, f64)> = None;
        for axis in 0..3 {
            if extent[axis] <= 0.0 {
                continue;
            }
            let k = BINS as f64 / extent[axis];
            let empty = (
                DVec3::splat(f64::INFINITY),
                DVec3::splat(f64::NEG_INFINITY),
                0usize,
            );
            let mut bins = [empty; BINS];
            for &i in &self.order[start..end] {
                let p = &self.prims[i as usize];
                let b = (((p.c[axis] - clo[axis]) * k) as usize).min(BINS - 1);
                bins[b].0 = bins[b].0.min(p.lo);
                bins[b].1 = bins[b].1.max(p.hi);
                bins[b].2 += 1;
            }
            // Sweep from the right: the area and count right of each boundary.
            let mut right = [(0.0, 0usize); BINS];
            let (mut rlo, mut rhi, mut rn) = empty;
            for b in (1..BINS).rev() {
                rlo = rlo.min(bins[b].0);
                rhi = rhi.max(bins[b].1);
                rn += bins[b].2;
                right[b] = (if rn > 0 { area(rlo, rhi) } else { 0.0 }, rn);
            }
            let (mut llo, mut lhi, mut ln) = empty;
            for b in 0..BINS - 1 {
                llo = llo.min(bins[b].0);
                lhi = lhi.max(bins[b].1);
                ln += bins[b].2;
                let (ra, rn) = right[b + 1];
                if ln == 0 || rn == 0 {
                    continue;
                }
                let cost = area(llo, lhi) * ln as f64 + ra * rn as f64;
                if best.is_none_or(|(_, _, c)| cost < c) {
                    best = Some((axis, b, cost));
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests;
