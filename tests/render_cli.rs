//! `apf render`: images written and read back, scoring against an observation, and every kind
//! of bad image or camera refused with a clear message and exit 31.

use apf::sensor::{Camera, DepthImage};
use image::{ImageBuffer, Luma, Rgb};
mod common;

use common::{apf, temp};
use std::path::Path;

fn path(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temp path")
}

#[test]
fn renders_a_noisy_observation_and_scores_scenes_against_it() {
    let out = temp("observed.png");
    let preview = temp("preview.png");
    let (code, _, stderr) = apf(&[
        "render",
        "problems/cluttered-tower-of-colgate.pddl",
        "--out",
        path(&out),
        "--preview",
        path(&preview),
        "--noise",
        "kinect",
        "--seed",
        "4",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let image = DepthImage::read_png(&out, &Camera::kinect_pr2())
        .expect("a 16-bit PNG of the camera's size");
    assert!(image.valid_count() > 50_000);
    assert!(image::open(&preview).expect("a PNG").as_rgb8().is_some());
    let score = |problem: &str| {
        let (code, stdout, stderr) = apf(&[
            "render",
            problem,
            "--observed",
            path(&out),
            "--downsample",
            "2",
        ]);
        assert_eq!(code, 0, "{stderr}");
        stdout
            .trim()
            .strip_prefix("log p(z | x) = ")
            .expect("a score line")
            .parse::<f64>()
            .expect("a number")
    };
    // The scene that was photographed explains the picture better than another one.
    assert!(
        score("problems/cluttered-tower-of-colgate.pddl") > score("problems/three-stacked.pddl")
    );
}

#[test]
fn bad_depth_images_are_input_errors() {
    let camera = Camera::kinect_pr2();
    let (w, h) = (camera.intrinsics.width, camera.intrinsics.height);
    let good = temp("good.png");
    ImageBuffer::<Luma<u16>, Vec<u16>>::from_fn(w, h, |_, _| Luma([1500]))
        .save(&good)
        .expect("write");
    let wrong_size = temp("wrong-size.png");
    ImageBuffer::<Luma<u16>, Vec<u16>>::from_fn(320, 240, |_, _| Luma([1500]))
        .save(&wrong_size)
        .expect("write");
    let eight_bit = temp("eight-bit.png");
    ImageBuffer::<Luma<u8>, Vec<u8>>::from_fn(w, h, |_, _| Luma([150]))
        .save(&eight_bit)
        .expect("write");
    let rgb = temp("rgb.png");
    ImageBuffer::<Rgb<u8>, Vec<u8>>::from_fn(w, h, |_, _| Rgb([1, 2, 3]))
        .save(&rgb)
        .expect("write");
    let zeros = temp("zeros.png");
    ImageBuffer::<Luma<u16>, Vec<u16>>::from_fn(w, h, |_, _| Luma([0]))
        .save(&zeros)
        .expect("write");
    let truncated = temp("truncated.png");
    let bytes = std::fs::read(&good).expect("read");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).expect("write");
    let not_png = temp("not.png");
    std::fs::write(&not_png, "P2 1 1 255 0").expect("write");
    let cases = [
        (
            &wrong_size,
            "is 320 x 240 pixels, but the camera's images are 640 x 480",
        ),
        (
            &eight_bit,
            "is 8-bit grayscale; expected a 16-bit grayscale PNG",
        ),
        (&rgb, "is a colour (RGB) image"),
        (&zeros, "has no valid pixel"),
        (&truncated, "cannot be decoded"),
        (&not_png, "cannot be decoded"),
        (&temp("missing.png"), "cannot read depth image"),
    ];
    for (file, expected) in cases {
        let (code, _, stderr) = apf(&[
            "render",
            "problems/two-blocks-stacked.pddl",
            "--observed",
            path(file),
        ]);
        assert_eq!(code, 31, "{}: {stderr}", file.display());
        assert!(stderr.contains(expected), "{}: {stderr}", file.display());
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let (code, _, stderr) = apf(&[
        "render",
        "problems/two-blocks-stacked.pddl",
        "--observed",
        path(&good),
    ]);
    assert_eq!(code, 0, "{stderr}");
    // A float image with NaN is refused at the library's door.
    let error = DepthImage::from_metres(2, 1, vec![1.0, f32::NAN]).expect_err("NaN is no depth");
    assert!(error.to_string().contains("at pixel (1, 0)"), "{error}");
}

#[test]
fn bad_cameras_are_input_errors() {
    let base = "width = 640\nheight = 480\nfy = 525.0\ncx = 319.5\ncy = 239.5\n";
    let cases = [
        (
            format!("{base}fx = -525.0\nposition = [0.0, -1.0, 1.2]\nlook_at = [0.0, 0.0, 0.0]\n"),
            "a focal length must be a positive number",
        ),
        (
            format!("{base}fx = 525.0\nposition = [0.0, nan, 1.2]\nlook_at = [0.0, 0.0, 0.0]\n"),
            "must be finite",
        ),
        (
            format!("{base}fx = 525.0\nposition = [0.0, -1.0, 1.2]\nlook_at = [0.0, 0.0, inf]\n"),
            "`look_at` must be finite",
        ),
        (
            format!("{base}fx = 525.0\nposition = [0.0, -1.0]\nlook_at = [0.0, 0.0, 0.0]\n"),
            "expected an array of length 3",
        ),
        ("width = 640\n".to_string(), "missing field"),
    ];
    let out = temp("camera-out.png");
    for (index, (text, expected)) in cases.iter().enumerate() {
        let camera = temp(&format!("camera-{index}.toml"));
        std::fs::write(&camera, text).expect("write");
        let (code, _, stderr) = apf(&[
            "render",
            "problems/two-blocks-stacked.pddl",
            "--camera",
            path(&camera),
            "--out",
            path(&out),
        ]);
        assert_eq!(code, 31, "{text}: {stderr}");
        assert!(stderr.contains(expected), "{text}: {stderr}");
    }
    // A ROS camera_info for the intrinsics, at a quarter of the resolution.
    let yaml = temp("camera.yaml");
    std::fs::write(&yaml, "image_width: 160\nimage_height: 120\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [131.25, 0, 79.5, 0, 131.25, 59.5, 0, 0, 1]\n").expect("write");
    let (code, _, stderr) = apf(&[
        "render",
        "problems/two-blocks-stacked.pddl",
        "--camera",
        path(&yaml),
        "--out",
        path(&out),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let image = image::open(&out).expect("written");
    assert_eq!((image.width(), image.height()), (160, 120));
}

#[test]
fn nothing_asked_is_a_usage_error() {
    let (code, _, stderr) = apf(&["render", "problems/two-blocks-stacked.pddl"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--out"), "{stderr}");
}
