//! Techniques: every area-light and environment method of the registry
//! ([`crate::methods::table`]) is one unit in one file under [`area`] or
//! [`env`], [`env_phong`] or [`textured`], implementing [`AreaTechnique`],
//! [`EnvTechnique`], [`EnvPhongTechnique`] or [`TexturedTechnique`]. The
//! registry holds what the build sees (names, parameters, GLSL includes and
//! calls, sweep lists); the technique holds the Rust-side meaning (which
//! quantity, its E pairing, integer-shininess needs, preparation, GPU data,
//! coefficient count, stiff-sweep parameters, its reference). The rest of
//! the crate asks the handle ([`AreaMethod`], [`EnvMethod`]) and never
//! matches on a method or tests its name.
//!
//! [`cases`] holds the light configurations the area methods are measured on;
//! [`handle`] the one handle every kind implements: parsing, printing and
//! the registry check, generic over [`handle::Handle`]; [`data`] the frame
//! data each method declares and supplies, laid out by the frame.

pub mod area;
pub mod bounds;
pub mod data;
pub mod env;
pub mod env_phong;
pub mod handle;
pub mod shadows;
pub mod textured;

pub use crate::shading::cases::{self, Case, cases_at, stiff_cases};
pub use area::{
    AreaMethod, AreaTechnique, KernelArgs, KernelFloat, Quantity, check_area_inputs,
    closed_form_methods, evaluate_area, gpu_methods, mean_kernel,
};
pub use env::{EnvMethod, EnvTechnique, Prepared};
pub use env_phong::{EnvPhongMethod, EnvPhongTechnique, PreparedLobe};
pub use shadows::Shadows;
pub use textured::{TexturedMethod, TexturedTechnique, evaluate_textured};

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kind's registry table and technique files agree, by the one
    /// generic check ([`handle::check_registry`]).
    #[test]
    fn every_kind_registers_exactly_its_techniques() {
        handle::check_registry::<AreaMethod>();
        handle::check_registry::<TexturedMethod>();
        handle::check_registry::<EnvMethod>();
        handle::check_registry::<EnvPhongMethod>();
        handle::check_registry::<Shadows>();
    }

    /// Every slot a GPU method's registry row declares has its data (the
    /// frame lays out only what a method supplies, and a shader reading a
    /// slot nobody wrote reads another method's data). Chosen forms
    /// (env-auto) supply their choice's, checked as that method.
    fn check_declared_slots<H: handle::Handle + data::FrameData>(env: &crate::env::Environment) {
        for e in H::TABLE {
            let Some(g) = e.gpu else { continue };
            if g.is_chosen() {
                // Its choices are the table's methods: it declares what
                // they read.
                let others = H::TABLE.iter().filter_map(|o| o.gpu);
                let same = others.filter(|o| !o.is_chosen() && o.data == g.data);
                assert!(same.count() > 0, "{} declares its choices' slots", e.name);
                continue;
            }
            let Some(h) = H::resolve(e, e.param.map(|p| p.min.max(1))) else {
                assert!(g.data.is_empty(), "{} declares data", e.name);
                continue;
            };
            assert_eq!(h.slots(), g.data, "{}", e.name);
            for slot in h.slots() {
                let d = h.slot_data(*slot, Some(env)).unwrap().unwrap_or_default();
                assert!(
                    !d.is_empty(),
                    "{h} declares {} but supplies none",
                    slot.define
                );
            }
        }
    }

    /// The E pairing is stated by the technique (`irradiance_pair`) and in
    /// the registry (a lobe method's GPU `call`, the `E` the shader takes
    /// with its lobe): a lobe method's `call` is its pair's, and its pair
    /// a GPU method of the same kind, so the two cannot drift apart.
    #[test]
    fn a_lobe_methods_e_call_is_its_pairs() {
        /// The lobe methods of `methods` checked against `pair`'s answer.
        fn check<H: handle::Handle>(methods: Vec<H>, pair: impl Fn(H) -> H) -> usize {
            let mut lobed = 0;
            for m in methods {
                let (g, p) = (m.entry().gpu.unwrap(), pair(m));
                let pg = p
                    .entry()
                    .gpu
                    .unwrap_or_else(|| panic!("{m}'s pair {p} has no GPU form"));
                if g.lobe_call.is_some() {
                    assert_eq!(g.call, pg.call, "{m} pairs with {p}");
                    assert_eq!(
                        p.param(),
                        m.param().filter(|_| p.entry().param.is_some()),
                        "{m}"
                    );
                    lobed += 1;
                }
            }
            lobed
        }
        let lobed = check(area::gpu_methods(), AreaMethod::irradiance_method)
            + check(
                textured::gpu_methods_at(4),
                TexturedMethod::irradiance_method,
            );
        assert!(lobed >= 8, "{lobed} lobe methods");
    }

    /// The registry's frame defaults are GPU methods of their kinds.
    #[test]
    fn the_defaults_parse_as_frame_settings() {
        use crate::methods::defaults as d;
        assert!(matches!(AreaMethod::parse_frame(d::AREA), Ok(Some(_))));
        assert!(matches!(
            TexturedMethod::parse_frame(d::TEXTURED),
            Ok(Some(_))
        ));
        assert!(matches!(EnvMethod::parse_frame(d::RENDER_ENV), Ok(Some(_))));
        assert!(matches!(EnvMethod::parse_frame(d::VIEW_ENV), Ok(Some(_))));
        assert!(matches!(
            EnvPhongMethod::parse_frame(d::ENV_PHONG),
            Ok(Some(_))
        ));
        for s in [d::RENDER_SHADOWS, d::VIEW_SHADOWS] {
            assert!(Shadows::parse_frame(s).is_ok_and(Shadows::is_on), "{s}");
        }
    }

    #[test]
    fn every_declared_data_slot_is_supplied() {
        let cube = crate::geometry::cube::random_test_cube(4, 7);
        let env = crate::env::Environment::from_cubemap(cube, "random");
        check_declared_slots::<AreaMethod>(&env);
        check_declared_slots::<TexturedMethod>(&env);
        check_declared_slots::<EnvMethod>(&env);
        check_declared_slots::<EnvPhongMethod>(&env);
        check_declared_slots::<Shadows>(&env);
    }
}
