//! Real sensors: a real Kinect frame read in its own unit with the table found where its source
//! says (with and without the camera's pose); ROS 2 bags written by `scripts/write_depth_bag.py`
//! estimated as the PNGs they hold; bad sensor input refused with exit 31.

mod common;

use apf::sensor::pose::CameraPose;
use apf::sensor::table::Table;
use apf::sensor::{Camera, DepthRange, Intrinsics, RawDepth};
use common::{apf, kinect_frame, temp};
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::process::Command;

const REAL: &str = "tests/fixtures/sensors/real-kinect-perch-demo";

fn real(file: &str) -> String {
    format!("{REAL}/{file}")
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn real_camera() -> Camera {
    let pose = std::fs::read_to_string(repo(&real("camera_pose.yaml"))).expect("readable");
    Camera {
        intrinsics: Intrinsics {
            width: 640,
            height: 480,
            fx: 525.0,
            fy: 525.0,
            cx: 319.5,
            cy: 239.5,
        },
        pose: CameraPose::from_yaml(&pose, "camera_pose.yaml")
            .expect("a pose")
            .pose,
    }
}

#[test]
fn the_real_kinect_frame_is_read_in_tenths_of_a_millimetre_and_its_table_is_z_0() {
    let raw = RawDepth::read(&repo(&real("depth.png"))).expect("a 16-bit PNG");
    let converted = raw
        .to_metres(None, DepthRange::default(), "depth.png")
        .expect("a plausible unit");
    assert_eq!(converted.scale.name(), Some("0.1mm"));
    let camera = real_camera();
    let working = camera.downsampled(4);
    let image = converted.image.downsampled(4);
    // With the pose PERCH states, the fitted plane is the world's z = 0.
    let posed = Table::fit(&image, &working, true).expect("a table");
    let tilt = posed.table.tilt_degrees().expect("posed");
    assert!(
        tilt < 3.0,
        "the table is tilted {tilt:.2}° in the stated frame"
    );
    assert!(
        posed.table.plane.offset.abs() < 0.01,
        "the table is at z = {:.4} m in the stated frame",
        posed.table.plane.offset
    );
    let [x0, y0, x1, y1] = posed.table.extent;
    assert!(
        x0 < -0.179 && x1 > 0.141 && y0 < -0.398 && y1 > 0.010,
        "the objects' region lies on the table: {:?}",
        posed.table.extent
    );
    // Without it, the same plane: the normal the pose implies and the camera's height above it.
    let free = Table::fit(&image, &working, false).expect("a table without the pose");
    let up_in_optical = camera.pose.rotation.inverse() * Vector3::z();
    let angle = free.table.plane.normal.angle(&up_in_optical).to_degrees();
    assert!(angle < 3.0, "the pose-free plane is {angle:.2}° off");
    let height = free.table.camera(&camera).centre().z;
    assert!(
        (height - camera.centre().z).abs() < 0.01,
        "the camera is {height:.4} m above the pose-free plane, {:.4} m by the pose",
        camera.centre().z
    );
}

#[test]
fn the_real_frame_is_estimated_with_its_assumptions_stated_and_refused_in_millimetres() {
    let out = temp("real-estimate");
    let args = [
        "estimate",
        "--depth",
        &real("depth.png"),
        "--camera",
        &real("camera_info.yaml"),
        "--camera-pose",
        &real("camera_pose.yaml"),
        "--geometry",
        &real("objects.geometry.toml"),
        "--objects",
        "tide:tide-bottle,tilex:tilex-spray,glass:glass-7",
        "--max-iterations",
        "10",
        "--out",
        out.to_str().expect("utf-8"),
    ];
    let (code, stdout, stderr) = apf(&args);
    // Boxes for bottles may or may not explain the image: the fit is reported either way.
    assert!(code == 0 || code == 1, "exit {code}: {stderr}");
    assert!(
        stderr.contains("depth units not given: assuming 0.1mm"),
        "{stderr}"
    );
    assert!(stdout.contains("depth: 0.1mm"), "{stdout}");
    assert!(stdout.contains("table: fitted plane"), "{stdout}");
    assert!(stdout.contains("fit: "), "{stdout}");
    let table = Table::load(&out.join("table.toml")).expect("table.toml written");
    assert!(table.tilt_degrees().expect("posed") < 3.0);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("estimate.json")).expect("JSON"))
            .expect("JSON");
    assert!(json["fit"]["explained"].as_f64().is_some(), "{json}");

    let mut millimetres = args.to_vec();
    millimetres.truncate(3);
    millimetres.extend(["--depth-scale", "mm", "--objects", "glass:glass-7"]);
    millimetres.extend(["--geometry", args[8]]);
    let (code, _, stderr) = apf(&millimetres);
    assert_eq!(code, 31, "{stderr}");
    assert!(stderr.contains("outside the sensor's range"), "{stderr}");
    assert!(stderr.contains("the values fit 0.1mm"), "{stderr}");
}

#[test]
fn bad_poses_and_sizes_exit_31_naming_the_problem() {
    let depth = kinect_frame("problems/two-blocks-stacked.pddl", "sized.png", 0);
    let depth = depth.to_str().expect("utf-8");
    let cases: [(&[&str], &str); 2] = [
        (
            &["--camera-pose", "0,-1,1.2,0.5,0.5,0.5,0.6"],
            "has length 1.0",
        ),
        (&["--camera-pose", "0,-1,1.2"], "give x,y,z,qx,qy,qz,qw"),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["estimate", "--depth", depth, "--objects", "block1,block2"];
        args.extend(extra);
        let (code, _, stderr) = apf(&args);
        assert_eq!(code, 31, "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    // A 320 x 240 camera_info for a 640 x 480 image.
    let small = temp("small.yaml");
    std::fs::write(
        &small,
        "width: 320\nheight: 240\nK: [262.5, 0, 159.5, 0, 262.5, 119.5, 0, 0, 1]\n",
    )
    .expect("written");
    let (code, _, stderr) = apf(&[
        "estimate",
        "--depth",
        depth,
        "--camera",
        small.to_str().expect("utf-8"),
        "--objects",
        "block1",
    ]);
    assert_eq!(code, 31, "{stderr}");
    assert!(stderr.contains("is 640 x 480 pixels"), "{stderr}");
}

/// Writes a bag of `frames` with the repository's script; `None` (after a loud line) where
/// Python's `mcap-ros2-support` is not installed.
fn write_bag(name: &str, frames: &[PathBuf], extra: &[&str]) -> Option<PathBuf> {
    let available = Command::new("python3")
        .args(["-c", "import mcap_ros2.writer"])
        .status()
        .is_ok_and(|s| s.success());
    if !available {
        eprintln!("\n!!!! SKIPPED: python3 with mcap-ros2-support (PyPI) is needed to write test bags !!!!\n");
        return None;
    }
    let bag = temp(name);
    let mut command = Command::new("python3");
    command.arg(repo("scripts/write_depth_bag.py")).arg(&bag);
    command.args(frames).args(extra);
    let output = command.output().expect("python3 runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    Some(bag)
}

/// The bundled camera's pose as `--camera-pose` takes it.
fn bundled_pose() -> String {
    let pose = Camera::kinect_pr2().pose;
    let (t, q) = (pose.translation.vector, pose.rotation.into_inner());
    format!("{},{},{},{},{},{},{}", t.x, t.y, t.z, q.i, q.j, q.k, q.w)
}

/// The estimate's lines after the sensor's: the MAP graph, the fit, the tree and the poses,
/// without the timing.
fn estimate_lines(stdout: &str) -> Vec<String> {
    stdout
        .lines()
        .filter(|l| {
            !l.starts_with("depth:") && !l.starts_with("camera:") && !l.starts_with("table:")
        })
        .map(|l| match l.rfind(", ") {
            Some(cut) if l.starts_with("MAP graph") => l[..cut].to_string(),
            _ => l.to_string(),
        })
        .collect()
}

#[test]
fn a_bag_of_ten_frames_gives_the_estimates_of_its_pngs() {
    let problem = "problems/cluttered-tower-of-colgate.pddl";
    let frames: Vec<PathBuf> = (0..10)
        .map(|seed| kinect_frame(problem, &format!("frame-{seed}.png"), seed))
        .collect();
    let Some(bag) = write_bag("frames.mcap", &frames, &[]) else {
        return;
    };
    let pose = bundled_pose();
    let common = [
        "--objects",
        "block1,block2,colgate",
        "--camera-pose",
        &pose,
        "--table",
        "bundled",
    ];
    for (index, frame) in frames.iter().enumerate() {
        let mut from_png = vec!["estimate", "--depth", frame.to_str().expect("utf-8")];
        from_png.extend(common);
        // The law is bag = PNG: the same verdict (0, or 1 where the filter misses this frame's
        // clutter) and the same estimate.
        let (png_code, png_out, stderr) = apf(&from_png);
        assert!(png_code <= 1, "{stderr}");
        let index = index.to_string();
        let mut from_bag = vec![
            "estimate",
            "--bag",
            bag.to_str().expect("utf-8"),
            "--frame",
            &index,
        ];
        from_bag.extend(common);
        let (code, bag_out, stderr) = apf(&from_bag);
        assert_eq!(code, png_code, "{stderr}");
        assert!(
            bag_out.contains("depth: mm (0.001 m per unit) (given)"),
            "{bag_out}"
        );
        assert_eq!(
            estimate_lines(&bag_out),
            estimate_lines(&png_out),
            "frame {index}"
        );
    }
    // The same frames as 32FC1 metres: frame 3, found by its time.
    let Some(floats) = write_bag("floats.mcap", &frames, &["--encoding", "32FC1"]) else {
        return;
    };
    let mut by_time = vec![
        "estimate",
        "--bag",
        floats.to_str().expect("utf-8"),
        "--time",
        "0.31",
    ];
    by_time.extend(common);
    let (code, float_out, stderr) = apf(&by_time);
    assert_eq!(code, 0, "{stderr}");
    assert!(float_out.contains("depth: m (1 m per unit)"), "{float_out}");
    let mut png = vec!["estimate", "--depth", frames[3].to_str().expect("utf-8")];
    png.extend(common);
    let (_, png_out, _) = apf(&png);
    assert_eq!(estimate_lines(&float_out), estimate_lines(&png_out));

    // The agent replays the bag: a look a frame, actions logged (three at most, to be quick).
    let (code, stdout, stderr) = apf(&[
        "run",
        problem,
        "--bag",
        bag.to_str().expect("utf-8"),
        "--camera-pose",
        &pose,
        "--table",
        "bundled",
        "--max-actions",
        "3",
    ]);
    assert!(code == 0 || code == 1, "{stderr}");
    assert!(stdout.contains("replaying 10 frames"), "{stdout}");
    assert!(stdout.contains("frame 0: estimate"), "{stdout}");
    assert!(stdout.contains("no ground truth in a replay"), "{stdout}");
}

#[test]
fn bad_bags_exit_31_naming_the_problem() {
    let frame = kinect_frame("problems/two-blocks-stacked.pddl", "bad-bag-frame.png", 0);
    let frames = [frame];
    let Some(good) = write_bag("good.mcap", &frames, &[]) else {
        return;
    };
    let Some(colour) = write_bag("colour.mcap", &frames, &["--encoding", "rgb8"]) else {
        return;
    };
    let Some(small) = write_bag("small-info.mcap", &frames, &["--info-size", "320,240"]) else {
        return;
    };
    let [good, colour, small] = [good, colour, small].map(|p| p.display().to_string());
    let cases = [
        (vec!["--bag", &colour], "encoding `rgb8`"),
        (
            vec!["--bag", &good, "--depth-topic", "/kinect/depth"],
            "no messages on topic /kinect/depth; the bag's topics: /camera/depth/camera_info",
        ),
        (
            vec!["--bag", &small],
            "the image is 640 x 480 pixels, but /camera/depth/camera_info's camera_info says 320 x 240",
        ),
        (vec!["--bag", &good, "--frame", "5"], "holds 1 frames"),
        (
            vec!["--depth", "README.md"],
            "neither PNG, TIFF nor NumPy .npy",
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["estimate", "--objects", "block1,block2"];
        args.extend(extra);
        let (code, _, stderr) = apf(&args);
        assert_eq!(code, 31, "{args:?}: {stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}
