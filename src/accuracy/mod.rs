//! The accuracy-versus-time study behind `brume accuracy`: render (or read) a reference,
//! render every value of every sweep with independent seeds, and measure the error against
//! the reference ([`metrics()`](metrics::metrics)), the render time, and the efficiency 1/(relMSE · t), the
//! figure of merit of Monte Carlo estimators (Veach 1997, §2.5). Writes `results.csv`,
//! `report.md` with each setting's image beside the reference, and `accuracy.png`.
//!
//! ```no_run
//! use brume::accuracy::{Reference, StudyBase, Sweep, run_study, write_study};
//! # fn main() -> Result<(), brume::Error> {
//! let base = StudyBase {
//!     scene: brume::scene::LoadedScene::default(),
//!     settings: brume::app::RenderSettings { width: 32, height: 32, ..Default::default() },
//!     camera: None,
//!     fit_media: Vec::new(),
//! };
//! let sweeps: Vec<Sweep> = vec!["spp=1,4,16".parse().unwrap()];
//! let study = run_study(&base, &Reference::Render { spp: 1024 }, &sweeps, 3, |_| {})?;
//! write_study(&study, "study".as_ref(), "empty scene", brume::film::ToneMap::Aces)?;
//! # Ok(()) }
//! ```
//!
//! Standard errors come from the spread over the independent seeds ("repeats"); each
//! repeat's seed differs from the reference's, so its noise is independent of the
//! reference's and adds to the measured relMSE: keep the reference's own relMSE (the square
//! of its estimated error, printed in the report) well below the errors studied.

pub mod metrics;
pub mod plot;
pub mod report;
pub mod study;
pub mod sweep;

pub use metrics::{Metrics, log_log_slope, luminance_image, mean_and_se, metrics};
pub use plot::plot_error_vs_time;
pub use report::{CSV_HEADER, csv, markdown, write_study};
pub use study::{Reference, ReferenceImage, SettingResult, Study, StudyBase, run_study};
pub use sweep::{Sweep, SweepKey};
