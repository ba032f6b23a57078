//! `phong-ltc` (docs/math.md section 16): the checked-in table is what
//! `closedlight fit-ltc` writes; at the table's nodes the method's error
//! against the exact lobe integral (adaptive quadrature, not Arvo's
//! recurrence) stays within the bound the reported fit error gives; at
//! its transform integrates the LTC density over the light (against
//! quadrature, and Lambert's formula for the identity); and its error
//! between nodes, on random lights against `phong-exact`, is measured and
//! held.

mod common;

use closedlight::geometry::real::V3;
use closedlight::shading::LightGeom;
use closedlight::shading::area_lambert::lambert_exact;
use closedlight::shading::area_phong::phong_exact;
use closedlight::shading::ltc::{
    NS, NT, Node, ltc_density, ltc_kernel, phong_ltc, s_of, table, theta_of,
};
use closedlight::shading::ltc_fit::fit_row;
use common::{Config, configs, ref_phong_real};
use glam::DVec3;

fn tangent(n: DVec3) -> DVec3 {
    let a = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    n.cross(a).normalize()
}

fn ltc(c: &Config, s: f64) -> f64 {
    let g: LightGeom<f64> = c.light.geom();
    phong_ltc(&g, V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r), s)
}

#[test]
fn the_checked_in_table_is_what_fit_ltc_writes() {
    // Three rows refitted (the fit is deterministic): the entries agree to
    // the file's 13 digits, the fit errors to its 5.
    let t = table();
    for i in [0, NS / 2, NS - 1] {
        for (j, (node, l1)) in fit_row(i).into_iter().enumerate() {
            let k = i * NT + j;
            let want = t.nodes[k];
            for (a, b) in [
                (node.m00, want.m00),
                (node.m02, want.m02),
                (node.m11, want.m11),
                (node.m20, want.m20),
                (node.m22, want.m22),
                (node.norm, want.norm),
            ] {
                assert!(
                    (a - b).abs() <= 1e-11 * a.abs().max(1.0),
                    "node ({i}, {j}): {a} vs {b}"
                );
            }
            assert!(
                (l1 - t.l1[k]).abs() <= 1e-4 * l1.max(1e-6),
                "node ({i}, {j}) l1"
            );
        }
    }
}

#[test]
fn at_the_nodes_the_error_is_within_the_fit_error_bound() {
    // At a node the table is the fit itself, and for any light
    // |S_ltc - S| = N |integral_P (D_ltc - D)| <= N L1 (docs/math.md 16).
    // S by adaptive quadrature of the lobe over the light at the node's
    // real s; L1 is itself a 4096-point estimate, so 1.25 L1 plus the
    // quadrature's 1e-9 is the limit.
    let t = table();
    let mut worst: f64 = 0.0;
    for (k, mut c) in configs(0x17c, 150).into_iter().enumerate() {
        let (i, j) = ((k * 7) % NS, (k * 13) % NT);
        let (s, theta) = (s_of(i), theta_of(j));
        c.r = (c.n * theta.cos() + tangent(c.n) * theta.sin()).normalize();
        let exact = ref_phong_real(&c, s);
        let got = ltc(&c, s);
        let node = t.nodes[i * NT + j];
        let bound = node.norm * t.l1[i * NT + j] / c.light.area();
        assert!(
            (got - exact).abs() <= 1.25 * bound + 1e-9 * exact.abs().max(1e-12),
            "node ({i}, {j}) s={s} theta={theta}: {got:e} vs {exact:e}, bound {bound:e}"
        );
        if bound > 0.0 {
            worst = worst.max((got - exact).abs() / bound);
        }
    }
    eprintln!("worst |S_ltc - S| / (N L1 / A) at the nodes: {worst:.3}");
}

#[test]
fn the_transform_integrates_the_ltc_over_the_light() {
    // Independent of the fit: for a node with the identity M^-1 and
    // N = pi the kernel is Lambert's formula (1e-10); for a sheared,
    // anisotropic, tilted M^-1 it equals the LTC density integrated over
    // the light by adaptive quadrature in the light's (u, v),
    // D_ltc(w) h / r^3 (1e-7 of the kernel), which is the identity
    // integral_P D_ltc = integral_(M^-1 P) D_o the method rests on.
    let identity = Node {
        m00: 1.0,
        m02: 0.0,
        m11: 1.0,
        m20: 0.0,
        m22: 1.0,
        norm: std::f64::consts::PI,
    };
    let skew = Node {
        m00: 2.1,
        m02: -0.7,
        m11: 1.6,
        m20: 0.4,
        m22: 0.9,
        norm: 1.0,
    };
    for c in configs(0x5eed, 120) {
        let g: LightGeom<f64> = c.light.geom();
        let (p, n, r) = (V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r));
        let want = lambert_exact(&g, p, n);
        let got = ltc_kernel(&g, p, n, r, &identity);
        // (1e-10: the frame's rotation rounds; lambert-exact's own error is 1e-11.)
        assert!(
            (got - want).abs() <= 1e-10 * want.abs().max(1e-300),
            "{got:e} vs {want:e}"
        );
        // The shading frame phong_ltc builds: z = n, x toward R.
        let t1 = (c.r - c.n * c.n.dot(c.r)).normalize();
        let t2 = c.n.cross(t1);
        let l = &c.light;
        let f = |u: f64, v: f64| {
            let x = l.corner() + l.edge1() * u + l.edge2() * v - c.p;
            let rr = x.length();
            let h = -l.normal().dot(x);
            if h <= 0.0 {
                return 0.0;
            }
            let w = x / rr;
            ltc_density(&skew, [t1.dot(w), t2.dot(w), c.n.dot(w)]) * h / (rr * rr * rr)
        };
        // D_ltc's kink, where (M^-1 w).z = 0: a plane through p, a line on the light.
        let m = t1 * skew.m20 + c.n * skew.m22;
        let kink = [m.dot(l.corner() - c.p), m.dot(l.edge1()), m.dot(l.edge2())];
        let quad =
            closedlight::shading::quadrature::integrate_unit_square(&f, &[kink], 1e-10, 1e-14);
        let got = ltc_kernel(&g, p, n, r, &skew);
        assert!(
            (got - quad).abs() <= 1e-7 * quad.abs() + 1e-12,
            "{got:e} vs quadrature {quad:e}"
        );
    }
}

#[test]
fn between_the_nodes_against_phong_exact_it_errs_as_measured() {
    // The approximation's own error, at integer s (phong-exact's) between
    // the nodes and random R: relative to the exact S where S exceeds 1e-3
    // of its largest in the set. Measured over the five s: median 0.17,
    // 90th percentile 0.89 (0.14 to 0.20 and 0.45 to 4.7 per s; worst 55x,
    // a light off the lobe where the LTC's tail puts light): the fit's own
    // floor (docs/math.md 16), not rounding. Held to 0.25 and 1.2, so that
    // a worse fit or a broken transform fails.
    let mut rel = Vec::new();
    for s in [2u32, 8, 50, 300, 2000] {
        let cs: Vec<Config> = configs(0x1a7 + s as u64, 300)
            .into_iter()
            .map(|mut c| {
                c.s = s;
                c
            })
            .collect();
        let exact: Vec<f64> = cs
            .iter()
            .map(|c| {
                let g: LightGeom<f64> = c.light.geom();
                phong_exact(&g, V3::from_d(c.p), V3::from_d(c.n), V3::from_d(c.r), s)
            })
            .collect();
        let peak = exact.iter().copied().fold(0.0, f64::max);
        let mut these = Vec::new();
        for (c, &e) in cs.iter().zip(&exact) {
            if e > 1e-3 * peak {
                these.push((ltc(c, s as f64) - e).abs() / e);
            }
        }
        these.sort_by(f64::total_cmp);
        eprintln!(
            "s = {s}: {} lights, relative error median {:.2e}, 90th percentile {:.2e}, worst {:.2e}",
            these.len(),
            these[these.len() / 2],
            these[these.len() * 9 / 10],
            these[these.len() - 1]
        );
        rel.extend(these);
    }
    rel.sort_by(f64::total_cmp);
    let (median, p90) = (rel[rel.len() / 2], rel[rel.len() * 9 / 10]);
    eprintln!("all: median {median:.2e}, 90th percentile {p90:.2e}");
    assert!(
        median <= 0.25 && p90 <= 1.2,
        "median {median:e}, p90 {p90:e}"
    );
}
