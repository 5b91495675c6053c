//! The measurement model log p(z | x): how well a rendered hypothesis explains the observed
//! depth image.
//!
//! Two models, selectable: the paper's sliding-window sum of squared differences, and a robust
//! per-pixel model — a Gaussian with the Kinect's depth-dependent σ mixed with a uniform outlier
//! term, as 3DP3 and DBOT use. Pixels without an observed reading are ignored. Everything is in
//! log space, so nothing underflows. The score of a hypothesis is computed only inside its
//! region of interest: outside it every hypothesis renders the same background, whose per-pixel
//! terms are computed once, so the total is exact at a fraction of the cost.

use super::term_table::TermTable;
use crate::render::{PixelRect, Placed, Renderer, Workspace};
use crate::sensor::{DepthImage, KinectNoise};
use rayon::prelude::*;

/// Which comparison scores a rendering.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LikelihoodModel {
    /// The paper's comparison: each rendered pixel is matched with the nearest observed depth
    /// within a window of `radius` pixels around it (so a one-pixel misalignment costs
    /// nothing), and the squared difference, capped at `cap` metres², is scored as a Gaussian
    /// of standard deviation `sigma`: log p = −Σ min(d², cap²) / 2σ².
    SlidingWindowSsd {
        /// Window half-size in pixels (0: plain per-pixel SSD).
        radius: u32,
        /// Standard deviation, metres.
        sigma: f64,
        /// Largest difference counted, metres.
        cap: f64,
    },
    /// Per pixel with a reading: (1 − missing) · (1 − outlier) · N(observed; rendered,
    /// σ(rendered)² + model_sigma²) + outlier / range, with σ(z) the Kinect v1's axial noise;
    /// a pixel without a reading where a surface is rendered scores log `missing` (a Kinect
    /// drops some readings; many dropped where an object stands are unlikely), and 0 where
    /// nothing is rendered either. So an object placed where the camera sees nothing — past the
    /// table's edge, out of range — pays for every pixel it covers.
    Robust {
        /// Probability that a rendered surface gives no reading.
        missing: f64,
        /// Probability that a reading is unrelated to the rendered surface.
        outlier: f64,
        /// The range of an unrelated reading (metres): the uniform density is 1 / range.
        range: f64,
        /// Extra spread for what the model gets wrong (pose discretisation, mesh detail), metres.
        model_sigma: f64,
    },
}

impl LikelihoodModel {
    /// The model's own spread for what rendering gets wrong, metres (the fit's 3σ uses it).
    pub fn model_sigma(&self) -> f64 {
        match *self {
            LikelihoodModel::Robust { model_sigma, .. } => model_sigma,
            LikelihoodModel::SlidingWindowSsd { sigma, .. } => sigma,
        }
    }

    /// The robust model with 10% outliers over the Kinect's 4.5 m range, 3 mm model error and
    /// 5% dropped readings.
    pub fn robust() -> LikelihoodModel {
        LikelihoodModel::Robust {
            missing: 0.05,
            outlier: 0.1,
            range: 4.5,
            model_sigma: 0.003,
        }
    }

    /// The paper's sliding-window SSD: a 1-pixel window, σ = 1 cm, differences capped at 5 cm.
    pub fn sliding_window_ssd() -> LikelihoodModel {
        LikelihoodModel::SlidingWindowSsd {
            radius: 1,
            sigma: 0.01,
            cap: 0.05,
        }
    }
}

/// The measurement models by name, each with its default parameters: what a user picks.
///
/// ```
/// use apf::filter::{LikelihoodKind, LikelihoodModel};
/// assert_eq!(LikelihoodKind::Ssd.model(), LikelihoodModel::sliding_window_ssd());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum LikelihoodKind {
    /// Gaussian with the Kinect's σ(z), mixed with uniform outliers.
    Robust,
    /// The paper's sliding-window sum of squared differences.
    Ssd,
}

impl LikelihoodKind {
    /// The model with its default parameters.
    pub fn model(self) -> LikelihoodModel {
        match self {
            LikelihoodKind::Robust => LikelihoodModel::robust(),
            LikelihoodKind::Ssd => LikelihoodModel::sliding_window_ssd(),
        }
    }
}

/// Why a likelihood could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum LikelihoodError {
    /// The observation's size differs from the renderer's camera.
    #[error("the observation is {width} x {height} pixels, but the camera renders {camera_width} x {camera_height}")]
    Size {
        /// Observation width.
        width: u32,
        /// Observation height.
        height: u32,
        /// Camera width.
        camera_width: u32,
        /// Camera height.
        camera_height: u32,
    },
    /// The observation has no valid pixel.
    #[error("the observation has no valid pixel")]
    Empty,
}

/// The measurement model bound to one observation.
#[derive(Clone, Debug)]
pub struct Likelihood {
    model: LikelihoodModel,
    observation: DepthImage,
    background: Vec<f32>,
    background_terms: Vec<f32>,
    background_total: f64,
    far: f32,
    log_missing: f32,
    log_outlier: f32,
    kinect: KinectNoise,
    /// The robust model's terms by lookup (with outliers; without, they are computed).
    table: Option<TermTable>,
}

impl Likelihood {
    /// The model for `observation`, with the background's per-pixel terms precomputed.
    pub fn new(
        model: LikelihoodModel,
        observation: DepthImage,
        renderer: &Renderer,
    ) -> Result<Likelihood, LikelihoodError> {
        let camera = renderer.camera().intrinsics;
        if (observation.width(), observation.height()) != (camera.width, camera.height) {
            return Err(LikelihoodError::Size {
                width: observation.width(),
                height: observation.height(),
                camera_width: camera.width,
                camera_height: camera.height,
            });
        }
        if observation.valid_count() == 0 {
            return Err(LikelihoodError::Empty);
        }
        let mut likelihood = Likelihood {
            model,
            observation,
            background: renderer.background().data().to_vec(),
            background_terms: Vec::new(),
            background_total: 0.0,
            far: far_exponent(model),
            log_missing: 0.0,
            log_outlier: 0.0,
            kinect: KinectNoise::default(),
            table: None,
        };
        if let LikelihoodModel::Robust {
            missing,
            outlier,
            range,
            model_sigma,
        } = model
        {
            likelihood.log_missing = (missing as f32).ln();
            likelihood.log_outlier = ((outlier / range) as f32).ln();
            if outlier > 0.0 {
                likelihood.table = Some(TermTable::new(
                    missing,
                    outlier,
                    range,
                    model_sigma,
                    likelihood.kinect,
                ));
            }
        }
        let width = likelihood.observation.width() as usize;
        likelihood.background_terms = likelihood
            .background
            .iter()
            .enumerate()
            .map(|(index, rendered)| likelihood.term(index % width, index / width, *rendered))
            .collect();
        likelihood.background_total = likelihood.background_terms.iter().map(|t| *t as f64).sum();
        Ok(likelihood)
    }

    /// The observation.
    pub fn observation(&self) -> &DepthImage {
        &self.observation
    }

    /// log p(z | x) of the empty table: the score of a hypothesis with no object in view.
    pub fn background_total(&self) -> f64 {
        self.background_total
    }

    /// The model.
    pub fn model(&self) -> LikelihoodModel {
        self.model
    }

    /// log p(z | x) of the hypothesis last rendered into `workspace`: the background's total
    /// plus, inside the region of interest, how each pixel's term departs from the background's
    /// (nothing where the rendering is the background's).
    pub fn score(&self, workspace: &Workspace) -> f64 {
        let depth = workspace.depth().data();
        self.background_total
            + self.change(workspace.roi(), depth, &self.background, |_, _, index| {
                self.background_terms[index]
            })
    }

    /// log p(z | x) of the hypothesis last rendered into `layer` over `base`
    /// ([`Renderer::render_over`]), given `base`'s own score: how each pixel of the layer's
    /// region departs from `base`'s term there. Equal to [`Likelihood::score`] of the whole
    /// rendering up to the order of summation.
    pub fn score_over(&self, base: &Workspace, base_score: f64, layer: &Workspace) -> f64 {
        let (depth, under) = (layer.depth().data(), base.depth().data());
        base_score
            + self.change(layer.roi(), depth, under, |u, v, index| {
                self.term(u, v, under[index])
            })
    }

    /// The sum over `roi` of each pixel's term for `depth` less its term for `under` (given
    /// by `under_term`), skipping the pixels where the two depths agree.
    fn change(
        &self,
        roi: PixelRect,
        depth: &[f32],
        under: &[f32],
        under_term: impl Fn(usize, usize, usize) -> f32,
    ) -> f64 {
        let width = self.observation.width() as usize;
        let mut change = 0.0f64;
        for v in roi.v0 as usize..roi.v1 as usize {
            let mut row = 0.0f32;
            for u in roi.u0 as usize..roi.u1 as usize {
                let index = v * width + u;
                if depth[index] != under[index] {
                    row += self.term(u, v, depth[index]) - under_term(u, v, index);
                }
            }
            change += row as f64;
        }
        change
    }

    /// How many pixels carry one independent pixel's evidence, measured on the residual of
    /// the hypothesis last rendered into `workspace`: the integrated autocorrelation of the
    /// standardized residual (observed − rendered)/σ inside the region of interest, along rows
    /// and columns, (1 + 2 Σₖ ρᵤ(k)) · (1 + 2 Σₖ ρᵥ(k)) over lags 1–3 while positive. Dividing
    /// log-likelihoods by it normalises them to effective independent pixels. At least 1; at
    /// most 64; 1 when the region holds too few residuals to say.
    pub fn correlation_factor(&self, workspace: &Workspace) -> f64 {
        let roi = workspace.roi();
        let (width, observed) = (self.observation.width() as usize, self.observation.data());
        let rendered = workspace.depth().data();
        let model_sigma = self.model.model_sigma();
        let residual = |u: usize, v: usize| -> Option<f64> {
            let index = v * width + u;
            let (z, r) = (observed[index] as f64, rendered[index] as f64);
            if z <= 0.0 || r <= 0.0 {
                return None;
            }
            let sigma = (self.kinect.sigma(r).powi(2) + model_sigma * model_sigma).sqrt();
            let e = (z - r) / sigma;
            (e.abs() < 6.0).then_some(e)
        };
        let (u0, u1, v0, v1) = (
            roi.u0 as usize,
            roi.u1 as usize,
            roi.v0 as usize,
            roi.v1 as usize,
        );
        let mut energy = 0.0;
        let mut count = 0usize;
        let mut lags = [[0.0f64; 3]; 2];
        for v in v0..v1 {
            for u in u0..u1 {
                let Some(e) = residual(u, v) else { continue };
                energy += e * e;
                count += 1;
                for k in 1..=3 {
                    if u + k < u1 {
                        if let Some(f) = residual(u + k, v) {
                            lags[0][k - 1] += e * f;
                        }
                    }
                    if v + k < v1 {
                        if let Some(f) = residual(u, v + k) {
                            lags[1][k - 1] += e * f;
                        }
                    }
                }
            }
        }
        if count < 30 || energy <= 0.0 {
            return 1.0;
        }
        let axis = |lag: &[f64; 3]| {
            let mut sum = 0.0;
            for value in lag {
                let rho = value / energy;
                if rho <= 0.0 {
                    break;
                }
                sum += rho;
            }
            1.0 + 2.0 * sum
        };
        (axis(&lags[0]) * axis(&lags[1])).clamp(1.0, 64.0)
    }

    /// log p(z | x) of a whole rendered image, every pixel visited: what [`Likelihood::score`]
    /// computes faster.
    pub fn score_image(&self, rendered: &DepthImage) -> f64 {
        let width = rendered.width() as usize;
        rendered
            .data()
            .iter()
            .enumerate()
            .map(|(index, depth)| self.term(index % width, index / width, *depth) as f64)
            .sum()
    }

    /// Renders and scores many hypotheses in parallel (rayon; one workspace per worker).
    pub fn score_many(&self, renderer: &Renderer, hypotheses: &[Vec<Placed>]) -> Vec<f64> {
        hypotheses
            .par_iter()
            .map_init(
                || renderer.workspace(),
                |workspace, objects| {
                    renderer.render(objects, workspace);
                    self.score(workspace)
                },
            )
            .collect()
    }

    /// One pixel's log-likelihood term for a rendered depth (0 = nothing rendered there).
    #[inline]
    fn term(&self, u: usize, v: usize, rendered: f32) -> f32 {
        let width = self.observation.width() as usize;
        let observed = self.observation.data();
        match self.model {
            LikelihoodModel::Robust {
                missing,
                outlier,
                range,
                model_sigma,
            } => {
                let z = observed[v * width + u];
                if z <= 0.0 {
                    // `missing` 0 ignores pixels without a reading (the model before it).
                    return if rendered > 0.0 && missing > 0.0 {
                        self.log_missing
                    } else {
                        0.0
                    };
                }
                let uniform = (outlier / range) as f32;
                if rendered <= 0.0 {
                    return self.log_outlier;
                }
                if let Some(table) = &self.table {
                    return table.term(z, rendered, self.far, self.log_outlier);
                }
                let sigma_sensor = self.kinect.sigma(rendered as f64);
                let variance = (sigma_sensor * sigma_sensor + model_sigma * model_sigma) as f32;
                let d = z - rendered;
                let exponent = (d * d) / (2.0 * variance);
                if exponent > self.far {
                    return self.log_outlier;
                }
                let gaussian = (-exponent).exp() / (2.0 * std::f32::consts::PI * variance).sqrt();
                ((1.0 - missing as f32) * (1.0 - outlier as f32) * gaussian + uniform).ln()
            }
            LikelihoodModel::SlidingWindowSsd { radius, sigma, cap } => {
                let height = self.observation.height() as usize;
                let radius = radius as usize;
                let cap = (cap * cap) as f32;
                let mut best = f32::INFINITY;
                for y in v.saturating_sub(radius)..(v + radius + 1).min(height) {
                    for x in u.saturating_sub(radius)..(u + radius + 1).min(width) {
                        let z = observed[y * width + x];
                        if z > 0.0 {
                            let d = if rendered > 0.0 {
                                z - rendered
                            } else {
                                f32::INFINITY
                            };
                            best = best.min(d * d);
                        }
                    }
                }
                if best == f32::INFINITY && observed[v * width + u] <= 0.0 {
                    // No reading anywhere near: nothing to compare.
                    return 0.0;
                }
                -best.min(cap) / (2.0 * (sigma * sigma) as f32)
            }
        }
    }
}

/// The exponent d² / 2σ² past which the robust model's Gaussian adds under 1e−7 of the outlier
/// term (whatever the sensor's σ, the model's own σ bounds the Gaussian's peak), so the pixel's
/// term is the outlier term's alone to within an f32's resolution: no exp or ln is needed there.
/// Infinite (never) without outliers or model error, and for the SSD model.
fn far_exponent(model: LikelihoodModel) -> f32 {
    match model {
        LikelihoodModel::Robust {
            missing,
            outlier,
            range,
            model_sigma,
        } if outlier > 0.0 && model_sigma > 0.0 => {
            let peak = (1.0 - missing) * (1.0 - outlier)
                / (2.0 * std::f64::consts::PI * model_sigma * model_sigma).sqrt();
            (peak / (outlier / range) / 1e-7).ln().max(0.0) as f32
        }
        _ => f32::INFINITY,
    }
}
