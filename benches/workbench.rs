//! Cost of one workbench UI frame with 20,000 particles in each viewport
//! (`cargo bench --bench workbench`), rendered by whatever wgpu adapter there
//! is (Mesa's lavapipe on a machine without a GPU: a software rasteriser, so
//! these are upper bounds for a real GPU). Three cases: nothing changed
//! (the views are reused), the camera moving (both viewports re-render
//! their particles), and the colour mode changing (instances rebuilt as well).
//! Before those, the solver rates of the live default scene: both models
//! running free (as `shatter gui` starts them, one thread each on two cores)
//! for 20 s of wall time while the UI draws, in steps per second.
//!
//! Each frame is stepped and rendered to an image (the read-back makes it an
//! upper bound too); the runs are paused, so the solver threads take no time
//! from the frame.

use egui_kittest::Harness;
use shatter::gui::{AppOptions, ColorMode, Settings, Workbench};

#[path = "../tests/suite/common/workbench.rs"]
mod workbench_harness;

const PARTICLES: usize = 20_000;

fn main() {
    let probe = std::panic::catch_unwind(|| {
        egui_kittest::wgpu::WgpuTestRenderer::from_setup(egui_kittest::wgpu::default_wgpu_setup())
    });
    if probe.is_err() {
        eprintln!("no wgpu adapter: the workbench benchmarks need one (Mesa's lavapipe will do)");
        return;
    }
    live_rates();
    divan::main();
}

/// Steps per second of both runs of the default scene, as the workbench's
/// overlay shows them, after 20 s of running with the UI drawing.
fn live_rates() {
    let mut h = harness(true, false, Settings::default());
    let start = std::time::Instant::now();
    let mut frames = 0u32;
    while start.elapsed().as_secs_f64() < 20.0 {
        h.step();
        frames += 1;
    }
    let wall = start.elapsed().as_secs_f64();
    let st = h.state().statuses();
    let rate = |k: usize| st[k].as_ref().map_or(f64::NAN, |s| s.steps_per_s);
    let t_min = |k: usize| st[k].as_ref().map_or(f64::NAN, |s| s.t_s / 60.0);
    println!(
        "live default scene ({} particles): hydro {:.1} steps/s ({:.0} sim min), solid {:.1} steps/s ({:.0} sim min), UI {:.1} frames/s over {wall:.1} s",
        h.state().applied.particles,
        rate(0),
        t_min(0),
        rate(1),
        t_min(1),
        f64::from(frames) / wall
    );
}

/// The workbench off-screen, with the solver threads as `shatter gui`
/// chooses them.
fn harness(playing: bool, lockstep: bool, settings: Settings) -> Harness<'static, Workbench> {
    workbench_harness::off_screen(
        [1600.0, 1000.0],
        AppOptions {
            playing,
            lockstep,
            threads: 0,
            record_dir: None,
            settings,
        },
    )
}

/// The workbench with both runs started and their first frames drawn.
fn workbench() -> Harness<'static, Workbench> {
    let settings = Settings {
        particles: PARTICLES,
        ..Settings::default()
    };
    let mut h = harness(false, true, settings);
    while h.state().times_s().iter().any(Option::is_none) {
        h.step();
    }
    h.step();
    h
}

/// One UI frame, with the GPU's work finished and read back.
fn frame(h: &mut Harness<'static, Workbench>) {
    h.step();
    h.render().expect("render");
}

#[divan::bench(sample_count = 20, sample_size = 1)]
fn frame_unchanged(bencher: divan::Bencher) {
    let mut h = workbench();
    bencher.bench_local(|| frame(&mut h));
}

#[divan::bench(sample_count = 20, sample_size = 1)]
fn frame_camera_moving(bencher: divan::Bencher) {
    let mut h = workbench();
    bencher.bench_local(|| {
        h.state_mut().camera.yaw += 0.01;
        frame(&mut h);
    });
}

#[divan::bench(sample_count = 20, sample_size = 1)]
fn frame_colour_changing(bencher: divan::Bencher) {
    let mut h = workbench();
    let modes = [ColorMode::Material, ColorMode::Speed];
    let mut k = 0;
    bencher.bench_local(|| {
        k += 1;
        h.state_mut().color = modes[k % 2];
        frame(&mut h);
    });
}
