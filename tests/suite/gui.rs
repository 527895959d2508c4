//! The workbench driven through its UI (egui_kittest, rendered with wgpu on
//! whatever adapter there is: Mesa's lavapipe in CI).
#![cfg(feature = "gui")]

use crate::common::workbench::off_screen;
use crate::common::{shatter, shatter_ok};
use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use shatter::gui::{AppOptions, ColorMode, Settings, Workbench};
use shatter::scenario::ModelKind;

fn harness(playing: bool) -> Harness<'static, Workbench> {
    harness_with(
        playing,
        Settings {
            particles: 400,
            ..Settings::default()
        },
        None,
    )
}

fn harness_with(
    playing: bool,
    settings: Settings,
    record_dir: Option<std::path::PathBuf>,
) -> Harness<'static, Workbench> {
    off_screen(
        [1400.0, 900.0],
        AppOptions {
            playing,
            lockstep: true,
            threads: 1,
            record_dir,
            settings,
        },
    )
}

#[test]
fn moving_the_angle_slider_and_applying_restarts_both_runs_with_the_new_angle() {
    let mut h = harness(false);
    h.step();
    assert_eq!(h.state().restarts, 1);
    assert_eq!(h.state().started_angles_deg(), [Some(45.0), Some(45.0)]);
    h.get_by_role_and_label(Role::Slider, "Impact angle [deg]")
        .set_value_accesskit(30.0);
    h.step();
    assert_eq!(h.state().settings.angle_deg, 30.0);
    // Nothing restarts before Apply.
    assert_eq!(h.state().restarts, 1);
    assert_eq!(h.state().started_angles_deg(), [Some(45.0), Some(45.0)]);
    h.get_by_label("Apply (restart both)").click();
    h.step();
    h.step();
    assert_eq!(h.state().restarts, 2);
    assert_eq!(h.state().started_angles_deg(), [Some(30.0), Some(30.0)]);
    assert!(
        h.state()
            .statuses()
            .iter()
            .all(|s| s.as_ref().is_some_and(|s| s.error.is_none()))
    );
}

#[test]
fn play_advances_simulated_time_in_both_models() {
    let mut h = harness(false);
    h.step();
    h.step();
    assert_eq!(h.state().times_s(), [Some(0.0), Some(0.0)]);
    h.get_by_label("Play").click();
    for _ in 0..6 {
        h.step();
    }
    let [a, b] = h.state().times_s();
    let (a, b) = (a.unwrap(), b.unwrap());
    // Lock-step: each UI frame waits for one 120 s frame of each model.
    assert!(a >= 480.0 && b >= 480.0, "hydro {a} s, solid {b} s");
    assert!(h.state().playing);
    h.get_by_label("Pause").click();
    h.step();
    assert!(!h.state().playing);
}

/// The top bar, with its live frame rates.
const TOP_BAR: egui::Rect =
    egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1400.0, 40.0));

/// Snapshot options for images rendered by a software rasterizer.
///
/// Mesa's llvmpipe/lavapipe compiles its shaders for the host CPU, and the
/// vector width it picks (AVX2, AVX-512) changes how colours are rounded:
/// the stored snapshot and a render on an AVX2-only EPYC differed by at most
/// 2/255 per channel, in 2784 pixels (186 of them above kittest's default
/// threshold of 0.6). The threshold is kittest's weighted YIQ distance, in
/// which a difference of 2/255 in every channel is at most 2.2; a colour
/// change of a particle or a panel is hundreds.
fn raster_tolerant() -> egui_kittest::SnapshotOptions {
    egui_kittest::SnapshotOptions::new().threshold(2.5)
}

/// Pixels that differ between two renders in the viewports' region (right
/// of the controls, between the top bar with its live rates and the plots).
fn changed_pixels(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    let (w, h) = a.dimensions();
    let mut n = 0;
    for y in 60..h.saturating_sub(280) {
        for x in 320..w {
            if a.get_pixel(x, y) != b.get_pixel(x, y) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn switching_the_colour_mode_changes_the_rendered_image() {
    let mut h = harness(false);
    // A few frames for the panels' layout to settle.
    for _ in 0..6 {
        h.step();
    }
    let material = h.render().expect("render");
    // The top bar shows live frame rates: masked out of the snapshot.
    h.mask(TOP_BAR);
    h.snapshot_options("workbench_material", &raster_tolerant());
    h.state_mut().color = ColorMode::Body;
    h.step();
    h.step();
    let body = h.render().expect("render");
    // The snapshot's tolerance still tells the body colours from the
    // material ones (the same mask, a copy of the stored snapshot).
    if std::env::var_os("UPDATE_SNAPSHOTS").is_none() {
        h.mask(TOP_BAR);
        let body_masked = h.render().expect("render");
        let dir = tempfile::tempdir().unwrap();
        std::fs::copy(
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/snapshots/workbench_material.png"
            ),
            dir.path().join("workbench_material.png"),
        )
        .unwrap();
        let result = egui_kittest::try_image_snapshot_options(
            &body_masked,
            "workbench_material",
            &raster_tolerant().output_path(dir.path()),
        );
        assert!(
            matches!(result, Err(egui_kittest::SnapshotError::Diff { diff, .. }) if diff > 20_000),
            "body colours pass the material snapshot: {result:?}"
        );
    }
    assert_eq!(material.dimensions(), body.dimensions());
    // The projectile is basalt and the target mostly ice, so material and
    // body colours differ on nearly every particle pixel of both views.
    let changed = changed_pixels(&material, &body);
    assert!(changed > 20_000, "{changed} pixels changed");
    // Back to material: the same picture again.
    h.state_mut().color = ColorMode::Material;
    h.step();
    h.step();
    let again = h.render().expect("render");
    if std::env::var_os("SHATTER_GUI_DEBUG").is_some() {
        material.save("/tmp/g_material.png").unwrap();
        body.save("/tmp/g_body.png").unwrap();
        again.save("/tmp/g_again.png").unwrap();
    }
    assert_eq!(changed_pixels(&material, &again), 0);
}

#[test]
fn gui_screenshot_renders_the_workbench_off_screen() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("w.png");
    shatter_ok(&[
        "gui",
        "--screenshot",
        png.to_str().unwrap(),
        "--frames",
        "4",
        "--particles",
        "300",
        "--width",
        "1200",
        "--height",
        "800",
    ]);
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (1200, 800));
    // Both viewports hold particles: red basalt and blue ice pixels left and right.
    let (w, h) = img.dimensions();
    let count = |x0: u32, x1: u32, red: bool| {
        (x0..x1)
            .flat_map(|x| (60..h - 280).map(move |y| (x, y)))
            .filter(|&(x, y)| {
                let p = img.get_pixel(x, y).0;
                if red {
                    p[0] > 100 && p[2] < 60
                } else {
                    p[2] > 100 && p[0] < 60
                }
            })
            .count()
    };
    let mid = 300 + (w - 300) / 2;
    for (x0, x1) in [(300, mid), (mid, w)] {
        assert!(
            count(x0, x1, true) > 500 && count(x0, x1, false) > 500,
            "{x0}..{x1}"
        );
    }
    let bad = shatter(&[
        "gui",
        "--screenshot",
        png.to_str().unwrap(),
        "--preset",
        "nonsense",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("hit-and-run"));
    // A size outside wgpu's guaranteed texture (or none) panicked in its
    // validation; it is bad input, and no picture is written.
    std::fs::remove_file(&png).unwrap();
    for (flag, v) in [("--width", "0"), ("--height", "8193"), ("--width", "-3")] {
        let bad = shatter(&["gui", "--screenshot", png.to_str().unwrap(), flag, v]);
        let err = String::from_utf8_lossy(&bad.stderr);
        assert_eq!(bad.status.code(), Some(2), "{flag} {v}: {err}");
        assert!(
            err.contains(&format!(
                "{flag} must be in 1 to 8192 (wgpu's guaranteed texture size, in points), got {v}"
            )),
            "{err}"
        );
        assert!(!png.exists());
    }
    // The contact and the particle count are held to the sliders' ranges:
    // a slider pulls an outside value into its range when drawn, so the
    // panel showed 300 particles beside runs started with 0.
    for (flag, v, range) in [
        ("--particles", "0", "300 to 20000"),
        ("--speed-vesc", "0.3", "0.5 to 10"),
        ("--angle-deg", "91", "0 to 90"),
        // Quoted as typed, not as a 309-digit number.
        ("--angle-deg", "1e308", "0 to 90"),
        ("--speed-vesc", "1e-320", "0.5 to 10"),
        // Read as a number, not as the flag `-i`.
        ("--angle-deg", "-inf", "0 to 90"),
    ] {
        let bad = shatter(&["gui", "--screenshot", png.to_str().unwrap(), flag, v]);
        let err = String::from_utf8_lossy(&bad.stderr);
        assert_eq!(bad.status.code(), Some(2), "{flag} {v}: {err}");
        assert!(
            err.contains(&format!(
                "{flag} must be in {range} (the slider's range), got {v}"
            )),
            "{err}"
        );
    }
    // A name the PNG encoder refuses, or a folder that is not there, is
    // refused before the render (it failed with 1 after seconds of it);
    // screenshot flags without --screenshot were ignored, and --frames 0
    // drew one frame.
    let dir = png.parent().unwrap();
    let txt = dir.join("shot.txt");
    let lost = dir.join("nowhere").join("shot.png");
    for (args, says) in [
        (
            vec!["--screenshot", txt.to_str().unwrap()],
            "the picture is a PNG; give a name ending in .png",
        ),
        (vec!["--screenshot", lost.to_str().unwrap()], "no folder"),
        (vec!["--frames", "5"], "--screenshot <FILE.png>"),
        (vec!["--width", "800"], "--screenshot <FILE.png>"),
        (
            vec!["--screenshot", png.to_str().unwrap(), "--frames", "0"],
            "must be at least 1",
        ),
        // A file scene runs as shipped: the contact flags were ignored.
        (
            vec![
                "--screenshot",
                png.to_str().unwrap(),
                "--preset",
                "shock-tube",
                "--angle-deg",
                "30",
            ],
            "--angle-deg sets the collision presets; `shock-tube` runs its scene",
        ),
        (
            vec![
                "--screenshot",
                png.to_str().unwrap(),
                "--preset",
                "rubber-rings",
                "--particles",
                "500",
            ],
            "--particles sets the collision presets",
        ),
    ] {
        let bad = shatter(&[&["gui"][..], &args].concat());
        let err = String::from_utf8_lossy(&bad.stderr);
        assert_eq!(bad.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!txt.exists() && !png.exists());
    }
}

/// Every preset starts in the models it has and advances; the shock tube
/// says why it has no solid run.
#[test]
fn every_preset_runs() {
    for (k, p) in shatter::gui::presets::PRESETS.iter().enumerate() {
        let mut settings = shatter::gui::settings_for(k);
        settings.particles = 300;
        let mut h = harness_with(true, settings, None);
        // Frame 0, then one lock-step frame.
        h.step();
        h.step();
        let w = h.state();
        for (side, t) in w.times_s().iter().enumerate() {
            match (t, &w.statuses()[side]) {
                (Some(t), Some(st)) => {
                    assert!(st.error.is_none(), "{}: {:?}", p.name, st.error);
                    assert!(*t > 0.0, "{}: side {side} did not advance", p.name);
                }
                _ => assert!(
                    p.name == "Shock tube" && side == 1,
                    "{}: side {side} has no run",
                    p.name
                ),
            }
        }
    }
}

/// Record writes both runs into one recording, under hydro/ and solid/;
/// each recording gets a file of its own.
#[cfg(feature = "rerun")]
#[test]
fn record_writes_both_runs_to_one_rrd() {
    let dir = tempfile::tempdir().unwrap();
    let settings = Settings {
        particles: 300,
        ..Settings::default()
    };
    let mut h = harness_with(false, settings, Some(dir.path().to_path_buf()));
    h.step();
    // A short recording first, then the one read below, well within a
    // second of it: the two were named by the second they began, and the
    // second overwrote the first.
    h.get_by_label("Record (.rrd)").click();
    h.step();
    h.step();
    h.get_by_label("Stop recording").click();
    h.step();
    h.step();
    h.get_by_label("Record (.rrd)").click();
    h.step();
    h.get_by_label("Play").click();
    for _ in 0..3 {
        h.step();
    }
    h.get_by_label("Stop recording").click();
    h.step();
    h.get_by_label("Pause").click();
    h.step();
    drop(h);
    let mut files: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    assert_eq!(files.len(), 2, "two recordings: {files:?}");
    // The longer one holds the played frames.
    files.sort_by_key(|p| std::fs::metadata(p).unwrap().len());
    let file = std::fs::File::open(&files[1]).unwrap();
    let mut entities = std::collections::BTreeSet::new();
    use rerun::external::re_log_encoding::DecoderApp;
    for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        let Ok(rerun::log::LogMsg::ArrowMsg(_, a)) = msg else {
            continue;
        };
        let chunk = rerun::log::Chunk::from_arrow_msg(&a).unwrap();
        entities.insert(chunk.entity_path().to_string());
    }
    for e in [
        "/hydro/particles",
        "/solid/particles",
        "/solid/damage",
        "/hydro/n_frag",
        "/solid/mean_damage",
    ] {
        assert!(entities.contains(e), "{e} missing: {entities:?}");
    }
}

#[test]
fn accuracy_preset_reaches_both_runs() {
    let settings = Settings {
        accuracy: Some("interactive"),
        ..Settings::default()
    };
    let h = harness_with(false, settings, None);
    for model in [ModelKind::Hydro, ModelKind::Solid] {
        let (s, _) = h.state().scenario(model).unwrap();
        let g = s.gravity.as_ref().unwrap();
        assert_eq!((g.theta, g.substeps), (0.7, 32), "{model:?}");
        assert_eq!(s.run.preset.as_deref(), Some("interactive"));
    }
    let (s, _) = harness(false).state().scenario(ModelKind::Hydro).unwrap();
    assert_eq!(s.gravity.as_ref().unwrap().theta, 0.5, "the scene's own");
}

#[test]
fn without_an_adapter_the_workbench_says_so_and_still_simulates() {
    // No `.wgpu()`: the creation context has no wgpu render state, as on a
    // machine without any adapter.
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_eframe(|cc| {
            Workbench::new(
                cc,
                AppOptions {
                    playing: true,
                    lockstep: true,
                    threads: 1,
                    record_dir: None,
                    settings: Settings {
                        particles: 400,
                        ..Settings::default()
                    },
                },
            )
        });
    for _ in 0..3 {
        h.step();
    }
    let notes = h.query_all_by_label_contains("no GPU adapter").count();
    assert!(notes >= 1, "the viewports say why they are off");
    assert!(
        h.query_by_label_contains("shatter run").is_some(),
        "and name the headless commands"
    );
    let [a, b] = h.state().times_s();
    assert!(a.unwrap() > 0.0 && b.unwrap() > 0.0, "both runs go on");
}

#[test]
fn hovering_picks_the_front_most_particle_under_the_pointer() {
    use shatter::gui::app::pick;
    use shatter::gui::render::Camera;
    let camera = Camera::default();
    let rect = egui::Rect::from_min_size(egui::pos2(100.0, 50.0), egui::vec2(800.0, 600.0));
    let (vp, right, up) = camera.matrices(rect.width() / rect.height());
    let axis = right.cross(&up) * 200.0;
    let at = |v: nalgebra::Vector3<f32>| [v.x, v.y, v.z];
    let target = nalgebra::Vector3::from(camera.target_km);
    // Two particles on the line of sight through the centre, one aside.
    let centers = [
        at(target + axis),
        at(target - axis),
        at(target + right * 0.5 * camera.distance_km),
    ];
    let depth = |c: &[f32; 3]| {
        let clip = vp * nalgebra::Vector4::new(c[0], c[1], c[2], 1.0);
        clip.z / clip.w
    };
    let front = if depth(&centers[0]) < depth(&centers[1]) {
        0
    } else {
        1
    };
    assert_eq!(pick(&camera, rect, &centers, rect.center()), Some(front));
    // Further than 8 points from every centre: nothing.
    let off = rect.center() + egui::vec2(0.0, 40.0);
    assert_eq!(pick(&camera, rect, &centers[..2], off), None);
    // The one aside is found where it is drawn, to the right of the centre.
    let clip = vp * nalgebra::Vector4::new(centers[2][0], centers[2][1], centers[2][2], 1.0);
    let sx = rect.left() + (0.5 + 0.5 * clip.x / clip.w) * rect.width();
    assert!(sx > rect.center().x + 10.0);
    let aside = egui::pos2(sx + 3.0, rect.center().y);
    assert_eq!(pick(&camera, rect, &centers, aside), Some(2));
}

#[test]
fn the_hover_text_names_the_particles_state() {
    use shatter::gui::app::hover_text;
    use shatter::stream::ParticleFrame;
    let p = ParticleFrame {
        dimension: 3,
        id: vec![3, 7],
        pos_m: vec![[0.0; 3]; 2],
        vel_mps: vec![[0.0; 3], [3.0, 4.0, 0.0]],
        mass_kg: vec![1.0; 2],
        rho_kgm3: vec![2700.0, 917.0],
        p_pa: vec![0.0, 1.5e9],
        u_jkg: vec![0.0, 2.0e5],
        material: vec![0, 1],
        body: vec![0, 1],
        fragment: Some(vec![0, 2]),
        damage: Some(vec![0.0, 0.25]),
        columns: Vec::new(),
    };
    let materials = ["basalt".to_string(), "ice".to_string()];
    let text = hover_text(&p, 1, &materials);
    for part in [
        "particle 7",
        "ice (body 1)",
        "rho = 917.0 kg/m^3",
        "p = 1.500e9 Pa",
        "|v| = 5.0 m/s",
        "fragment 2",
        "damage 0.250",
    ] {
        assert!(text.contains(part), "{part:?} missing from {text:?}");
    }
}

/// The workbench's scene shoots (`impact.aim = "shoot"`): each side's
/// status says how many tries its aim took and that they met the request,
/// no miss note is shown, and the contact its clock reports is the one
/// asked for, within the tolerances.
#[test]
fn each_side_reports_its_shooting_aim_and_meets_the_requested_contact() {
    let mut h = harness(true);
    let mut impacts = [None, None];
    for _ in 0..40 {
        h.step();
        impacts = h.state().statuses().map(|s| s.and_then(|s| s.impact));
        if impacts.iter().all(Option::is_some) {
            break;
        }
    }
    for (side, st) in h.state().statuses().iter().enumerate() {
        let st = st.as_ref().unwrap();
        assert!(!st.aiming(), "side {side} still aiming");
        let aim = st.aim.as_ref().expect("the live scene shoots");
        assert_eq!(aim.converged, Some(true), "side {side}: {aim:?}");
        assert!((1..=shatter::run::aim::MAX_TRIES).contains(&aim.tries));
        let i = impacts[side].expect("contact within 40 frames");
        // The slider's m/s use the run's own escape speed (its lattice's
        // masses, 3.5 % below the nominal at 2000 particles).
        let v_esc = h.state().escape_speed_mps();
        assert!(
            (i.speed_mps / i.speed_vesc / v_esc - 1.0).abs() < 1e-9,
            "{i:?} against v_esc = {v_esc}"
        );
        assert!((i.angle_deg - 45.0).abs() <= aim.tolerance_deg, "{i:?}");
        assert!(
            (i.speed_vesc / 1.5 - 1.0).abs() <= aim.tolerance_speed,
            "{i:?}"
        );
    }
    assert!(
        h.query_by_label_contains("None of the shooting aim's")
            .is_none(),
        "no miss note when the aim converged"
    );
}
