//! The lighting shader's own numerics (`report gpu-stiff`'s sweep, through
//! the probe of `eval --gpu`), with validation on: every GPU closed form on
//! the stiff and random inputs against its f64 twin fed the same f32
//! inputs. "bounded" is |gpu - ref| / max(|ref|, peak/200): at most 2e-4
//! means within 2e-4 relative, or within 1e-6 of the peak (the same light
//! seen head-on, the map's largest irradiance), where the true value is
//! tiny. Each method's bounds are its technique's
//! (`closedlight::technique::bounds`), stated there with the measured worst.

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
    // Each method is held to what its technique states
    // (`closedlight::technique::bounds`: 2e-4 but where the technique's
    // file says otherwise, with the measured worst and why); Monte Carlo
    // is measured in distribution elsewhere. This test names no method.
    use closedlight::technique::bounds::{Held, held};
    let mut fails = Vec::new();
    for r in rows() {
        let bound = match held(&r.method, &r.regime) {
            Some(Held::To(b)) => b,
            Some(Held::Nothing | Held::Statistical) => continue,
            None => {
                fails.push(format!("{}: no kind knows it", r.method));
                continue;
            }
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
fn the_nearly_touching_regime_is_swept_for_every_area_form() {
    // The hidden stiff case: the paper's Lambert models were 2e-3 off
    // their own f64 value 1e-4 .. 1e-5 over a light's centre (the
    // centre's offset lost to rounding, then raised to the 4th power).
    // Every GPU area form meets that regime, on 24 cases or more, and
    // every irradiance form held to the default bound there holds it in
    // plain relative error too (with the compensated offset the paper's
    // Lambert models measure 2.4e-7 and 3.7e-7).
    use closedlight::technique::bounds::{DEFAULT_BOUND, Held, held};
    let over: Vec<&closedlight::report::gpu_stiff::StiffRow> = rows()
        .iter()
        .filter(|r| r.regime.ends_with("over its centre"))
        .collect();
    let swept: std::collections::BTreeSet<&str> = over.iter().map(|r| family(&r.method)).collect();
    for e in closedlight::methods::AREA_METHODS
        .iter()
        .filter(|e| e.gpu.is_some())
    {
        if e.name != closedlight::methods::NONE_NAME {
            assert!(
                swept.contains(e.name),
                "{} is not swept over a light's centre",
                e.name
            );
        }
    }
    for r in over {
        assert!(r.cases >= 24, "{r:?}");
        let m: closedlight::technique::AreaMethod =
            closedlight::technique::AreaMethod::parse_gpu(&r.method).unwrap();
        if !m.is_phong() && held(&r.method, &r.regime) == Some(Held::To(DEFAULT_BOUND)) {
            assert!(r.worst_rel <= DEFAULT_BOUND, "{r:?}");
        }
    }
}

#[test]
fn every_stated_failure_still_fails() {
    // Each bound a technique states as "none" (held to nothing: the
    // paper's trinomial everywhere; phong-exact off a touching light's
    // centre; the textured forms edge-on or nearly touching) must still
    // fail on some regime it covers: a failure fixed and still exempted
    // hides the fix. Per method and stated bound, the worst of the rows it
    // covers is above the default bound.
    use closedlight::technique::bounds::{DEFAULT_BOUND, stated};
    let mut exempted: std::collections::BTreeMap<(&str, usize), f64> = Default::default();
    for r in rows() {
        let Some(Some(bounds)) = stated(&r.method) else {
            continue;
        };
        if let Some(i) = bounds.iter().position(|b| b.regimes.covers(&r.regime))
            && bounds[i].bound.is_none()
        {
            let worst = exempted.entry((&r.method, i)).or_insert(0.0);
            *worst = worst.max(r.worst_bounded);
        }
    }
    assert!(!exempted.is_empty(), "no stated failure is swept");
    for ((m, i), worst) in exempted {
        assert!(
            worst > DEFAULT_BOUND,
            "{m} holds {worst:.2e} where its bound {i} says it fails"
        );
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
