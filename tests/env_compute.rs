//! The environment's precomputes as GPU compute passes (docs/math.md
//! section 5.7), on lavapipe with the validation layer: each against its
//! f64 twin (the same quadrature in the same order) and against the CPU
//! oracle the frame otherwise uses.

mod map_cache;

use closedlight::env::cubemap::Cubemap;
use closedlight::env::sh::{sh_project, sh_project_row, sh_reduce};
use closedlight::env::sky::Sky;
use closedlight::env::{EnvSource, Environment};
use closedlight::gpu::{Gpu, GpuOptions};
use closedlight::render::env_compute::EnvCompute;
use std::sync::Arc;

/// A cube of random texels in `[0, 1) x [0, 2) x [0.5, 1.5)` (seeded).
fn random_cube(m: usize, seed: u64) -> Cubemap {
    let mut rng = closedlight::rng::Rng::new(seed);
    let texels = (0..6 * m * m)
        .map(|_| [rng.uniform(), 2.0 * rng.uniform(), 0.5 + rng.uniform()])
        .collect();
    Cubemap::from_texels(m, texels)
}

/// The bundled forest map at faces of 64, flux-exact, from the shared
/// map cache.
fn forest() -> Environment {
    Environment::load(
        &EnvSource::Equirect(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/env/forest.exr"),
        ),
        64,
        Some(map_cache::cache()),
        &mut |_, _, _| {},
    )
    .unwrap()
}

fn gpu() -> Arc<Gpu> {
    Gpu::new(&GpuOptions {
        validation: true,
        ..Default::default()
    })
    .expect("Vulkan with validation (CI installs mesa-vulkan-drivers and vulkan-validationlayers)")
}

/// `max_i |a_i - b_i|` over the coefficients and channels, relative to the
/// norm of `b` (the L2 norm of the projected function).
fn rel_max(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let norm = b.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / norm
}

#[test]
fn the_gpu_sh_projection_is_its_twins_and_the_cpus() {
    let gpu = gpu();
    let compute = EnvCompute::new(&gpu).unwrap();
    let forest = forest();
    let sky = Sky::new(16.5, 3.0, 45.0, 172).unwrap().cubemap(32);
    // (what, cube, the bound against the CPU projection; see below).
    let cases: [(&str, Cubemap, f64); 3] = [
        ("random 8", random_cube(8, 7), 1e-4),
        ("sky 32 (a sun of 1e5 over texels of 1 to 10)", sky, 1e-6),
        ("forest 64", forest.cube.clone(), 1e-6),
    ];
    for (what, cube, bound) in &cases {
        let (got, time) = compute.sh_project(cube).unwrap();
        let msgs = gpu.validation_messages();
        assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
        let m = cube.size;
        let rows: Vec<_> = (0..6 * m)
            .map(|r| sh_project_row(cube, r / m, r % m))
            .collect();
        let twin = sh_reduce(&rows);
        let oracle = sh_project(cube);
        let (to_twin, to_oracle) = (rel_max(&got, &twin), rel_max(&got, &oracle));
        println!(
            "{what}: GPU against its twin {to_twin:.1e}, against the CPU projection {to_oracle:.1e}, {:.2} ms",
            time.gpu_ms
        );
        // f32 against f64, the same sums in the same order: each row adds
        // 4 M terms and the reduction 6 M rows, so as a random walk the
        // rounding grows like sqrt(24) M eps, 1.8e-5 of the largest term
        // at M = 64 (the linear worst case is 3.8e-5 of the sum of the
        // terms' sizes). Measured: at most 8.7e-8 of the norm; the bound
        // 1e-6 rests on that measurement, these sums being deterministic.
        assert!(to_twin < 1e-6, "{what}: {to_twin:.2e} from its twin");
        // The CPU projects `L - Lbar` and adds `Lbar` exactly; the plain
        // quadrature differs from it by `Lbar` times the 2 x 2 Gauss
        // rule's error on `integral Y_lm = 0`, which falls fast with M:
        // measured (f64 twin against CPU) 5.1e-5 at M = 8, 3.4e-8 at 32,
        // 4.7e-9 at 64.
        let twin_to_oracle = rel_max(&twin, &oracle);
        println!("  twin against the CPU projection {twin_to_oracle:.1e}");
        assert!(to_oracle < *bound, "{what}: {to_oracle:.2e} from the CPU");
    }
}

#[test]
fn the_gpu_dct_tables_are_their_twins_and_the_cpus() {
    use closedlight::env::dct::{all_images, all_images_separable};
    let gpu = gpu();
    let compute = EnvCompute::new(&gpu).unwrap();
    let forest = forest();
    let sky = Sky::new(16.5, 3.0, 45.0, 172).unwrap().cubemap(32);
    let cases: [(&str, Cubemap); 3] = [
        ("random 8", random_cube(8, 7)),
        ("sky 32 (a sun of 1e5 over texels of 1 to 10)", sky),
        ("forest 64", forest.cube.clone()),
    ];
    for (what, cube) in &cases {
        let (got, time) = compute.dct_tables(cube).unwrap().expect("M <= 836");
        let msgs = gpu.validation_messages();
        assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
        // The twin is rustdct's transform to 1e-13 (src/env/dct.rs), so
        // one bound serves both: the f32 passes add M terms a row, then M
        // rows, as a random walk sqrt(2 M) eps of the sum of the terms'
        // sizes, 1.4e-6 of the norm's scale at M = 64; the largest
        // coefficient is the face's mean, of that scale. Measured: at
        // most 4.9e-8 of the norm (the random cube's residual, a
        // difference of two tables); 1.7e-7 before the shaders reduced
        // the cosine's argument. The bound 2e-6.
        let twin = all_images_separable(cube);
        let oracle = all_images(cube);
        for (n, image) in ["radiance", "folded", "folded residual"].iter().enumerate() {
            let to_twin = rel_max(&got[n].c, &twin[n].c);
            let to_oracle = rel_max(&got[n].c, &oracle[n].c);
            println!(
                "{what}, {image}: GPU against its twin {to_twin:.1e}, against rustdct {to_oracle:.1e}"
            );
            assert_eq!(got[n].k, cube.size);
            assert!(
                to_twin < 2e-6,
                "{what} {image}: {to_twin:.2e} from its twin"
            );
            assert!(
                to_oracle < 2e-6,
                "{what} {image}: {to_oracle:.2e} from rustdct"
            );
        }
        println!("  {:.2} ms", time.gpu_ms);
    }
}

#[test]
fn the_gpu_block_means_are_their_twins() {
    use closedlight::shading::env_phong::block_means;
    let gpu = gpu();
    let compute = EnvCompute::new(&gpu).unwrap();
    let forest = forest();
    let sky = Sky::new(16.5, 3.0, 45.0, 172).unwrap().cubemap(32);
    let cases: [(&str, &Cubemap, &[usize]); 3] = [
        ("random 8", &random_cube(8, 7), &[1, 2, 8]),
        ("sky 32 (a sun of 1e5)", &sky, &[4, 16]),
        ("forest 64", &forest.cube, &[4, 8, 16]),
    ];
    for (what, cube, ks) in cases {
        for &k in ks {
            let (got, time) = compute.block_means(cube, k).unwrap().expect("k divides M");
            let msgs = gpu.validation_messages();
            assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
            // The twin is the CPU's block means (the same sums in the same
            // order, in f64). A block here adds N = (M/K)^2 <= 256 terms:
            // as a random walk sqrt(N) eps = 1e-6 of its mean, at worst N
            // eps = 1.5e-5 (eps = 6e-8, f32's half spacing). Measured: at
            // most 1.0e-6 (forest, K = 4: the random walk's); the bound
            // 1e-5, under the worst case.
            let twin = block_means(cube, k).unwrap();
            let worst = got
                .iter()
                .zip(&twin)
                .flat_map(|(g, t)| (0..3).map(move |c| (g[c] - t[c]).abs() / t[c].abs().max(1e-30)))
                .fold(0.0, f64::max);
            println!(
                "{what}, K = {k}: GPU against its twin {worst:.1e}, {:.2} ms",
                time.gpu_ms
            );
            assert!(worst < 1e-5, "{what} K = {k}: {worst:.2e}");
        }
    }
    // A K that does not divide the face: refused, as the CPU refuses it.
    assert!(compute.block_means(&forest.cube, 5).unwrap().is_none());
    assert!(block_means(&forest.cube, 5).is_err());
}

/// `sqrt(sum (a - b)^2 / sum b^2)` over texels and channels.
fn rel_rms(a: &Cubemap, b: &Cubemap) -> f64 {
    let (mut e, mut n) = (0.0, 0.0);
    for (x, y) in a.texels.iter().flatten().zip(b.texels.iter().flatten()) {
        e += (x - y) * (x - y);
        n += y * y;
    }
    (e / n).sqrt()
}

/// `sum_t L_t max(0, n.m_t)` in the green channel (`m_t` the texel's
/// vector moment): the cube's irradiance at `n` but for the texels the
/// horizon cuts, the same for both cubes compared.
fn green_irradiance(c: &Cubemap, n: glam::DVec3) -> f64 {
    c.texels
        .iter()
        .zip(&c.moment)
        .map(|(l, m)| l[1] * n.dot(*m).max(0.0))
        .sum()
}

#[test]
fn the_gpu_cube_from_an_equirect_is_its_twin_and_near_the_flux_exact_one() {
    use closedlight::env::load::HdrImage;
    use closedlight::env::resample::{cube_from_equirect_texel, gather_side};
    let gpu = gpu();
    let compute = EnvCompute::new(&gpu).unwrap();
    // A random 96 x 48 map with a "sun" of 1e4 (a source texel brighter
    // than the rest by 4 orders), and the forest (its flux-exact cube from
    // the shared cache).
    let mut rng = closedlight::rng::Rng::new(11);
    let mut texels: Vec<[f32; 3]> = (0..96 * 48)
        .map(|_| [rng.uniform() as f32, 2.0 * rng.uniform() as f32, 0.5])
        .collect();
    texels[20 * 96 + 33] = [1e4; 3];
    let random = HdrImage {
        width: 96,
        height: 48,
        texels,
        clamped_negative: 0,
    };
    let forest = forest();
    let forest_img = forest.source_image().unwrap();
    for (what, img, m) in [("random 96x48", &random, 8), ("forest", &*forest_img, 64)] {
        let (got, time) = compute.cube_from_equirect(img, m).unwrap().unwrap();
        let msgs = gpu.validation_messages();
        assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
        let n = gather_side(img.width, img.height, m);
        let twin = Cubemap::from_texels(
            m,
            (0..6 * m * m)
                .map(|i| cube_from_equirect_texel(img, m, i, n))
                .collect(),
        );
        // f32 against f64, the same boxes and sums: a box's edges are
        // phi and theta in f32, to about 4e-7 rad near 2 pi, so a
        // sub-cell's share of a source texel moves by that over the box's
        // width (3e-3 rad for the forest at n = 11), 1.2e-4 of a texel's
        // flux. A sun shows it most: measured 2.8e-5 (random, with its
        // sun) and 1.7e-4 (forest: its brightest texels are off by 1e-4).
        let to_twin = rel_rms(&got, &twin);
        println!(
            "{what}: {n} x {n} sub-cells, GPU against its twin {to_twin:.1e} RMS, {:.1} ms",
            time.gpu_ms
        );
        assert!(to_twin < 5e-4, "{what}: {to_twin:.2e} from its twin");
    }
    // The widest map lavapipe gathers into faces of 64, 2048 x 1024, on
    // the face that holds the pole (+y), where a sub-cell's box spans a
    // whole row: no loop ends early (its limit would leave a texel short).
    let mut rng = closedlight::rng::Rng::new(12);
    let wide = HdrImage {
        width: 2048,
        height: 1024,
        texels: (0..2048 * 1024)
            .map(|_| [rng.uniform() as f32, 1.0, 0.5])
            .collect(),
        clamped_negative: 0,
    };
    let (got, _) = compute.cube_from_equirect(&wide, 64).unwrap().unwrap();
    let n = gather_side(2048, 1024, 64);
    let face = 2 * 64 * 64..3 * 64 * 64;
    let worst = face
        .map(|i| {
            let t = cube_from_equirect_texel(&wide, 64, i, n);
            (got.texels[i][0] - t[0]).abs() / t[0]
        })
        .fold(0.0, f64::max);
    println!("2048 x 1024, +y face: {n} x {n} sub-cells, worst texel {worst:.1e} from its twin");
    assert!(worst < 1e-3, "{worst:.2e}");
    // Against the flux-exact cube (docs/math.md section 7.1): the boxes
    // move flux by up to half a source texel, so texels differ where the
    // map has edges, and integrals hardly: measured 8.7e-4 relative RMS
    // over texels, total flux 1.2e-5 and irradiance 2.7e-5 (worst of six
    // normals) at n = 11. The bounds are about twice those.
    let (got, _) = compute
        .cube_from_equirect(&forest_img, 64)
        .unwrap()
        .unwrap();
    let exact = &forest.cube;
    let texel_rms = rel_rms(&got, exact);
    let flux = |c: &Cubemap| -> f64 {
        c.texels
            .iter()
            .zip(&c.solid_angle)
            .map(|(l, a)| l[1] * a)
            .sum()
    };
    let flux_err = (flux(&got) - flux(exact)).abs() / flux(exact);
    let normals = [
        glam::DVec3::X,
        glam::DVec3::NEG_X,
        glam::DVec3::Y,
        glam::DVec3::NEG_Y,
        glam::DVec3::Z,
        glam::DVec3::new(0.3, 0.5, -0.8).normalize(),
    ];
    let irr_err = normals
        .iter()
        .map(|&n| {
            let (a, b) = (green_irradiance(&got, n), green_irradiance(exact, n));
            (a - b).abs() / b
        })
        .fold(0.0, f64::max);
    println!(
        "forest against flux-exact: texels {texel_rms:.1e} RMS, flux {flux_err:.1e}, irradiance {irr_err:.1e}"
    );
    assert!(texel_rms < 2e-3, "{texel_rms:.2e}");
    assert!(flux_err < 3e-5, "{flux_err:.2e}");
    assert!(irr_err < 6e-5, "{irr_err:.2e}");
}

/// Each prefiltered level's worst texel relative to the level's largest
/// (green channel), and the level.
fn worst_level(a: &[[f64; 3]], b: &[[f64; 3]], r: usize) -> (f64, usize) {
    use closedlight::shading::env_phong::{
        PREFILTER_LEVELS, prefilter_level_offset, prefilter_level_size,
    };
    (0..PREFILTER_LEVELS)
        .map(|j| {
            let o = prefilter_level_offset(r, j);
            let n = 6 * prefilter_level_size(r, j).pow(2);
            let top = b[o..o + n].iter().map(|t| t[1]).fold(0.0, f64::max);
            let e = (o..o + n)
                .map(|i| (a[i][1] - b[i][1]).abs())
                .fold(0.0, f64::max);
            (e / top, j)
        })
        .fold((0.0, 0), |w, x| if x.0 > w.0 { x } else { w })
}

#[test]
fn the_gpu_prefilter_is_its_twin_and_the_cpus_bake() {
    use closedlight::env::prefilter::prefilter;
    use closedlight::env::prefilter_plan::prefilter_twin;
    let gpu = gpu();
    let compute = EnvCompute::new(&gpu).unwrap();
    // Faces of 64, the smallest the GPU's rule holds on, and R = 2: the
    // levels' 24 to 96 texels (lavapipe runs this pass at about a fifth of
    // the CPU's speed; R = 32 takes it a minute). Every level's rule and
    // chunking is the same at any R.
    let sky = Sky::new(16.5, 3.0, 45.0, 172).unwrap().cubemap(64);
    for (what, cube) in [("random 64", random_cube(64, 3)), ("sky 64", sky)] {
        let r = 2;
        let (got, time) = compute.prefilter(&cube, r).unwrap();
        let msgs = gpu.validation_messages();
        assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
        let (twin, oracle) = (prefilter_twin(&cube, r), prefilter(&cube, r));
        let ((to_twin, j_twin), (to_oracle, j_oracle)) =
            (worst_level(&got, &twin, r), worst_level(&got, &oracle, r));
        println!(
            "{what}: GPU against its twin {to_twin:.1e} (level {j_twin}), against the CPU's bake {to_oracle:.1e} (level {j_oracle}), {:.0} ms",
            time.gpu_ms
        );
        // f32 against f64, the same nodes and sums in chunks of tiles:
        // measured 5.4e-6 (random) and 2.3e-6 (the sky, its sun 1e5 over
        // texels of 1 to 10) of a level's largest texel.
        assert!(to_twin < 1e-4, "{what}: {to_twin:.2e} from its twin");
        // The twin's rule against the CPU's bake: the same Gauss nodes,
        // but the merged levels' points at the face-plane centre, not the
        // moment direction (8.9e-4 and 1.5e-3 measured, at level 0).
        assert!(to_oracle < 2.5e-3, "{what}: {to_oracle:.2e} from the CPU");
    }
}

#[test]
fn the_gpu_irradiance_cube_is_its_twin_and_near_the_exact_one() {
    // The direct sum (docs/math.md section 5.7) on a random map at faces of
    // 16 (6 x 256 texels: one dispatch), on the sky with its sun and on the
    // forest at faces of 64 (24576 source texels: three dispatches of at
    // most 8192, lavapipe's loop limit), into cubes of 8 and 16.
    use closedlight::env::irradiance_direct::irradiance_twin;
    let gpu = gpu();
    let compute = EnvCompute::new(&gpu).unwrap();
    let forest = forest();
    let sky = Sky::new(16.5, 3.0, 45.0, 172).unwrap().cubemap(64);
    for (what, cube, r, exact) in [
        ("random 16", random_cube(16, 5), 8, None),
        ("sky 64", sky, 8, None),
        ("forest 64", forest.cube.clone(), 16, Some(&forest)),
    ] {
        let (got, time) = compute
            .irradiance_map(&cube, r)
            .unwrap()
            .expect("r is small");
        let msgs = gpu.validation_messages();
        assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
        let twin = irradiance_twin(&cube, r);
        let to_twin = rel_max(&got, &twin) * (got.len() as f64).sqrt();
        println!(
            "{what} into {r}: GPU against its twin {to_twin:.1e} of the RMS texel, {:.1} ms",
            time.gpu_ms
        );
        // f32 sums of 1536 to 24576 products against f64, in chunks:
        // a few 1e-7 relative per term.
        assert!(to_twin < 1e-5, "{what}: {to_twin:.2e} from its twin");
        if let Some(env) = exact {
            // The route's own error: the texels the horizon cuts are taken
            // as max(0, d.m_t), never above their clipped integral.
            let grid = Cubemap::uniform(r, [0.0; 3]);
            let reference: Vec<[f64; 3]> = (0..6 * r * r)
                .map(|i| env.reference(grid.texel_direction(i)))
                .collect();
            let below = twin
                .iter()
                .zip(&reference)
                .all(|(a, b)| (0..3).all(|c| a[c] <= b[c] * (1.0 + 1e-12)));
            let off = rel_max(&twin, &reference) * (twin.len() as f64).sqrt();
            println!("{what}: twin against the exact texel sum {off:.1e} of the RMS texel");
            assert!(below, "{what}: the direct sum above the exact one");
            assert!(off < 2e-3, "{what}: {off:.2e} from the exact sum");
        }
    }
    // What `render --precompute gpu` does: the frame then reads the GPU's
    // cube, not the exact one, and a second call makes nothing.
    use closedlight::technique::EnvMethod;
    use closedlight::technique::env::make_on;
    let method = EnvMethod::IrradianceMap(8);
    let exact = forest.gpu_data(method).unwrap();
    let made = make_on(&forest, method, &|cube, r| {
        Ok(compute.irradiance_map(cube, r).unwrap().unwrap().0)
    })
    .unwrap();
    assert!(made);
    let again = make_on(&forest, method, &|_, _| panic!("made twice"));
    assert!(again.unwrap());
    let read = forest.gpu_data(method).unwrap();
    let gpu_cube = compute.irradiance_map(&forest.cube, 8).unwrap().unwrap().0;
    assert!(
        read.iter()
            .zip(&gpu_cube)
            .all(|(a, b)| (0..3).all(|c| a[c] == b[c] as f32)),
        "the frame does not read the GPU's cube"
    );
    assert!(read != exact, "the GPU's cube is the exact one to the bit");
}

#[test]
fn report_dynamic_env_prints_its_rows() {
    // 32x32 (the glossy rows at 16x16), one sky, validation on: every
    // method at every rate, the frame's cost as the sum the docs state,
    // and what must hold whatever the timing.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
        .args([
            "report",
            "dynamic-env",
            "--json",
            "--quick",
            "--size",
            "32x32",
            "--validation",
        ])
        .env("CLOSEDLIGHT_CACHE_DIR", map_cache::dir())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<serde_json::Value> = stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // --quick: 17 diffuse methods and 2 glossy ones, on one sky.
    assert_eq!(rows.len(), 19 * 3, "19 methods x 3 rates:\n{stdout}");
    let glossy = rows.iter().filter(|r| r["glossy"] == true).count();
    assert_eq!(glossy, 2 * 3, "{stdout}");
    let get = |m: &str, every: Option<u64>, f: &str| -> f64 {
        rows.iter()
            .find(|r| r["method"] == m && r["change_every"].as_u64() == every)
            .unwrap_or_else(|| panic!("no row {m} {every:?}"))[f]
            .as_f64()
            .unwrap()
    };
    for r in &rows {
        let (s, p, f) = (
            r["shading_ms"].as_f64().unwrap(),
            r["precompute_ms"].as_f64().unwrap(),
            r["frame_ms"].as_f64().unwrap(),
        );
        let want = s + r["change_every"].as_f64().map_or(0.0, |c| p / c);
        assert!((f - want).abs() <= 1e-9 * want, "{r}");
        // Monte Carlo reads the cube; every other method makes something.
        let own = r["own_ms"].as_f64().unwrap();
        let mc = r["method"].as_str().unwrap().starts_with("mc:");
        assert!(if mc { own == 0.0 } else { own > 0.0 } && s > 0.0, "{r}");
    }
    // The frames from the GPU's coefficients and from the CPU's agree (the
    // coefficients differ by 1e-7 of their norm: section 5.7; the GPU rows
    // render an environment carrying the GPU's).
    let (gpu, cpu) = (
        get("sh:2 (SH on the GPU)", Some(1), "error"),
        get("sh:2 (SH on the CPU)", Some(1), "error"),
    );
    assert!((gpu - cpu).abs() <= 1e-4 * cpu, "GPU {gpu} CPU {cpu}");
    // So do the frames from the GPU's DCT tables (5e-8 of their norm from
    // rustdct's, the_gpu_dct_tables_are_their_twins_and_the_cpus).
    for m in ["dct:4", "dct:8", "dct-paper-mean:8"] {
        let (gpu, cpu) = (
            get(&format!("{m} (DCT on the GPU)"), Some(1), "error"),
            get(m, Some(1), "error"),
        );
        assert!((gpu - cpu).abs() <= 1e-4 * cpu, "{m}: GPU {gpu} CPU {cpu}");
    }
    // The GPU's direct sum lies under the exact irradiance cube where the
    // horizon cuts texels (1.7e-4 of the RMS texel on the forest,
    // the_gpu_irradiance_cube_is_its_twin_and_near_the_exact_one; measured,
    // not bounded, and more where the cut texel is the sun). Measured here
    // (32x32): errors 1.22e-2 against 1.25e-2; 1.29e-2 against 1.30e-2 at
    // 128x128 over three skies. The bound, 1e-3 apart, is a twelfth of the
    // error: a GPU cube off the map would be far outside it.
    let (gpu, cpu) = (
        get("irradiance-map:16 (on the GPU)", Some(1), "error"),
        get("irradiance-map:16", Some(1), "error"),
    );
    assert!((gpu - cpu).abs() <= 1e-3, "GPU {gpu} CPU {cpu}");
    // Monte Carlo's error falls with N (fixed seeds); the paper's
    // constant-distance model is biased well above env-dct at the same K.
    let mc: Vec<f64> = ["mc:16", "mc:64", "mc:256", "mc:4096"]
        .iter()
        .map(|m| get(m, None, "error"))
        .collect();
    assert!(mc.windows(2).all(|w| w[0] > w[1]), "{mc:?}");
    let (paper, dct) = (
        get("dct-paper-mean:8", None, "error"),
        get("dct:8", None, "error"),
    );
    // Measured on this sky at 32x32: 4.9 times (22 times at 128x128 over
    // three skies, docs/results.md).
    assert!(paper > 3.0 * dct, "paper {paper}, dct {dct}");
}

/// `render --precompute`: `gpu` makes the cube and the glossy bake on the
/// GPU, each cached under its own key, and the DCT tables (`dct:4`) and
/// the importance table (`rt:4` under the map) in memory, and renders what
/// `cpu` renders to within the two routes' differences; `auto` on lavapipe
/// (a CPU device) gathers the cube there and bakes on the CPU.
#[test]
fn render_makes_a_new_maps_precomputes_where_it_is_told() {
    let dir = std::env::temp_dir().join(format!("closedlight-precompute-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let forest = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/env/forest.exr");
    let render = |mode: &str, cache: &std::path::Path| {
        let out = dir.join(format!("{mode}.png"));
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_closedlight"))
            .args([
                "render",
                "--size",
                "24x24",
                "--spp",
                "1",
                "--validation",
                "--quiet",
            ])
            .args(["--env-phong-method", "prefiltered:2", "--precompute", mode])
            .arg("--env")
            .arg(&forest)
            .arg("--out")
            .arg(&out)
            .env("CLOSEDLIGHT_CACHE_DIR", cache)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{mode}: {stderr}");
        // No pass fell back to the CPU unseen (each says so on stderr).
        assert!(!stderr.contains("warning: the GPU's"), "{mode}: {stderr}");
        image::open(&out).unwrap().to_rgb8()
    };
    let names = |d: &std::path::Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let (gpu_cache, auto_cache) = (dir.join("gpu"), dir.join("auto"));
    let on_gpu = render("gpu", &gpu_cache);
    let on_cpu = render("cpu", &map_cache::dir());
    render("auto", &auto_cache);
    let (g, a) = (names(&gpu_cache), names(&auto_cache));
    println!("gpu: {g:?}\nauto: {a:?}");
    let prefixed = |v: &[String], p: &str| v.iter().filter(|n| n.starts_with(p)).count();
    assert_eq!(
        (
            prefixed(&g, "env-"),
            prefixed(&g, "phong-prefiltered-gpu-r2-"),
            g.len()
        ),
        (1, 1, 2),
        "{g:?}"
    );
    assert_eq!(
        (
            prefixed(&a, "env-"),
            prefixed(&a, "phong-prefiltered-r2-"),
            a.len()
        ),
        (1, 1, 2),
        "{a:?}"
    );
    // The gathered cube's hash is its own: not the flux-exact cube's file.
    let flux = names(&map_cache::dir());
    assert!(
        !flux.contains(&g[0]),
        "{} is the flux-exact cube's key",
        g[0]
    );
    // The cubes differ by 8.3e-4 RMS and the bakes by 1.5e-3 of a level's
    // largest texel, the DCT tables by 5e-8 of their norm (the tests
    // above), and the shadow rays draw the same distribution (2e-7 in
    // total variation) through another table, so other directions at one
    // sample: a few 8-bit levels at most. Measured: mean 0.11, worst 3.
    let diffs: Vec<i32> = on_gpu
        .as_raw()
        .iter()
        .zip(on_cpu.as_raw())
        .map(|(&a, &b)| (a as i32 - b as i32).abs())
        .collect();
    let mean = diffs.iter().sum::<i32>() as f64 / diffs.len() as f64;
    let worst = *diffs.iter().max().unwrap();
    println!("gpu against cpu: mean {mean:.3}, worst {worst} (8-bit levels)");
    assert!(mean < 0.5 && worst <= 4, "mean {mean}, worst {worst}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The GPU's importance table (docs/math.md section 12.3.1) is its twin's to
/// the bit for the shares it made, those shares are the f64 ones to f32's
/// accuracy, and its buckets, counted directly, draw each texel with the
/// probability it states.
#[test]
fn the_gpu_importance_table_is_its_twins_and_draws_what_it_states() {
    use closedlight::env::alias::{ONE, exact_shares, sweep_gpu_data, sweep_table};
    use closedlight::env::importance::EnvSampler;
    let gpu = gpu();
    let compute = EnvCompute::new(&gpu).unwrap();
    let forest = forest();
    let sky = Sky::new(16.5, 3.0, 45.0, 172).unwrap().cubemap(32);
    let black = Cubemap::from_texels(4, vec![[0.0; 3]; 96]);
    let cases: [(&str, &Cubemap); 4] = [
        ("random 8", &random_cube(8, 7)),
        ("sky 32 (a sun of 1e5)", &sky),
        ("forest 64", &forest.cube),
        ("black 4 (by solid angle)", &black),
    ];
    for (what, cube) in cases {
        let (got, time) = compute.alias_table(cube).unwrap().expect("M <= 836");
        let msgs = gpu.validation_messages();
        assert!(msgs.is_empty(), "validation layer: {msgs:#?}");
        let n = cube.texels.len();
        // The bucket pass in integers, from the GPU's own shares: the twin
        // must be met exactly in the aliases and the thresholds (each a
        // 32-bit fraction rounded to f32 once, by a correctly rounded
        // conversion, on both sides), and in the probabilities but for
        // their division, which Vulkan allows 2.5 ulp (3e-7): 1e-6.
        let twin = sweep_gpu_data(cube, &sweep_table(&got.shares));
        for (i, (g, t)) in got.data.chunks(2).zip(twin.chunks(2)).enumerate() {
            assert_eq!(g[0][..3], t[0][..3], "{what}: texel {i}'s radiance");
            assert_eq!(g[1], t[1], "{what}: bucket {i}");
            assert!(
                (g[0][3] - t[0][3]).abs() <= 1e-6 * t[0][3],
                "{what}: texel {i}'s probability {} against {}",
                g[0][3],
                t[0][3]
            );
        }
        // The shares against f64's: the weight, a block's sum (B =
        // ceil(sqrt(n)) terms), the sum of the blocks (n / B) and the
        // division each round in f32, at worst (2 sqrt(n) + 8) eps
        // relative, 1.9e-5 at n = 24576 (eps = 6e-8); and the fraction
        // is cut to 2^-32. Measured: at most 4.2e-7 (forest). The bound 2e-5.
        let exact = exact_shares(cube);
        let worst = got
            .shares
            .iter()
            .zip(&exact)
            .map(|(&g, &e)| g.abs_diff(e).saturating_sub(1) as f64 / e.max(1) as f64)
            .fold(0.0, f64::max);
        // What the buckets draw, counted over the buckets from the GPU's
        // f32 thresholds and aliases, against the probabilities the GPU
        // states: the table's own consistency, with no twin. Each f32
        // threshold is within 2^-25 of a bucket of the exact one (3e-8),
        // and each stated probability within two roundings and a 2.5-ulp
        // division of the exact one, 4.5 ulp of 2^-23 (under 6e-7 of n P
        // buckets), so texel t may be off by (k_t + 1) 3e-8 + 6e-7 n P_t
        // buckets, k_t the buckets that give it. Measured: at most 0.12 of
        // that, on lavapipe, whose division is exact.
        let (mut drawn, mut givers) = (vec![0.0f64; n], vec![0usize; n]);
        for k in 0..n {
            let (threshold, alias) = (got.data[2 * k + 1][0] as f64, got.data[2 * k + 1][1]);
            drawn[k] += threshold;
            drawn[alias as usize] += 1.0 - threshold;
            givers[alias as usize] += 1;
        }
        let stated: Vec<f64> = got.data.chunks(2).map(|t| t[0][3] as f64).collect();
        let worst_drawn = (0..n)
            .map(|t| {
                let np = n as f64 * stated[t];
                (drawn[t] - np).abs() / ((givers[t] + 1) as f64 * 3e-8 + 6e-7 * np)
            })
            .fold(0.0, f64::max);
        // Against the probabilities of the frame's table, Vose's in f64
        // (the same distribution): total variation, the most any event's
        // probability differs. The shares' 2e-5, and the sweep's end,
        // which keeps what rounding left (at most the shares' miss, 5e-3
        // buckets of 24576 for the forest). Measured: at most 2.0e-7.
        let cpu = EnvSampler::new(cube);
        let tv: f64 = stated
            .iter()
            .zip(&cpu.prob)
            .map(|(g, c)| (g - c).abs())
            .sum::<f64>()
            / 2.0;
        let sum: u64 = got.shares.iter().sum();
        println!(
            "{what}: shares {worst:.1e} from f64's (miss {:.1e} buckets), drawn {worst_drawn:.2} of its bound from stated, total variation {tv:.1e} from Vose's, {:.2} ms",
            (sum as f64 - (n as u64 * ONE) as f64) / ONE as f64,
            time.gpu_ms
        );
        assert!(worst < 2e-5, "{what}: shares {worst:.2e}");
        assert!(
            worst_drawn < 1.0,
            "{what}: drawn {worst_drawn:.2} of its bound"
        );
        assert!(tv < 2e-5, "{what}: total variation {tv:.2e}");
    }
    // A map whose weights would overflow the passes' f32 sums is refused
    // (the frame keeps Vose's, in f64).
    let mut huge = vec![[1.0; 3]; 96];
    huge[5] = [1e38; 3];
    let huge = Cubemap::from_texels(4, huge);
    assert!(compute.alias_table(&huge).unwrap().is_none());
}
