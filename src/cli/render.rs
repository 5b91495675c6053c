//! `apf render SCENE`: the depth image a camera sees of a scene, ideal or through the simulated
//! Kinect; optionally scored against an observed depth image.

use super::error::{code, CliError, CliResult};
use super::exit;
use super::output::{errln, outln};
use super::scene::{load_scene, Loaded, SceneSource};
use apf::filter::{Likelihood, LikelihoodKind};
use apf::render::Renderer;
use apf::scene::{violations, ValidityOptions};
use apf::sensor::{DepthImage, KinectNoise};
use clap::ValueEnum;
use std::path::PathBuf;
use std::time::Instant;

/// What `apf render` is asked.
#[derive(clap::Args)]
pub struct Request {
    #[command(flatten)]
    source: SceneSource,
    /// The camera: TOML (intrinsics and pose), or a ROS camera_info YAML for the intrinsics
    /// with the default pose (default: the bundled Kinect v1 on a PR2's head).
    #[arg(long, value_name = "FILE")]
    camera: Option<PathBuf>,
    /// Write the depth image here: 16-bit grayscale PNG in millimetres, 0 = no reading.
    #[arg(long, value_name = "PNG")]
    out: Option<PathBuf>,
    /// The sensor model applied to the ideal depth.
    #[arg(long, value_enum, default_value_t = Noise::None)]
    noise: Noise,
    /// The noise's seed: the same seed gives the same image.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write a colour-mapped picture of the depth image for people.
    #[arg(long, value_name = "PNG")]
    preview: Option<PathBuf>,
    /// Render at a resolution this many times coarser than the camera's (1, 2, 4, ...).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    downsample: u32,
    /// Score the scene's ideal rendering against this observed depth image (16-bit PNG of the
    /// camera's size) and print log p(z | x).
    #[arg(long, value_name = "PNG")]
    observed: Option<PathBuf>,
    /// The measurement model for `--observed`.
    #[arg(long, value_enum, default_value_t = LikelihoodKind::Robust)]
    likelihood: LikelihoodKind,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Noise {
    /// The ideal depth.
    None,
    /// A simulated Kinect v1: axial noise, disparity quantization, dropouts.
    Kinect,
}

/// Runs the subcommand: 0 rendered, 1 the axioms describe no valid scene graph, 2 nothing asked
/// for, 31 bad input (scene, camera or observed image).
pub fn run(request: &Request) -> CliResult {
    if request.out.is_none() && request.preview.is_none() && request.observed.is_none() {
        return Err(CliError::Usage(
            "nothing to do: give --out, --preview or --observed".into(),
        ));
    }
    let Loaded {
        scene, database, ..
    } = load_scene(&request.source)?;
    for violation in violations(&scene.graph, &database, &ValidityOptions::default()) {
        errln!("warning: the scene is not physically valid: {violation}");
    }
    let camera = super::input::load_camera(request.camera.as_deref())?;
    let working = camera.downsampled(request.downsample);
    let table = scene
        .graph
        .geometry_name(scene.graph.table())
        .unwrap_or_default()
        .to_string();
    let renderer = Renderer::new(working, &database, &table).map_err(CliError::input)?;
    let start = Instant::now();
    let ideal = renderer.render_scene(&scene.graph, &database);
    let render_time = start.elapsed();
    let image = match request.noise {
        Noise::None => ideal.clone(),
        Noise::Kinect => KinectNoise::default().apply(&ideal, &working, request.seed),
    };
    errln!(
        "rendered {} x {} in {:.2} ms: {} valid pixels",
        image.width(),
        image.height(),
        render_time.as_secs_f64() * 1000.0,
        image.valid_count()
    );
    if let Some(path) = &request.out {
        image.write_png(path).map_err(CliError::output)?;
    }
    if let Some(path) = &request.preview {
        image.write_preview(path).map_err(CliError::output)?;
    }
    if let Some(path) = &request.observed {
        let observed = DepthImage::read_png(path, &camera)
            .map_err(CliError::input)?
            .downsampled(request.downsample);
        let likelihood = Likelihood::new(request.likelihood.model(), observed, &renderer)
            .map_err(|error| CliError::Input(format!("{}: {error}", path.display())))?;
        outln!("log p(z | x) = {:.3}", likelihood.score_image(&ideal));
    }
    code(exit::SUCCESS)
}
