//! The lighting shader's own numerics (`report gpu-stiff`'s sweep, through
//! the probe of `eval --gpu`), with validation on: every GPU closed form on
//! the stiff and random inputs against its f64 twin fed the same f32
//! inputs. "bounded" is |gpu - ref| / max(|ref|, peak/200): at most 2e-4
//! means within 2e-4 relative, or within 1e-6 of the peak (the same light
//! seen head-on, the map's largest irradiance), where the true value is
//! tiny. Bounds per method are stated below with the measured worst.

#![allow(clippy::needless_range_loop)] // in gpu_common: per-channel loops
#![allow(clippy::neg_cmp_op_on_partial_ord)] // NaN fails a bound

mod gpu_common;
mod map_cache;

use closedlight::report::gpu_stiff::{
    StiffRow, area_rows, env_maps, env_rows, lobe_rows, textured_rows,
};
use std::sync::OnceLock;

/// The sweep, run once per test binary (about 40 s on lavapipe).
fn rows() -> &'static Vec<StiffRow> {
    static ROWS: OnceLock<Vec<StiffRow>> = OnceLock::new();
    ROWS.get_or_init(|| {
        let mut guard = gpu_common::renderer()
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        let (gpu, r) = &mut *guard;
        let mut rows = area_rows(r).unwrap();
        rows.extend(textured_rows(r).unwrap());
        // The bundled maps from the tests' shared cache (tests/map_cache).
        let maps = env_maps(Some(map_cache::cache())).unwrap();
        rows.extend(env_rows(r, &maps, 100).unwrap());
        rows.extend(lobe_rows(r, &maps, 100).unwrap());
        let msgs = gpu.validation_messages();
        assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
        rows
    })
}

fn family(method: &str) -> &str {
    method.split(':').next().unwrap_or(method)
}

#[test]
fn no_method_outputs_nan_inf_or_negative_values() {
    let bad: Vec<String> = rows()
        .iter()
        .filter(|r| r.nan + r.inf + r.negative > 0)
        .map(|r| {
            format!(
                "{} / {}: NaN {} Inf {} <0 {}",
                r.method, r.regime, r.nan, r.inf, r.negative
            )
        })
        .collect();
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn closed_forms_hold_their_stated_bounds_on_every_case() {
    // Stated bound per method family (measured worst on lavapipe in
    // brackets). 2e-4 for every method but these:
    // - lambert-exact, unit light 1e-6 .. 1e-5 from its own plane, offset
    //   so that p sees it edge-on [3.9e-3]: the spherical polygon is a
    //   sliver 1e-5 rad thin whose long edges cancel to 1e-5 in either
    //   form of Lambert's sum (docs/math.md section 2); 5e-3 there.
    // - a light nearly touching p away from the origin (1e-6 .. 1e-3 over
    //   its centre, 1e-4 .. 1e-3 over a point off it; docs/math.md
    //   section 1): over the centre the constant-distance models and the
    //   point baseline hold 2e-4 [2.4e-7, 3.7e-7, 1.3e-7; 2e-3 before the
    //   compensated centre offset], phong-exact 5e-3 [2.7e-3]. Off the
    //   centre, 1e-4 over a corner, the f32 light normal's rounding times
    //   the centre's offset over the height: the paper's models (Lambert
    //   and stable Phong) and the point baseline 5e-4 [2.04e-4],
    //   lambert-exact 5e-3 [1.3e-3]; phong-exact is held to nothing there
    //   [0.39, 1e-4 over a corner]: a known failure, reported by the sweep.
    // - the trinomial: held to nothing (below), as the paper writes it.
    // Everything else measured 1.5e-4 or less (env-phong-blocks:1 on a 3x3
    // sun 1.4e-4; the diffuse environment methods 7.9e-5, env-dct-paper on
    // a one-texel sun, env-dct-auto 6.9e-5).
    // The auto methods are held to their exact form's bounds (where they
    // take a cheap form, its bound is 2e-4 or tighter).
    let mut fails = Vec::new();
    for r in rows() {
        let f = match family(&r.method) {
            "lambert-auto" => "lambert-exact",
            "phong-auto" => "phong-exact",
            f => f,
        };
        if f.starts_with("phong-paper-trinomial") || f == "env-mc" || f == "env-phong-mc" {
            continue;
        }
        if f.contains("-textured-") {
            // Textured lights (docs/math.md section 17), measured worst in
            // brackets, each method against its own f64 twin:
            // - seen edge-on from 1e-6 above its plane, 1.5 light widths to
            //   the side: held to nothing for the Lambert ones. It is
            //   lambert-exact's own f32 sliver [0.14 for the untextured
            //   light there too, `eval --gpu` against `eval`: 1.12e-7
            //   against 9.80e-8], which dct and ltc multiply and every
            //   block of blocks repeats on a thinner sliver [1.4, 2.2].
            // - nearly touching p (1e-6 .. 1e-3): held to nothing but ltc.
            //   The blocks' cells put p over a cell's corner or edge at
            //   1e-6, where lambert-exact and phong-exact fail off the
            //   centre [7.7e-2 .. 1.85]; dct's f32 face sum on a horizon
            //   through the light 1e-4 from p [0.39 .. 3.3].
            // - the LTC ones: 5e-3, phong-ltc's bound [1.4e-3 on random
            //   lights, 1.3e-3 near a touching light]; phong-textured-
            //   blocks 5e-3 [1.5e-3 on random lights at d2/A 0.25, the
            //   one-texel hot spot: K^2 f32 phong_exact sums]; the rest
            //   2e-4.
            let lambert = f.starts_with("lambert-");
            let ltc = f.ends_with("-ltc");
            let edge_on = r.regime.ends_with("edge-on") && lambert;
            let touching = r.regime.ends_with("nearly touching p") && !ltc;
            if edge_on || touching {
                continue;
            }
            let bound = if ltc || f == "phong-textured-blocks" {
                5e-3
            } else {
                2e-4
            };
            if !(r.worst_bounded <= bound) {
                fails.push(format!(
                    "{} / {}: {:.2e} > {bound:e} ({})",
                    r.method, r.regime, r.worst_bounded, r.worst_case
                ));
            }
            continue;
        }
        let over_centre = r.regime.ends_with("over its centre");
        let off_centre = r.regime.ends_with("off its centre");
        let bound = match f {
            "lambert-exact" if r.regime.starts_with("distance") || off_centre => 5e-3,
            "phong-exact" if over_centre => 5e-3,
            "phong-exact" if off_centre => continue,
            // phong-ltc: lambert-exact in f32 on the light M^-1 stretches
            // (up to 76x at s = 1e4), after an f32 table lookup: measured
            // 2.2e-3 on random lights at s = 100 (median 2e-5), 6.3e-4 near
            // a touching light; its own error against phong-exact is 0.17
            // (median, tests/ltc.rs), far above either.
            "phong-ltc" => 5e-3,
            "lambert-paper-centre"
            | "lambert-paper-mean"
            | "phong-paper-stable-centre"
            | "phong-paper-stable-mean"
            | "point"
                if off_centre =>
            {
                5e-4
            }
            _ => 2e-4,
        };
        if !(r.worst_bounded <= bound) {
            fails.push(format!(
                "{} / {}: {:.2e} > {bound:e} ({})",
                r.method, r.regime, r.worst_bounded, r.worst_case
            ));
        }
    }
    assert!(fails.is_empty(), "{fails:#?}");
}

#[test]
fn the_constant_distance_models_hold_over_a_nearly_touching_light() {
    // The hidden stiff case: the paper's Lambert models were 2e-3 off
    // their own f64 value 1e-4 .. 1e-5 over a light's centre (the
    // centre's offset lost to rounding, then raised to the 4th power).
    // With the compensated offset: 2e-4 over the centre, on every case.
    for name in ["lambert-paper-centre", "lambert-paper-mean"] {
        let r = rows()
            .iter()
            .find(|r| r.method == name && r.regime.ends_with("over its centre"))
            .expect("the nearly-touching regime is swept");
        assert!(r.cases >= 24, "{r:?}");
        assert!(r.worst_bounded <= 2e-4 && r.worst_rel <= 2e-4, "{r:?}");
    }
}

#[test]
fn the_trinomial_failure_region_is_reported_not_hidden() {
    // The paper's trinomial expansion, kept as written: in f32 its
    // alternating sum loses every digit by s = 100 (measured median 0.4 on
    // the random lights at s = 1, 24, 100; worst 1.0 at s = 100).
    for name in ["phong-paper-trinomial-centre", "phong-paper-trinomial-mean"] {
        let shininess = rows()
            .iter()
            .find(|r| r.method == name && r.regime.starts_with("shininess"))
            .expect("a shininess row");
        assert!(shininess.worst_rel > 0.1, "{shininess:?}");
        let random = rows()
            .iter()
            .find(|r| r.method == name && r.regime.starts_with("random lights within"))
            .expect("a random row");
        assert!(random.median_rel > 0.01, "{random:?}");
    }
}

#[test]
fn only_the_papers_phong_model_leaves_the_f32_range_and_it_saturates() {
    // With the centre distance the model's cosine exceeds 1 on part of the
    // light; at s = 1e4 (and for the 1e6-area light) its f64 value passes
    // f32's range (1e44 .. 1e197): the shader writes 3e38, not inf.
    for r in rows() {
        if r.saturated > 0 {
            assert!(r.method.starts_with("phong-paper"), "{r:?}");
        }
    }
    assert!(
        rows()
            .iter()
            .any(|r| r.method == "phong-paper-stable-centre" && r.saturated > 0)
    );
}

#[test]
fn every_gpu_method_and_map_is_swept() {
    let methods: std::collections::BTreeSet<&str> =
        rows().iter().map(|r| family(&r.method)).collect();
    for e in closedlight::methods::AREA_METHODS
        .iter()
        .chain(closedlight::methods::ENV_METHODS)
        .chain(closedlight::methods::ENV_PHONG_METHODS)
        .chain(closedlight::methods::TEXTURED_METHODS)
    {
        if e.gpu.is_some() && e.name != "none" {
            assert!(methods.contains(e.name), "{} missing", e.name);
        }
    }
    for map in ["studio", "forest", "one-texel sun", "3x3-texel sun"] {
        assert!(rows().iter().any(|r| r.regime.starts_with(map)), "{map}");
    }
}
