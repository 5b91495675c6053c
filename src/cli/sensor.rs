//! The sensor inputs `estimate` and `run` share: the depth (a file, or a frame of a ROS 2 bag)
//! in its unit, the camera's intrinsics and pose, and the table (bundled, fitted to the image,
//! or from a file), with one summary line each and a warning for every assumption made.

use super::error::CliError;
use super::output::errln;
use apf::geometry::GeometryDb;
use apf::sensor::bag::{Bag, BagFrame};
use apf::sensor::pose::CameraPose;
use apf::sensor::table::{Table, TableFit, FITTED_TABLE};
use apf::sensor::{Camera, DepthImage, DepthRange, DepthScale, RawDepth, UnitSource};
use std::path::{Path, PathBuf};

/// The camera's pose, the depth unit and the table.
#[derive(clap::Args, Clone, Default)]
pub struct SensorOptions {
    /// Depth units: mm, 0.1mm, tum (1/5000 m), m, or metres per unit (default: detected from
    /// the values of a file, with a warning; a bag's encoding: 16UC1 mm, 32FC1 m).
    #[arg(long, value_name = "UNIT")]
    depth_scale: Option<String>,
    /// The camera's optical frame in the table frame, as TF gives it: x,y,z,qx,qy,qz,qw (metres,
    /// unit quaternion), or a YAML holding a geometry_msgs/TransformStamped.
    #[arg(long, value_name = "POSE|FILE", allow_hyphen_values = true)]
    camera_pose: Option<String>,
    /// The table: auto (fitted to the image: RANSAC and least squares), bundled (the 120 × 80
    /// cm table at z = 0), or a table.toml an earlier estimate wrote. Default: bundled with the
    /// bundled camera, auto with any other.
    #[arg(long, value_name = "auto|bundled|FILE")]
    table: Option<String>,
}

impl SensorOptions {
    /// Whether none is given.
    pub fn is_empty(&self) -> bool {
        self.depth_scale.is_none() && self.camera_pose.is_none() && self.table.is_none()
    }
}

/// A ROS 2 bag as the source of depth frames and intrinsics.
#[derive(clap::Args, Clone, Default)]
pub struct BagOptions {
    /// A ROS 2 bag (MCAP) holding depth images and camera_info.
    #[arg(long, value_name = "FILE.mcap")]
    pub bag: Option<PathBuf>,
    /// The bag's sensor_msgs/msg/Image depth topic.
    #[arg(long, value_name = "TOPIC", default_value = "/camera/depth/image_raw")]
    depth_topic: String,
    /// The bag's sensor_msgs/msg/CameraInfo topic.
    #[arg(
        long,
        value_name = "TOPIC",
        default_value = "/camera/depth/camera_info"
    )]
    info_topic: String,
}

/// Which frame of a bag `estimate` takes.
#[derive(clap::Args, Clone, Default)]
pub struct FrameChoice {
    /// The bag's frame, from 0 (default: 0).
    #[arg(long, value_name = "N", conflicts_with = "time")]
    frame: Option<usize>,
    /// The bag's frame logged nearest this many seconds after its first.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    time: Option<f64>,
}

/// What the sensor inputs came to.
pub struct Sensed {
    /// The camera at full resolution, its pose in the table frame.
    pub camera: Camera,
    /// The depth in metres at full resolution.
    pub image: DepthImage,
    /// The table's geometry in the database.
    pub table: String,
    /// One line each on the depth, the camera and the table, for the summary.
    pub lines: Vec<String>,
    /// The fitted table, for `table.toml`.
    pub fitted: Option<Table>,
    /// The depth unit, for the frames after the first.
    pub scale: DepthScale,
}

/// Where the depth comes from.
pub enum DepthSource<'a> {
    /// A file (PNG, TIFF, NPY), seen by the camera of `--camera` (or the bundled one).
    File {
        /// The depth file.
        path: &'a Path,
        /// The camera file.
        camera: Option<&'a Path>,
    },
    /// A bag's frame, decoded.
    Bag {
        /// The bag.
        path: &'a Path,
        /// The frame.
        frame: BagFrame,
    },
}

fn fail(message: impl std::fmt::Display) -> CliError {
    CliError::input(message)
}

fn warn(message: impl std::fmt::Display) {
    errln!("warning: {message}");
}

/// Opens a bag's topics; a bad bag is an input error (exit 31).
pub fn open_bag(options: &BagOptions, path: &Path) -> Result<Bag, CliError> {
    Bag::open(path, &options.depth_topic, &options.info_topic).map_err(fail)
}

/// The frame of `bag` that `choice` names.
pub fn choose_frame(bag: &Bag, choice: &FrameChoice) -> Result<BagFrame, CliError> {
    let index = match choice.time {
        Some(seconds) => bag.frame_at(seconds).map_err(fail)?,
        None => choice.frame.unwrap_or(0),
    };
    bag.frame(index).map_err(fail)
}

/// Reads the depth, settles the camera's pose and the table; adds a fitted table to
/// `database`. `downsample` is the working resolution the table is fitted at. Any fault is an
/// input error (exit 31).
pub fn sense(
    source: DepthSource,
    options: &SensorOptions,
    downsample: u32,
    database: &mut GeometryDb,
) -> Result<Sensed, CliError> {
    let scale = match &options.depth_scale {
        Some(text) => Some(DepthScale::parse(text).map_err(fail)?),
        None => None,
    };
    let given_pose = match &options.camera_pose {
        Some(text) => {
            let pose = CameraPose::from_argument(text).map_err(fail)?;
            if let Some(caution) = pose.frame_warning() {
                warn(caution);
            }
            Some(pose.pose)
        }
        None => None,
    };
    let (mut camera, pose_known, raw, shown, bundled_camera, default_scale) = match source {
        DepthSource::File { path, camera } => {
            let loaded = super::input::load_camera(camera)?;
            let from_toml = camera.is_some_and(|c| {
                !c.extension().is_some_and(|e| {
                    e.eq_ignore_ascii_case("yaml") || e.eq_ignore_ascii_case("yml")
                })
            });
            let raw = RawDepth::read(path).map_err(fail)?;
            (
                loaded,
                camera.is_none() || from_toml,
                raw,
                path.display().to_string(),
                camera.is_none(),
                None,
            )
        }
        DepthSource::Bag { path, frame } => {
            let unit = if frame.encoding == "32FC1" {
                DepthScale::METRES
            } else {
                DepthScale::MILLIMETRES
            };
            (
                Camera {
                    intrinsics: frame.intrinsics,
                    pose: Camera::kinect_pr2().pose,
                },
                false,
                frame.depth,
                format!("{} frame {}", path.display(), frame.index),
                false,
                Some(unit),
            )
        }
    };
    let i = camera.intrinsics;
    if (raw.width, raw.height) != (i.width, i.height) {
        return Err(fail(format!(
            "depth image {shown} is {} x {} pixels, but the camera's images are {} x {} (its camera_info or --camera)",
            raw.width, raw.height, i.width, i.height
        )));
    }
    let converted = raw
        .to_metres(scale.or(default_scale), DepthRange::default(), &shown)
        .map_err(fail)?;
    let mut lines = vec![depth_line(&converted)];
    if let UnitSource::Detected(found) = &converted.source {
        warn(format!(
            "{shown}: depth units not given: assuming {}: {}; say otherwise with --depth-scale",
            found.scale, found.reason
        ));
    }
    let posed = pose_known || given_pose.is_some();
    if let Some(pose) = given_pose {
        camera.pose = pose;
    }
    let mode = options.table.clone().unwrap_or_else(|| {
        if bundled_camera && given_pose.is_none() {
            "bundled".into()
        } else {
            "auto".into()
        }
    });
    let (image, scale) = (converted.image, converted.scale);
    let table = match mode.as_str() {
        "bundled" => {
            if !posed {
                warn(
                    "no camera pose given: assuming the bundled PR2 head pose above the bundled table; give --camera-pose X,Y,Z,QX,QY,QZ,QW, or --table auto to find the table in the image",
                );
                lines.push("camera: pose DEFAULTED to the bundled PR2 head's".into());
            } else {
                lines.push(camera_line(&camera, "given"));
            }
            lines.push("table: bundled, 120 × 80 cm at z = 0".into());
            return Ok(Sensed {
                camera,
                image,
                table: "table-top".into(),
                lines,
                fitted: None,
                scale,
            });
        }
        "auto" => {
            let working = camera.downsampled(downsample);
            let fit = Table::fit(&image.downsampled(downsample), &working, posed)
                .map_err(|e| fail(format!("{shown}: {e}")))?;
            lines.push(fit_line(&fit));
            fit.table
        }
        file => Table::load(Path::new(file)).map_err(fail)?,
    };
    if table.posed && !posed {
        warn("the table file was fitted with a camera pose and none is given: assuming the bundled PR2 head pose");
    }
    let corrected = table.camera(&camera);
    lines.push(if table.posed {
        camera_line(&corrected, "given, corrected to the fitted plane")
    } else {
        camera_line(&corrected, "from the table plane (none given)")
    });
    database.insert(table.geometry(FITTED_TABLE));
    Ok(Sensed {
        camera: corrected,
        image,
        table: FITTED_TABLE.into(),
        lines,
        fitted: Some(table),
        scale,
    })
}

impl Sensed {
    /// Writes `table.toml` (the fitted table, for `--table FILE`) into `dir`, when fitted.
    pub fn write_table(&self, dir: &Path) -> Result<(), CliError> {
        let Some(table) = &self.fitted else {
            return Ok(());
        };
        let path = dir.join("table.toml");
        apf::atomic_write::write_atomic(&path, table.to_toml().as_bytes())
            .map_err(|e| CliError::Output(format!("cannot write {}: {e}", path.display())))
    }
}

fn depth_line(converted: &apf::sensor::Converted) -> String {
    format!(
        "depth: {} ({}); {} readings, {} outside {}–{} m dropped",
        converted.scale,
        match converted.source {
            UnitSource::Given => "given",
            UnitSource::Detected(_) => "detected",
        },
        converted.readings,
        converted.out_of_range,
        DepthRange::default().min,
        DepthRange::default().max
    )
}

fn camera_line(camera: &Camera, how: &str) -> String {
    let c = camera.centre();
    let view = camera.pose.rotation * nalgebra::Vector3::z();
    format!(
        "camera: pose {how}: at ({:.3}, {:.3}, {:.3}) m, looking {:.1}° below the table plane",
        c.x,
        c.y,
        c.z,
        (-view.z).clamp(-1.0, 1.0).asin().to_degrees()
    )
}

fn fit_line(fit: &TableFit) -> String {
    let table = &fit.table;
    let n = table.plane.normal;
    let [x0, y0, x1, y1] = table.extent;
    let [w, h] = table.size();
    format!(
        "table: fitted plane n = ({:.3}, {:.3}, {:.3}), offset {:.3} m{} ({} frame); {:.0} × {:.0} cm, x {:.3}..{:.3}, y {:.3}..{:.3} m; {:.0}% of {} valid pixels within 1.5 cm, rms {:.1} mm",
        n.x,
        n.y,
        n.z,
        table.plane.offset,
        table
            .tilt_degrees()
            .map_or(String::new(), |t| format!(", tilt {t:.2}°")),
        if table.posed { "the pose's" } else { "the optical" },
        w * 100.0,
        h * 100.0,
        x0,
        x1,
        y0,
        y1,
        fit.inliers as f64 * 100.0 / fit.points.max(1) as f64,
        fit.points,
        fit.rms * 1000.0
    )
}

/// [`sense`] on `--depth FILE` (with `--camera`) or on the chosen frame of `--bag`.
pub fn read_request(
    depth: Option<&Path>,
    camera: Option<&Path>,
    bag: &BagOptions,
    frame: &FrameChoice,
    options: &SensorOptions,
    downsample: u32,
    database: &mut GeometryDb,
) -> Result<Sensed, CliError> {
    let source = match (depth, &bag.bag) {
        (Some(path), _) => DepthSource::File { path, camera },
        (None, Some(path)) => {
            if camera.is_some() {
                warn("--camera is ignored with --bag: the intrinsics come from the bag's camera_info");
            }
            let opened = open_bag(bag, path)?;
            DepthSource::Bag {
                path,
                frame: choose_frame(&opened, frame)?,
            }
        }
        (None, None) => return Err(fail("give --depth FILE or --bag FILE.mcap")),
    };
    sense(source, options, downsample, database)
}
