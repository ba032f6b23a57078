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
    let forest = Environment::load(
        &EnvSource::Equirect(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/env/forest.exr"),
        ),
        64,
        Some(map_cache::cache()),
        &mut |_, _, _| {},
    )
    .unwrap();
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
        // 4 M terms and the reduction 6 M rows, so rounding grows like
        // sqrt(24) M eps, 1.8e-5 of the largest term at M = 64 at worst
        // and far less in practice (the terms' signs vary). Measured: at
        // most 8.7e-8 of the norm. 1e-6.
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
