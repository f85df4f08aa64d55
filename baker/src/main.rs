//! `baker`: the command line of the translucent project.

use baker::parallel::default_threads;
use baker::progress::Progress;
use baker::sim;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Bakes, checks and measures the tables and models of the `translucent` kernel.
///
/// Lengths are in mean free paths; η = n_inside / n_outside; the medium is z < 0 with the
/// normal +z pointing out; the beam's horizontal component travels along +x.
#[derive(Parser)]
#[command(name = "baker", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print each optical primitive of the kernel for a few inputs, and its worst error against
    /// the f64 reference over a dense sweep of its domain.
    Primitives,
    /// Monte Carlo reference: the BSSRDF of a half-space with every scattering order kept apart,
    /// and the reflectance of each order by two estimators (analog and next-event).
    Simulate(SimulateArgs),
    /// Speed of the simulator: photon paths and detector connections per second, the speed-up
    /// from 1 to 2 threads, and the bias of the connection-skipping threshold.
    BenchSim(BenchArgs),
    /// Bake the second-collision density tables by quadrature (defaults: the committed
    /// tables/density.tbl, regenerated bit for bit).
    BakeDensity(BakeDensityArgs),
    /// Measure the density tables: size against interpolation error for several grids, error
    /// between g slices, quadrature convergence, and agreement with a Monte Carlo histogram.
    DensityReport(DensityReportArgs),
    /// The correlation study between double and multiple scattering: the paper's Figures 2 and
    /// 3 (PNG and CSV) and a summary of its claims beside our measurements (~35 min).
    Study(StudyArgs),
    /// Fit the extrapolation coefficients (a, b, p) over a (g, α, η) grid, each node on its own
    /// simulation, and bake tables/coefficients.tbl; then measure the interpolation error at
    /// held-out cell midpoints (~40 min with the defaults).
    BakeCoefficients(BakeCoefficientsArgs),
    /// Bake the exit profiles of orders ≥ 3 (tables/profiles.tbl): per (g, η, θi) one set of
    /// walks without absorption, reweighted for every albedo node (~65 min with the defaults
    /// on 2 cores).
    BakeProfiles(BakeProfilesArgs),
    /// The kernel's exit energy per annulus (and per azimuthal sector): the BSSRDF (default
    /// tables, σt = 1) integrated over each bin and the outgoing hemisphere, in the binning of
    /// `simulate`'s profile.csv; prints the totals and the integration's own error.
    Profile(ProfileArgs),
    /// The kernel's value at one point (`double,multiple`, 1/(mfp²·sr) per unit incident
    /// power, σt = 1, the conventions of `simulate`); `--exact` prints the exact double
    /// scattering of `baker::exact` in the double column instead.
    Eval(EvalArgs),
    /// The kernel's double scattering against the exact reference (baker::exact) at seeded
    /// random off-singular geometries: median and worst error per class of g and η, per kernel
    /// option, and the evaluation time of each; summary.md, cases.csv and ratio-vs-g.svg.
    DoubleAccuracy(DoubleAccuracyArgs),
    /// Energy closure of the multiple-scattering models: the kernel (profile and paper modes)
    /// and both dipoles integrated over the surface and the hemisphere, against the simulator's
    /// analog R2 and R>=3, for the materials of the energy issue (or one given material); the
    /// profile model's worst radial bin and sector share against the issue's 5 % goals; the
    /// exit directions.
    Energy(EnergyArgs),
    /// Materials baked into per-material lookup tables (`translucent::baked`): bake time, the
    /// lookup against the evaluation it was baked from and (double scattering baked alone)
    /// against the exact double scattering at seeded geometries, and the energy of orders >= 2
    /// against the simulator's.
    BakedAccuracy(BakedAccuracyArgs),
    /// Bake one material into a baked-table file (`translucent::baked::write_file`: the
    /// fitted lookup table of its orders >= 2 and what it was baked from), to load with
    /// `Baked::from_file`, `OwnedBaked::from_file` or `tl_baked_from_file`; seconds on 2
    /// threads.
    BakeMaterial(BakeMaterialArgs),
    /// Double scattering's energy (R2) of the kernel against the exact reference (baker::exact)
    /// integrated over the surface and the hemisphere on the same nodes: noise-free, for the
    /// energy issue's seven materials (or given ones), at 8 and 16 samples and with the table
    /// model (one to four minutes per material on 2 threads; η > 1 costs the most)
    DoubleEnergy(DoubleEnergyArgs),
    /// Validate baked tables and scene blobs with the kernel's own loaders (header, sizes,
    /// checksum, payload, shape of their kind); exit 2 if any is invalid.
    Check(CheckArgs),
    /// The BSSRDF models against the simulator, per component, with their evaluation time; the
    /// README's main job (`--quick`: a few minutes).
    Report(ReportArgs),
    /// Bake a scene blob: one density table per distinct g and each material's own fitted
    /// extrapolation coefficients (scene file format: `baker/src/scene.rs`, docs/scenes.md).
    BakeScene(BakeSceneArgs),
    /// Error of a scene blob against the general (default) tables on fresh Monte Carlo
    /// references, and its size against the default set.
    SceneReport(SceneReportArgs),
    /// Evaluation time of the kernel (each sample count, double only, paper mode, from a scene
    /// blob) beside f32 and f64 classical and better dipoles, per call and batched, interleaved
    /// in rounds of one run; prints ratios to the f32 classical dipole and the speed goal
    /// (also part of `report`)
    BenchKernel(BenchKernelArgs),
    /// The effective albedo (diffuse reflectance at normal incidence per order:
    /// `translucent::albedo`) of materials, against the simulator's analog escapes, and the
    /// inversion of surface albedos into single-scattering albedos
    /// (`Material::from_surface_albedo`), with their cost.
    Albedo(AlbedoArgs),
    /// The beam experiment of the paper's Figure 7 rendered: a camera looking at the surface
    /// around a thin beam's entry point; the kernel (default and paper's method) and both
    /// dipoles beside the simulator's image, per component, with errors and render times
    /// (beam.png, summary.md).
    RenderBeam(RenderBeamArgs),
    /// Objects (a sphere and a slab with a groove) in the paper's Figure 1, 8 and 9 materials
    /// under a directional light and a dim environment: the kernel as a renderer uses it (probe
    /// sampling), both dipoles with the same machinery, and a volumetric path-traced reference;
    /// one PNG per shape and summary.md (errors against the reference, render times)
    Render(RenderArgs),
}

#[derive(Args)]
struct RenderArgs {
    /// Only the scenes whose names contain one of these (e.g. sphere, slab-fig1); all by default.
    #[arg(long, value_delimiter = ',')]
    scene: Vec<String>,
    /// Pixels per side.
    #[arg(long)]
    pixels: Option<usize>,
    /// Camera rays per pixel for the kernel and the dipoles.
    #[arg(long)]
    model_spp: Option<usize>,
    /// Camera rays per pixel and channel for the reference.
    #[arg(long)]
    reference_spp: Option<usize>,
    /// Seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Small and fast (40 pixels, 16 model and 24 reference rays per pixel).
    #[arg(long)]
    quick: bool,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "results/render")]
    out: PathBuf,
}

#[derive(Args)]
struct RenderBeamArgs {
    /// Material and scale preset: fig7 (the paper's Figure 7), fig1, fig8.
    #[arg(long, default_value = "fig7")]
    preset: String,
    /// σt per channel, 1/scene-unit (r,g,b), instead of the preset's.
    #[arg(long, value_delimiter = ',')]
    sigma_t: Option<Vec<f64>>,
    /// Single-scattering albedo per channel (r,g,b).
    #[arg(long, value_delimiter = ',')]
    albedo: Option<Vec<f64>>,
    /// Henyey–Greenstein g.
    #[arg(long, allow_hyphen_values = true)]
    g: Option<f64>,
    /// Relative index of refraction.
    #[arg(long)]
    eta: Option<f64>,
    /// Beam angle from the normal, degrees.
    #[arg(long)]
    theta_i: Option<f64>,
    /// Camera angle from the normal in the plane of incidence, degrees (positive downstream).
    #[arg(long, allow_hyphen_values = true)]
    camera: Option<f64>,
    /// Half the side of the square of surface seen, scene units.
    #[arg(long)]
    half_width: Option<f64>,
    /// Pixels per side.
    #[arg(long)]
    pixels: Option<usize>,
    /// Stratified model points per pixel side.
    #[arg(long)]
    supersample: Option<usize>,
    /// Reference photons per channel.
    #[arg(long)]
    photons: Option<u64>,
    /// Seed of the reference.
    #[arg(long)]
    seed: Option<u64>,
    /// Small and fast (48 pixels, 400 000 photons per channel).
    #[arg(long)]
    quick: bool,
    /// Leave out the baked table's rows (a bake takes seconds on the compact grid, a minute
    /// or two on the fine one).
    #[arg(long)]
    no_baked: bool,
    /// The grids to bake the material on, a row each (compact, fine).
    #[arg(long, value_delimiter = ',', default_value = "compact", value_parser = parse_grid)]
    grid: Vec<translucent::baked::Grid>,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "results/render-beam")]
    out: PathBuf,
}

#[derive(Args)]
struct BenchKernelArgs {
    /// Sample counts of the kernel's double scattering to time
    #[arg(long, value_delimiter = ',', default_value = "1,2,4,8,16")]
    samples: Vec<u32>,
    /// Rounds (each times every model once; medians over them)
    #[arg(long, default_value_t = 11)]
    rounds: usize,
    /// Also time the kernel (8 samples) with this profile table (another bake, e.g. an older
    /// one from git), side by side with the default
    #[arg(long)]
    profiles: Option<PathBuf>,
    /// The grids to bake the material on and time (compact, fine; the first also from a
    /// file's bytes); fine adds about a minute of baking
    #[arg(long, value_delimiter = ',', default_value = "compact", value_parser = parse_grid)]
    grid: Vec<translucent::baked::Grid>,
    /// No progress lines on stderr
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct BakeSceneArgs {
    /// Scene file: one material per line (docs/scenes.md).
    #[arg(long, required_unless_present = "material")]
    scene: Option<PathBuf>,
    /// A material line in the scene file's syntax (repeatable), instead of or after --scene.
    #[arg(long, allow_hyphen_values = true)]
    material: Vec<String>,
    /// Scene unit for --material lines without a scene file: m, cm, mm or um.
    #[arg(long, default_value = "m")]
    units: String,
    /// Output blob.
    #[arg(long)]
    out: PathBuf,
    /// Photons per incidence angle per fit.
    #[arg(long, default_value_t = 40_000)]
    photons: u64,
    /// Worker threads (the bytes are the same for any count).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct SceneReportArgs {
    /// The blob to measure.
    #[arg(long)]
    blob: PathBuf,
    /// Reference photons per incidence angle per channel.
    #[arg(long, default_value_t = 100_000)]
    photons: u64,
    /// Incidence angles, degrees.
    #[arg(long, value_delimiter = ',', default_value = "0,45,70")]
    theta_i: Vec<f64>,
    /// Markdown output (also printed).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct ReportArgs {
    /// Fewer cases, angles and photons.
    #[arg(long)]
    quick: bool,
    /// Reference photons per angle (default 100 000; 20 000 with --quick).
    #[arg(long)]
    photons: Option<u64>,
    /// Only the cases of this class: paper, isotropic/backward or forward.
    #[arg(long)]
    class: Option<String>,
    /// Incidence angles, degrees, comma-separated (default 0,45,70,88; 0,60 with --quick).
    #[arg(long, value_delimiter = ',')]
    theta_i: Option<Vec<f64>>,
    /// Output folder: report.md, errors.csv, error-vs-time-*.svg, radial-*.svg.
    #[arg(long)]
    out: PathBuf,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct CheckArgs {
    /// Table, scene-blob and baked-table files, or folders (every *.tbl, *.blob and *.baked
    /// inside, recursively); default: tables/.
    paths: Vec<PathBuf>,
}

#[derive(Args)]
struct BakeCoefficientsArgs {
    /// g axis as count:mapping:lo:hi[:param].
    #[arg(long, allow_negative_numbers = true)]
    g: Option<String>,
    /// s = sqrt(1 - albedo) axis, same syntax (within [0, 1]).
    #[arg(long)]
    s: Option<String>,
    /// η axis, same syntax.
    #[arg(long)]
    eta: Option<String>,
    /// Photons per incidence angle per node.
    #[arg(long)]
    photons: Option<u64>,
    /// Incidence angles pooled per node, degrees.
    #[arg(long, value_delimiter = ',')]
    theta_i: Option<Vec<f64>>,
    /// Base seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Output table.
    #[arg(long, default_value = "tables/coefficients.tbl")]
    out: PathBuf,
    /// Held-out cell midpoints to measure (0: none).
    #[arg(long, default_value_t = 12)]
    held_out: usize,
    /// Also write the report (markdown) here.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Worker threads (the bytes are the same for any count).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct BakeProfilesArgs {
    /// g axis as count:mapping:lo:hi[:param].
    #[arg(long, allow_negative_numbers = true)]
    g: Option<String>,
    /// s = sqrt(1 - albedo) axis, same syntax (within [0, 1)).
    #[arg(long)]
    s: Option<String>,
    /// η axis, same syntax.
    #[arg(long)]
    eta: Option<String>,
    /// Incidence-angle axis, degrees, same syntax.
    #[arg(long)]
    theta_i: Option<String>,
    /// Radius axis, mean free paths (a sinh map from 0).
    #[arg(long)]
    r: Option<String>,
    /// Photons per (g, η, θi).
    #[arg(long)]
    photons: Option<u64>,
    /// Collisions followed at most.
    #[arg(long)]
    max_order: Option<u32>,
    /// Seed of all streams.
    #[arg(long)]
    seed: Option<u64>,
    /// Output table.
    #[arg(long, default_value = "tables/profiles.tbl")]
    out: PathBuf,
    /// Worker threads (the bytes are the same for any count).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct PointMaterial {
    /// Single-scattering albedo σs/σt, in [0, 1].
    #[arg(long)]
    albedo: f32,
    /// Henyey–Greenstein mean cosine, in (-1, 1).
    #[arg(long, allow_negative_numbers = true)]
    g: f32,
    /// n_inside / n_outside, positive.
    #[arg(long)]
    eta: f32,
    /// Incidence angle, degrees from the normal, in [0, 90); the beam's horizontal component
    /// runs along +x.
    #[arg(long)]
    theta_i: f64,
}

impl PointMaterial {
    /// The checks both `profile` and `eval` need.
    fn validate(&self) -> Result<(), String> {
        let valid =
            (0.0..=1.0).contains(&self.albedo) && self.g > -1.0 && self.g < 1.0 && self.eta > 0.0;
        if !valid {
            return Err("--albedo must be in [0, 1], --g in (-1, 1), --eta positive".into());
        }
        if !(0.0..90.0).contains(&self.theta_i) {
            return Err("--theta-i must be in [0, 90)".into());
        }
        Ok(())
    }

    /// The kernel prepared on the default tables, σt = 1.
    fn prepared(&self) -> translucent::Prepared<'static> {
        baker::compare::grey_unit(self.albedo.into(), self.g.into(), self.eta.into())
    }
}

/// `--double`, shared by `profile`, `eval` and `energy`.
#[derive(Args)]
struct DoubleArg {
    /// Double-scattering model of the kernel: quadrature (the default: no table, the
    /// two-collision integral by nested Gauss–Legendre quadrature) or table (the paper's: the
    /// density table and one lobe per point); the paper mode always uses the table.
    #[arg(long = "double", value_name = "MODEL", value_enum, default_value_t = DoubleChoice::Quadrature)]
    choice: DoubleChoice,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum DoubleChoice {
    Table,
    Quadrature,
}

impl DoubleArg {
    fn model(&self) -> translucent::DoubleModel {
        match self.choice {
            DoubleChoice::Table => translucent::DoubleModel::Table,
            DoubleChoice::Quadrature => translucent::DoubleModel::Quadrature,
        }
    }
}

#[derive(Args)]
struct ProfileArgs {
    #[command(flatten)]
    material: PointMaterial,
    /// Output CSV: r_lo,r_hi,double,multiple (48 bins, edges 10^(k/8 - 3) mfp, bin 0 from 0).
    #[arg(long)]
    out: PathBuf,
    /// Also write the azimuthal split: radius bands 0, 0.3, 1, 3, 10, inf × six 30° sectors.
    #[arg(long)]
    azimuth: Option<PathBuf>,
    /// Also write the exit-direction split (as `simulate`'s direction.csv): radius bands ×
    /// θo 0–30, 30–60, 60–90° × ψ (exit azimuth from the direction away from the entry point)
    /// in four 45° sectors, both mirror halves.
    #[arg(long)]
    direction: Option<PathBuf>,
    /// Model: profile (the default model) or paper (the paper's extrapolation and no
    /// internally reflected flights).
    #[arg(long, default_value = "profile")]
    model: String,
    /// Samples along the refracted ray.
    #[arg(long, default_value_t = 8)]
    samples: u32,
    #[command(flatten)]
    double: DoubleArg,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct EvalArgs {
    #[command(flatten)]
    material: PointMaterial,
    /// Distance of the exit point from the entry point, mean free paths.
    #[arg(long)]
    r: f64,
    /// Azimuth of the exit point, degrees from +x (0 = downstream).
    #[arg(long, allow_negative_numbers = true)]
    theta_s: f64,
    /// Outgoing angle, degrees from the normal, in [0, 90).
    #[arg(long)]
    theta_o: f64,
    /// Outgoing azimuth, degrees from +x (0 = leaving forward).
    #[arg(long, allow_negative_numbers = true)]
    phi_o: f64,
    /// Samples along the refracted ray.
    #[arg(long, default_value_t = 8)]
    samples: u32,
    /// Model: profile (the default model) or paper (the paper's extrapolation and no
    /// internally reflected flights).
    #[arg(long, default_value = "profile")]
    model: String,
    #[command(flatten)]
    double: DoubleArg,
    /// Print the exact double scattering (baker::exact, internal reflection included) in the
    /// double column; the multiple column stays the kernel's.
    #[arg(long)]
    exact: bool,
}

#[derive(Args)]
struct DoubleEnergyArgs {
    /// Materials as albedo,g,eta,theta_i (repeatable); default: the energy issue's seven.
    #[arg(long, allow_hyphen_values = true)]
    material: Vec<String>,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct DoubleAccuracyArgs {
    /// Number of random geometries.
    #[arg(long, default_value_t = 200)]
    cases: usize,
    /// Seed of the geometries.
    #[arg(long, default_value_t = 2026)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "results/double-accuracy")]
    out: PathBuf,
    /// Also measure the table-free K-arc model (baker::lobes) for these K (e.g. 1,2,4; a few
    /// seconds per K).
    #[arg(long, value_delimiter = ',')]
    lobes: Vec<usize>,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct AlbedoArgs {
    /// Materials as albedo,g,eta (repeatable); default: six across the validated range.
    #[arg(long)]
    material: Vec<String>,
    /// Reference photons per material (0: no simulation).
    #[arg(long, default_value_t = 200_000)]
    photons: u64,
    /// Surface albedos to invert (comma-separated), with each material's g and eta.
    #[arg(long, value_delimiter = ',', default_value = "0.05,0.2,0.5,0.8")]
    surface: Vec<f32>,
    /// Worker threads of the simulator.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct EnergyArgs {
    /// Reference photons per material.
    #[arg(long, default_value_t = 200_000)]
    photons: u64,
    /// Materials as albedo,g,eta,theta_i (repeatable); default: the energy issue's seven.
    #[arg(long, allow_hyphen_values = true)]
    material: Vec<String>,
    /// Integrate the kernel at twice the base resolution in every direction (the base
    /// resolution's error on double scattering is ~2 % near its log singularity; `baker profile`
    /// prints both).
    #[arg(long)]
    fine: bool,
    #[command(flatten)]
    double: DoubleArg,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct BakedAccuracyArgs {
    /// Materials as albedo,g,eta,theta_i (repeatable); default: the energy issue's seven.
    #[arg(long, allow_hyphen_values = true)]
    material: Vec<String>,
    /// Seeded geometries per material (`double-accuracy`'s distribution, the material's own
    /// albedo, g and eta).
    #[arg(long, default_value_t = 200)]
    cases: usize,
    /// Seed of the geometries.
    #[arg(long, default_value_t = 2026)]
    seed: u64,
    /// Reference photons per material for the energy (0: no simulator).
    #[arg(long, default_value_t = 200_000)]
    photons: u64,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress lines on stderr
    #[arg(long)]
    quiet: bool,
    /// Instead: the materials with these σt per channel (r,g,b, or one value for all three;
    /// e.g. Figure 1's 0.164,0.26,1.192), the lookup against its source channel by channel
    /// (the channels share one distance axis in mean free paths of the densest); no exact or
    /// simulator columns.
    #[arg(long)]
    sigma_t: Option<String>,
    /// Also list, per material, this many cases carrying the largest errors of the
    /// double-only bake against the exact double scattering (their geometry and share).
    #[arg(long, default_value_t = 0)]
    worst: usize,
    /// Instead: per material, the lookup against its source across the singular line that a
    /// camera along the normal sees (the exit points downstream of the entry point in the
    /// plane of incidence, where the exit ray followed back meets the refracted beam), at
    /// distances along it and offsets from it.
    #[arg(long)]
    line: bool,
    /// The baked table's grid: compact (2025 KiB, the default) or fine (14 610 KiB, about
    /// seven times the bake time; `translucent::baked::Grid`).
    #[arg(long, default_value = "compact", value_parser = parse_grid)]
    grid: translucent::baked::Grid,
    /// Samples of the evaluation baked from, the source (`Options::samples`; 8, the
    /// default's, unless told): the default's own double scattering against exact stays at 8.
    #[arg(long, default_value_t = 8)]
    samples: u32,
}

/// The refracted rays' miss distance (mean free paths) below which `baked-accuracy` counts a
/// case as near the singular set of double scattering.
const NEAR_SINGULAR: f64 = 0.1;

#[derive(Args)]
struct BakeMaterialArgs {
    /// Extinction σt per channel, per scene unit: r,g,b (or one value for all three).
    #[arg(long)]
    sigma_t: String,
    /// Single-scattering albedo per channel, in [0, 1]: r,g,b (or one value for all three).
    #[arg(long)]
    albedo: String,
    /// Henyey–Greenstein mean cosine, in (−1, 1).
    #[arg(long, allow_hyphen_values = true)]
    g: f32,
    /// Relative index of refraction, n_inside / n_outside.
    #[arg(long)]
    eta: f32,
    /// Samples of the evaluation baked from (`Options::samples`; 8 is the kernel's default).
    #[arg(long, default_value_t = 8)]
    samples: u32,
    /// The file to write (conventionally *.baked).
    #[arg(long)]
    out: PathBuf,
    /// The baked table's grid: compact (2025 KiB, the default) or fine (14 610 KiB, about
    /// seven times the bake time; `translucent::baked::Grid`).
    #[arg(long, default_value = "compact", value_parser = parse_grid)]
    grid: translucent::baked::Grid,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress lines on stderr
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct StudyArgs {
    /// A small study (fewer g, 10× fewer photons; about 2 minutes).
    #[arg(long)]
    quick: bool,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Do not simulate: print the Figure 3 claim table from the fig3.csv already in --out.
    #[arg(long)]
    summarize: bool,
    /// Figure 2 alone: the full study's first run (same seed), writing fig2.csv and fig2.svg.
    #[arg(long)]
    fig2: bool,
    /// Worker threads (results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct DensityReportArgs {
    /// Fewer points, grids and photons (about a minute).
    #[arg(long)]
    quick: bool,
    /// Also write the report (markdown) here.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Density table whose g interpolation is measured.
    #[arg(long, default_value = "tables/density.tbl")]
    table: PathBuf,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
struct BakeDensityArgs {
    /// g axis as count:mapping:lo:hi[:param] (mapping linear, sinh or tanh).
    #[arg(long, allow_negative_numbers = true)]
    g: Option<String>,
    /// ρ axis (lo must be 0), same syntax.
    #[arg(long, allow_negative_numbers = true)]
    rho: Option<String>,
    /// z axis, same syntax.
    #[arg(long, allow_negative_numbers = true)]
    z: Option<String>,
    /// Simpson intervals per node quadrature.
    #[arg(long)]
    intervals: Option<usize>,
    /// Output file.
    #[arg(long, default_value = "tables/density.tbl")]
    out: PathBuf,
    /// Worker threads (the bytes are the same for any count).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct SimulateArgs {
    /// Single-scattering albedo σs/σt, in [0, 1].
    #[arg(long, allow_negative_numbers = true)]
    albedo: f64,
    /// Henyey–Greenstein mean cosine, in (−1, 1).
    #[arg(long, allow_negative_numbers = true)]
    g: f64,
    /// Relative index of refraction n_inside / n_outside.
    #[arg(long, allow_negative_numbers = true)]
    eta: f64,
    /// Incidence angles, degrees from the normal.
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        default_value = "0,15,30,45,60,70,80,88"
    )]
    theta_i: Vec<f64>,
    /// Photons per incidence angle (rounded up to whole chunks of ~1/64 of the run).
    #[arg(long, default_value_t = 100_000)]
    photons: u64,
    /// Seed of the random streams.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder: summary.csv and bssrdf.bin (format in baker/src/sim/file.rs).
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (the output is the same for any count).
    #[arg(long)]
    threads: Option<usize>,
    /// Order classes kept apart: 1, 2, …, N−1 and N+ (3 gives 1, 2, 3+); N > 3 also writes orders.csv.
    #[arg(long, default_value_t = 3)]
    orders: usize,
    /// Collisions followed at most; energy scattered beyond is reported as "truncated".
    #[arg(long, default_value_t = 10_000)]
    max_order: u32,
    /// Skip detector connections whose attenuation e^-|d| is below this (0 keeps all).
    #[arg(long, default_value_t = 1e-6)]
    skip_attenuation: f64,
    /// Detector distances r, mean free paths.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.01,0.05,0.1,0.2,0.4,0.6,0.8,1,2,4,8,10"
    )]
    r: Vec<f64>,
    /// Detector azimuths θs, degrees in [0, 180] (the mirror half is folded in).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,15,30,45,60,75,90,105,120,135,150,165,180"
    )]
    theta_s: Vec<f64>,
    /// Detector disk radius as a fraction of r...
    #[arg(long, default_value_t = 0.25)]
    detector_radius_frac: f64,
    /// ...capped at this radius.
    #[arg(long, default_value_t = 0.25)]
    detector_radius_max: f64,
    /// θo buckets over [0°, 90°].
    #[arg(long, default_value_t = 18)]
    theta_o_bins: usize,
    /// φo buckets over the circle, centred on multiples of 360°/N.
    #[arg(long, default_value_t = 72)]
    phi_o_bins: usize,
    /// Tally only the reflectances (no detector grid, no bssrdf.bin).
    #[arg(long)]
    no_grid: bool,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct BenchArgs {
    /// Photons per material and thread count (at fewer than ~40 000 the per-chunk merge of the
    /// 4.8 MB bin array starts to show in the 2-thread figure; a full run takes ~2.5 minutes).
    #[arg(long, default_value_t = 40_000)]
    photons: u64,
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Primitives => primitives(),
        Command::Simulate(a) => simulate(a),
        Command::BenchSim(a) => bench_sim(a),
        Command::BakeDensity(a) => bake_density(a),
        Command::DensityReport(a) => density_report(a),
        Command::Study(a) => study(a),
        Command::BakeCoefficients(a) => bake_coefficients(a),
        Command::BakeProfiles(a) => bake_profiles(a),
        Command::Profile(a) => profile(a),
        Command::Eval(a) => eval(a),
        Command::DoubleAccuracy(a) => double_accuracy(a),
        Command::DoubleEnergy(a) => double_energy(a),
        Command::Energy(a) => energy_closure(a),
        Command::BakedAccuracy(a) => baked_accuracy(a),
        Command::BakeMaterial(a) => bake_material(a),
        Command::Check(a) => check(a),
        Command::Report(a) => report(a),
        Command::BakeScene(a) => bake_scene(a),
        Command::SceneReport(a) => scene_report(a),
        Command::BenchKernel(a) => bench_kernel(a),
        Command::Albedo(a) => albedo(a),
        Command::RenderBeam(a) => render_beam(a),
        Command::Render(a) => render_objects(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

/// `--material` values of `N` comma-separated numbers (`fields` names them in the error).
fn parse_materials<const N: usize>(
    given: &[String],
    fields: &str,
) -> Result<Vec<[f64; N]>, String> {
    given
        .iter()
        .map(|m| {
            let v: Vec<f64> = m.split(',').filter_map(|x| x.trim().parse().ok()).collect();
            <[f64; N]>::try_from(v).map_err(|_| format!("--material {m:?}: expected {fields}"))
        })
        .collect()
}

fn albedo(a: AlbedoArgs) -> Result<(), String> {
    use translucent::{Material, default_profiles, reflectance};
    let list: Vec<[f64; 3]> = if a.material.is_empty() {
        vec![
            [0.9, 0.0, 1.0],
            [0.95, 0.3, 1.3],
            [0.8, -0.3, 1.5],
            [0.99, 0.7, 1.2],
            [0.999, 0.9, 1.4],
            [0.6, 0.95, 1.5],
        ]
    } else {
        parse_materials(&a.material, "albedo,g,eta")?
    };
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let profiles = default_profiles();
    println!(
        "Diffuse reflectance at normal incidence per order, per unit incident power (`translucent::albedo`), \
         against the simulator's analog escapes ({} photons, seed 11; ratio ± 1σ).\n",
        a.photons
    );
    println!(
        "| α, g, η | R₁ | R₂ | R≥3 | total | R₁ / sim | R₂ / sim | R≥3 / sim | µs per call |\n|---|---|---|---|---|---|---|---|---|"
    );
    for &[albedo, g, eta] in &list {
        let t = std::time::Instant::now();
        let reps = 20;
        let mut r = reflectance(albedo as f32, g as f32, eta as f32, &profiles);
        for _ in 1..reps {
            r = std::hint::black_box(reflectance(albedo as f32, g as f32, eta as f32, &profiles));
        }
        let us = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
        let ratios = if a.photons > 0 {
            let cfg = sim::Config::totals(
                sim::Material { albedo, g, eta },
                0.0,
                a.photons,
                11,
                threads,
            );
            let out = sim::run(&cfg, |_, _, _| {})?;
            let s = &out.angles[0];
            [
                (r.single, s.analog[0]),
                (r.double, s.analog[1]),
                (r.multiple, s.ge3[0]),
            ]
            .map(|(m, e)| {
                format!(
                    "{:.4} ± {:.4}",
                    f64::from(m) / e.value,
                    f64::from(m) * e.stderr / (e.value * e.value)
                )
            })
        } else {
            ["–".to_string(), "–".to_string(), "–".to_string()]
        };
        println!(
            "| {albedo}, {g}, {eta} | {:.5} | {:.5} | {:.5} | {:.5} | {} | {} | {} | {us:.0} |",
            r.single,
            r.double,
            r.multiple,
            r.total(),
            ratios[0],
            ratios[1],
            ratios[2]
        );
    }
    println!(
        "\nSurface albedo → single-scattering albedo (`Material::from_surface_albedo`, mean free path 1) → effective albedo again.\n"
    );
    println!(
        "| g, η | surface albedo | α | effective albedo | ms per material (3 channels) |\n|---|---|---|---|---|"
    );
    for &[_, g, eta] in &list {
        for &target in &a.surface {
            let t = std::time::Instant::now();
            let m = Material::from_surface_albedo(
                [target; 3],
                [1.0; 3],
                g as f32,
                eta as f32,
                &profiles,
            );
            let ms = t.elapsed().as_secs_f64() * 1e3;
            match m {
                Ok(m) => {
                    let back = reflectance(m.albedo[0], g as f32, eta as f32, &profiles).total();
                    println!(
                        "| {g}, {eta} | {target} | {:.6} | {back:.6} | {ms:.1} |",
                        m.albedo[0]
                    );
                }
                Err(e) => println!("| {g}, {eta} | {target} | – | {e} | {ms:.1} |"),
            }
        }
    }
    Ok(())
}

fn bench_kernel(a: BenchKernelArgs) -> Result<(), String> {
    let mut progress = progress_printer("bench-kernel".into(), "rounds", a.quiet);
    let start = std::time::Instant::now();
    let other = match &a.profiles {
        Some(path) => Some(std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?),
        None => None,
    };
    let b = baker::bench::run(
        &a.samples,
        a.rounds,
        other.as_deref(),
        &a.grid,
        |done, n| progress(done as u64, n as u64, start.elapsed().as_secs_f64()),
    )?;
    println!("{}", baker::bench::table(&b));
    Ok(())
}

/// Progress on stderr ([`Progress`]: a bar with an ETA on a terminal, a plain line at most
/// every 2 s otherwise) as the `(done, total, seconds)` callback the long runs take.
fn progress_printer(label: String, unit: &'static str, quiet: bool) -> impl FnMut(u64, u64, f64) {
    let mut p = Progress::new(label, unit, quiet);
    move |done, total, _| p.step(done, total, "")
}

fn bake_scene(a: BakeSceneArgs) -> Result<(), String> {
    use baker::scene;
    let mut spec = match &a.scene {
        Some(path) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
            scene::parse_scene(&text).map_err(|e| format!("{}: {e}", path.display()))?
        }
        None => scene::SceneSpec {
            metres_per_unit: scene::unit_metres(&a.units)
                .ok_or_else(|| format!("--units: expected m, cm, mm or um, found {:?}", a.units))?,
            materials: Vec::new(),
        },
    };
    for (k, line) in a.material.iter().enumerate() {
        let m = scene::parse_material(line, k + 1, spec.metres_per_unit)
            .map_err(|e| format!("--material {}", e.replacen("line ", "#", 1)))?;
        if spec.materials.iter().any(|o| o.name == m.name) {
            return Err(format!(
                "--material #{}: name {:?} is already defined",
                k + 1,
                m.name
            ));
        }
        spec.materials.push(m);
    }
    if a.photons < 1000 {
        return Err("--photons must be at least 1000".into());
    }
    let mut command = String::from("cargo run --release -p baker -- bake-scene");
    if let Some(p) = &a.scene {
        command += &format!(" --scene {}", p.display());
    }
    for m in &a.material {
        command += &format!(" --material {m:?}");
    }
    if a.scene.is_none() {
        command += &format!(" --units {}", a.units);
    }
    // The output path is not recorded: the same bake written elsewhere has the same bytes.
    command += &format!(" --photons {}", a.photons);
    let opts = scene::BakeOptions {
        photons: a.photons,
        threads: a.threads.unwrap_or_else(default_threads).max(1),
        command,
        ..Default::default()
    };
    let mut progress = Progress::new("bake-scene", "tables and fits", a.quiet);
    let baked = scene::bake(&spec, &opts, &mut progress)?;
    drop(progress);
    sim::file::write_atomic(&a.out, &baked.bytes)
        .map_err(|e| format!("{}: {e}", a.out.display()))?;
    let default_len = default_set_len();
    println!(
        "wrote {} ({} bytes: {} materials, {} density tables of {} bytes, {} fits, {} profile tables of {} bytes); the default set is {} bytes ({:.1} %)",
        a.out.display(),
        baked.bytes.len(),
        spec.materials.len(),
        baked.gs.len(),
        baked.table_bytes.iter().sum::<usize>(),
        baked.fits.len(),
        baked.profile_bytes.len(),
        baked.profile_bytes.iter().sum::<usize>(),
        default_len,
        100.0 * baked.bytes.len() as f64 / default_len as f64
    );
    println!(
        "bake time: density tables {:.1} s, fits {:.1} s ({} photons × {} angles each)",
        baked.seconds.0,
        baked.seconds.1,
        opts.photons,
        opts.theta_i.len()
    );
    for (_, f) in &baked.fits {
        println!(
            "fit g = {}, α = {}, η = {}: (a, b, p) = ({:.5}, {:.5}, {:.5}), error {:.3}, noise floor {:.3}, {} bins{}",
            f.material.g as f32,
            f.material.albedo as f32,
            f.material.eta as f32,
            f.coefficients.0,
            f.coefficients.1,
            f.coefficients.2,
            f.error,
            f.noise_floor,
            f.used,
            if scene::fit_validated(f) {
                ""
            } else {
                " (not validated)"
            }
        );
    }
    Ok(())
}

/// Bytes of the embedded default set (density and coefficient tables).
fn default_set_len() -> usize {
    translucent::default_density().table().bytes().len()
        + translucent::extrapolate::default_coefficients()
            .table()
            .bytes()
            .len()
        + translucent::default_profiles().table().bytes().len()
}

fn scene_report(a: SceneReportArgs) -> Result<(), String> {
    let blob = std::fs::read(&a.blob).map_err(|e| format!("{}: {e}", a.blob.display()))?;
    if a.photons < 1000 {
        return Err("--photons must be at least 1000".into());
    }
    if let Some(t) = a.theta_i.iter().find(|t| !(0.0..90.0).contains(*t)) {
        return Err(format!("--theta-i: expected angles in [0, 90), found {t}"));
    }
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let mut progress = Progress::new("scene-report", "channels", false);
    let rows = baker::scene::report(&blob, a.photons, &a.theta_i, threads, &mut progress)?;
    drop(progress);
    let command = format!(
        "cargo run --release -p baker -- scene-report --blob {} --photons {} --theta-i {}",
        a.blob.display(),
        a.photons,
        a.theta_i
            .iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(",")
    );
    let md =
        baker::scene::report_markdown((&rows.0, &rows.1), blob.len(), default_set_len(), &command);
    print!("{md}");
    if let Some(out) = &a.out {
        sim::file::write_atomic(out, md.as_bytes())
            .map_err(|e| format!("{}: {e}", out.display()))?;
    }
    Ok(())
}

fn simulate(a: SimulateArgs) -> Result<(), String> {
    let grid = (!a.no_grid).then(|| sim::grid::Grid {
        r: a.r.clone(),
        theta_s_deg: a.theta_s.clone(),
        detector_radius_frac: a.detector_radius_frac,
        detector_radius_max: a.detector_radius_max,
        theta_o_bins: a.theta_o_bins,
        phi_o_bins: a.phi_o_bins,
    });
    let cfg = sim::Config {
        material: sim::Material {
            albedo: a.albedo,
            g: a.g,
            eta: a.eta,
        },
        theta_i_deg: a.theta_i.clone(),
        grid,
        photons: a.photons,
        seed: a.seed,
        orders: a.orders,
        max_order: a.max_order,
        skip_attenuation: a.skip_attenuation,
        threads: a.threads.unwrap_or_else(default_threads),
    };
    cfg.validate()?;
    let out = sim::run(&cfg, progress_printer("simulate".into(), "chunks", a.quiet))?;
    sim::file::write_all(&out, &a.out).map_err(|e| format!("writing {}: {e}", a.out.display()))?;
    print_summary(&out);
    println!(
        "wrote {} ({:.1} s, {} photons per angle)",
        a.out.display(),
        out.seconds,
        cfg.photons_used()
    );
    Ok(())
}

fn print_summary(out: &sim::Output) {
    println!(
        "{:>7} {:>7} | {:>21} {:>21} | {:>21} {:>21} | {:>21} {:>21} | {:>21}",
        "theta_i",
        "T",
        "R1 analog",
        "R1 nee",
        "R2 analog",
        "R2 nee",
        "R3+ analog",
        "R3+ nee",
        "truncated"
    );
    let f = |e: sim::Estimate| format!("{:.5} ± {:.5}", e.value, e.stderr);
    for a in &out.angles {
        println!(
            "{:>7} {:>7.4} | {:>21} {:>21} | {:>21} {:>21} | {:>21} {:>21} | {:>21}",
            a.theta_i_deg,
            a.transmission,
            f(a.analog[0]),
            f(a.nee[0]),
            f(a.analog[1]),
            f(a.nee[1]),
            f(a.ge3[0]),
            f(a.ge3[1]),
            f(a.truncated)
        );
        println!(
            "{:>15} | all analog {:>21}   all nee {:>21}",
            "",
            f(a.all[0]),
            f(a.all[1])
        );
    }
}

fn bench_sim(a: BenchArgs) -> Result<(), String> {
    let materials = [
        sim::Material {
            albedo: 0.99,
            g: 0.0,
            eta: 1.0,
        },
        sim::Material {
            albedo: 0.95,
            g: 0.3,
            eta: 1.3,
        },
        sim::Material {
            albedo: 0.8,
            g: -0.3,
            eta: 1.5,
        },
    ];
    let cfg = |m, threads, skip| sim::Config {
        material: m,
        theta_i_deg: vec![0.0],
        grid: Some(sim::grid::Grid::paper()),
        photons: a.photons,
        seed: 7,
        orders: 3,
        max_order: 10_000,
        skip_attenuation: skip,
        threads,
    };
    println!(
        "paper grid (156 detectors, 1296 direction buckets each), theta_i = 0, {} photons",
        a.photons
    );
    println!(
        "{:<20} {:>7} {:>10} {:>14} {:>10} {:>8}",
        "albedo, g, eta", "threads", "paths/s", "connections/s", "seconds", "speed-up"
    );
    for m in materials {
        let name = format!("{}, {}, {}", m.albedo, m.g, m.eta);
        let mut base = 0.0;
        let mut outs = Vec::new();
        for threads in [1, 2] {
            let out = sim::run(&cfg(m, threads, 1e-6), |_, _, _| {})?;
            let paths = out.config.photons_used() as f64 / out.seconds;
            let conn = out.angles[0].connections as f64 / out.seconds;
            if threads == 1 {
                base = out.seconds;
            }
            println!(
                "{name:<20} {threads:>7} {paths:>10.0} {conn:>14.3e} {:>10.2} {:>7.2}x",
                out.seconds,
                base / out.seconds
            );
            outs.push(out);
        }
        // Bias of the skip threshold, as a paired difference: same seed, same photons.
        let exact = sim::run(&cfg(m, 2, 0.0), |_, _, _| {})?;
        let (s, e) = (&outs[1].angles[0], &exact.angles[0]);
        let total: f64 = e.bssrdf.iter().sum();
        let diff: f64 = s
            .bssrdf
            .iter()
            .zip(&e.bssrdf)
            .map(|(x, y)| (x - y).abs())
            .sum();
        let peak = e.bssrdf.iter().copied().fold(0.0, f64::max);
        let worst = s
            .bssrdf
            .iter()
            .zip(&e.bssrdf)
            .filter(|(_, y)| **y > 1e-6 * peak)
            .map(|(x, y)| (x - y).abs() / y)
            .fold(0.0, f64::max);
        println!(
            "{:<20} skip 1e-6: bias {:.2e} of the grid's energy, worst bin above 1e-6 of the peak {:.2e} relative; time {:.2} s vs {:.2} s unskipped ({:.2}x)",
            "",
            diff / total,
            worst,
            outs[1].seconds,
            exact.seconds,
            exact.seconds / outs[1].seconds
        );
    }
    Ok(())
}

fn primitives() -> Result<(), String> {
    use translucent as k;
    println!("Henyey-Greenstein p(cos, g) [1/sr]");
    println!(
        "{:>8} {:>12} {:>12} {:>12} {:>12}",
        "g", "cos=-1", "cos=0", "cos=0.5", "cos=1"
    );
    for g in [-0.9f32, -0.5, 0.0, 0.3, 0.9, 0.99] {
        print!("{g:>8}");
        for c in [-1.0f32, 0.0, 0.5, 1.0] {
            print!(" {:>12.6e}", k::henyey_greenstein(c, g));
        }
        println!();
    }
    println!("\nFresnel reflectance F(cos_i, eta)");
    println!(
        "{:>8} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "eta", "0 deg", "30 deg", "60 deg", "80 deg", "89.9 deg"
    );
    for eta in [1.0f32, 1.3, 1.5, 1.0 / 1.3] {
        print!("{eta:>8.4}");
        for deg in [0.0f32, 30.0, 60.0, 80.0, 89.9] {
            print!(
                " {:>10.6}",
                k::fresnel_dielectric(deg.to_radians().cos(), eta)
            );
        }
        println!();
    }
    println!("\nWorst error against the f64 reference");
    println!(
        "{:<44} {:>9} {:>11} {:>9} {:>9}  at",
        "primitive", "metric", "worst", "target", "points"
    );
    let mut failed = Vec::new();
    for r in baker::accuracy::primitive_errors() {
        let ok = r.worst <= r.target;
        if !ok {
            failed.push(r.name);
        }
        println!(
            "{:<44} {:>9} {:>11.3e} {:>9.0e} {:>9}  {}{}",
            r.name,
            r.metric,
            r.worst,
            r.target,
            r.points,
            r.at,
            if ok { "" } else { "  ABOVE TARGET" }
        );
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("above target: {}", failed.join(", ")))
    }
}

/// Replaces `axis` by the parsed `count:mapping:lo:hi[:param]` argument, if one was given.
fn set_axis(axis: &mut translucent::table::Axis, arg: &Option<String>) -> Result<(), String> {
    if let Some(s) = arg {
        *axis = baker::bake::parse_axis(s)?;
    }
    Ok(())
}

fn bake_density(a: BakeDensityArgs) -> Result<(), String> {
    use baker::bake;
    let mut grid = bake::DensityGrid::default_set();
    set_axis(&mut grid.g, &a.g)?;
    set_axis(&mut grid.rho, &a.rho)?;
    set_axis(&mut grid.z, &a.z)?;
    if let Some(n) = a.intervals {
        grid.intervals = n;
    }
    grid.validate()?;
    let provenance = format!(
        "cargo run --release -p baker -- bake-density {} (baker {})",
        grid.args(),
        env!("CARGO_PKG_VERSION")
    );
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let (bytes, stats) = bake::bake_density(
        &grid,
        threads,
        &provenance,
        progress_printer("bake-density".into(), "rows", a.quiet),
    )?;
    sim::file::write_atomic(&a.out, &bytes).map_err(|e| format!("{}: {e}", a.out.display()))?;
    println!("wrote {} ({} bytes)", a.out.display(), bytes.len());
    println!("provenance: {provenance}");
    println!(
        "bake time {:.1} s on {threads} threads; f16 storage against f64: worst relative error of d2 {:.2e}, d2-weighted mean {:.2e}, worst lobe component {:.2e}",
        stats.seconds, stats.quant_rel_d2, stats.quant_mean_d2, stats.quant_abs_lobe
    );
    Ok(())
}

fn density_report(a: DensityReportArgs) -> Result<(), String> {
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let start = std::time::Instant::now();
    let md = baker::density_report::run(a.quick, threads, &a.table, &mut |line| {
        eprintln!("{line} ({:.0} s)", start.elapsed().as_secs_f64());
    })?;
    println!("{md}");
    if let Some(out) = &a.out {
        sim::file::write_atomic(out, md.as_bytes())
            .map_err(|e| format!("{}: {e}", out.display()))?;
    }
    Ok(())
}

fn study(a: StudyArgs) -> Result<(), String> {
    use baker::study;
    if a.summarize {
        let path = a.out.join("fig3.csv");
        let csv = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("{}", study::r_by_g_range_from_csv(&csv)?);
        return Ok(());
    }
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let opts = if a.quick {
        study::Options::quick(threads)
    } else {
        study::Options::full(threads)
    };
    if a.fig2 {
        study::fig2_only(&opts, &a.out)?;
        println!("wrote {}", a.out.join("fig2.svg").display());
        return Ok(());
    }
    study::run(&opts, &a.out, &mut Progress::new("study", "photons", false))?;
    let md = std::fs::read_to_string(a.out.join("summary.md")).map_err(|e| e.to_string())?;
    println!("{md}");
    println!("wrote {}", a.out.display());
    Ok(())
}

fn bake_coefficients(a: BakeCoefficientsArgs) -> Result<(), String> {
    use baker::coefficients as co;
    use std::fmt::Write as _;
    let mut grid = co::CoefficientGrid::default_set();
    set_axis(&mut grid.g, &a.g)?;
    set_axis(&mut grid.s, &a.s)?;
    set_axis(&mut grid.eta, &a.eta)?;
    if let Some(p) = a.photons {
        grid.photons = p;
    }
    if let Some(t) = &a.theta_i {
        grid.theta_i = t.clone();
    }
    if let Some(s) = a.seed {
        grid.seed = s;
    }
    let provenance = format!(
        "cargo run --release -p baker -- bake-coefficients {} (baker {}); y = orders >= 3",
        grid.args(),
        env!("CARGO_PKG_VERSION")
    );
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let (bytes, fits) = co::bake(
        &grid,
        threads,
        &provenance,
        progress_printer("bake-coefficients".into(), "nodes", false),
    )?;
    sim::file::write_atomic(&a.out, &bytes).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Extrapolation coefficients\n\nTable `{}` ({} bytes), made by `{provenance}`.\n\n\
         Per node: f(L2; a, b, p) fitted to L>=3 over the bins above 3 standard errors of three \
         pooled incidence angles; error = energy-weighted mean relative error of f on those \
         bins; noise floor = what pure Monte Carlo noise would give; share = part of the L>=3 \
         energy in the counted bins (the rest lies where L2 is not measurable).\n\n\
         | g | α | η | a | b | p | bins | share | error | noise floor |\n|---|---|---|---|---|---|---|---|---|---|",
        a.out.display(),
        bytes.len()
    );
    for f in &fits {
        let m = f.material;
        let (ca, cb, cp) = f.coefficients;
        let _ = writeln!(
            md,
            "| {:.4} | {:.4} | {} | {ca:.4} | {cb:.5} | {cp:.3} | {} | {:.3} | {:.3} | {:.3} |",
            m.g, m.albedo, m.eta, f.used, f.energy_share, f.error, f.noise_floor
        );
    }
    if a.held_out > 0 {
        let t = translucent::CoefficientTable::try_from_bytes(&bytes).map_err(|e| e.to_string())?;
        let held = co::held_out(
            &grid,
            &t,
            a.held_out,
            threads,
            progress_printer("held-out".into(), "materials", false),
        )?;
        let _ = writeln!(
            md,
            "\n## Held-out cell midpoints\n\nEach material simulated afresh (its own seed), \
             fitted on its own, and predicted with the table's trilinear coefficients, on the \
             same bins.\n\n\
             | g | α | η | own a, b, p | table a, b, p | own-fit error | table error | noise floor |\n|---|---|---|---|---|---|---|---|"
        );
        for h in &held {
            let m = h.own.material;
            let (oa, ob, op) = h.own.coefficients;
            let (ta, tb, tp) = h.interpolated;
            let _ = writeln!(
                md,
                "| {:.4} | {:.4} | {:.3} | {oa:.4}, {ob:.5}, {op:.3} | {ta:.4}, {tb:.5}, {tp:.3} | {:.3} | {:.3} | {:.3} |",
                m.g, m.albedo, m.eta, h.own.error, h.interpolated_error, h.own.noise_floor
            );
        }
    }
    println!("{md}");
    if let Some(r) = &a.report {
        sim::file::write_atomic(r, md.as_bytes()).map_err(|e| format!("{}: {e}", r.display()))?;
    }
    Ok(())
}

fn bake_profiles(a: BakeProfilesArgs) -> Result<(), String> {
    use baker::profiles;
    let mut grid = profiles::ProfileGrid::default_set();
    set_axis(&mut grid.g, &a.g)?;
    set_axis(&mut grid.s, &a.s)?;
    set_axis(&mut grid.eta, &a.eta)?;
    set_axis(&mut grid.theta_i, &a.theta_i)?;
    set_axis(&mut grid.r, &a.r)?;
    if let Some(p) = a.photons {
        grid.photons = p;
    }
    if let Some(m) = a.max_order {
        grid.max_order = m;
    }
    if let Some(s) = a.seed {
        grid.seed = s;
    }
    grid.validate()?;
    let provenance = format!(
        "cargo run --release -p baker -- bake-profiles {} (baker {})",
        grid.args(),
        env!("CARGO_PKG_VERSION")
    );
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let baked = profiles::bake(
        &grid,
        &provenance,
        threads,
        progress_printer("bake-profiles".into(), "(g, eta, theta_i) runs", a.quiet),
    )?;
    sim::file::write_atomic(&a.out, &baked.bytes)
        .map_err(|e| format!("{}: {e}", a.out.display()))?;
    println!("wrote {} ({} bytes)", a.out.display(), baked.bytes.len());
    println!("provenance: {provenance}");
    let worst_trunc = baked.nodes.iter().map(|n| n.truncated).fold(0.0, f64::max);
    let worst_beyond = baked.nodes.iter().map(|n| n.beyond).fold(0.0, f64::max);
    let worst_fit = baked.nodes.iter().map(|n| n.fit_error).fold(0.0, f64::max);
    println!(
        "bake time {:.1} s on {threads} threads; worst share of orders >= 3 beyond the last cell {:.2e}, worst weight left after max-order {:.2e}, worst mismatch of a cell's energy and the stored interpolant's {:.2e}",
        baked.seconds, worst_beyond, worst_trunc, worst_fit
    );
    Ok(())
}

/// `--model` of `profile`, `report` and the renders.
/// Options for `--model`: `profile` is the default model, `paper` the paper's whole model
/// (its extrapolation, and no internally reflected flights).
fn model_options(
    model: &str,
    samples: u32,
    double: translucent::DoubleModel,
) -> Result<translucent::Options, String> {
    Ok(options_for(parse_model(model)?, samples, double))
}

/// The kernel's options for a multiple-scattering model: the profile model with the internally
/// reflected flights and the chosen double-scattering model, or the paper's whole model (its
/// extrapolation, no internally reflected flights, the density table).
fn options_for(
    multiple_model: translucent::MultipleModel,
    samples: u32,
    double: translucent::DoubleModel,
) -> translucent::Options {
    match multiple_model {
        translucent::MultipleModel::Profile => translucent::Options {
            samples,
            double_model: double,
            ..Default::default()
        },
        translucent::MultipleModel::Paper => translucent::Options {
            samples,
            ..translucent::Options::paper()
        },
    }
}

fn parse_model(s: &str) -> Result<translucent::MultipleModel, String> {
    match s {
        "profile" => Ok(translucent::MultipleModel::Profile),
        "paper" => Ok(translucent::MultipleModel::Paper),
        _ => Err(format!("--model: expected profile or paper, got {s:?}")),
    }
}

fn profile(a: ProfileArgs) -> Result<(), String> {
    use baker::{energy, radial};
    use std::fmt::Write as _;
    a.material.validate()?;
    let opts = model_options(&a.model, a.samples, a.double.model())?;
    let p = a.material.prepared();
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let start = std::time::Instant::now();
    let base = energy::kernel_profile(
        &p,
        a.material.theta_i,
        &opts,
        energy::Resolution::BASE,
        a.azimuth.is_some(),
        threads,
    );
    let fine = energy::kernel_profile(
        &p,
        a.material.theta_i,
        &opts,
        energy::Resolution::BASE.doubled(),
        false,
        threads,
    );
    let mut csv = String::from("r_lo,r_hi,double,multiple\n");
    for (k, v) in base.radial.iter().take(radial::RADIAL_BINS).enumerate() {
        let (lo, hi) = radial::radial_edges(k);
        let _ = writeln!(csv, "{lo},{hi},{:e},{:e}", v[0], v[1]);
    }
    sim::file::write_atomic(&a.out, csv.as_bytes())
        .map_err(|e| format!("{}: {e}", a.out.display()))?;
    if let Some(path) = &a.azimuth {
        let mut csv = String::from("r_lo,r_hi,theta_s_lo,theta_s_hi,double,multiple\n");
        for (c, v) in base.azimuth.iter().enumerate() {
            let (lo, hi) = radial::band_edges(c / radial::SECTORS);
            let s = (c % radial::SECTORS) * 30;
            let _ = writeln!(
                csv,
                "{},{},{s},{},{:e},{:e}",
                radial::edge_text(lo),
                radial::edge_text(hi),
                s + 30,
                v[0],
                v[1]
            );
        }
        sim::file::write_atomic(path, csv.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let Some(path) = &a.direction {
        let k = energy::kernel_directions(
            &p,
            a.material.theta_i,
            &opts,
            energy::Resolution::BASE,
            threads,
        );
        let mut csv =
            String::from("r_lo,r_hi,theta_o_lo,theta_o_hi,psi_lo,psi_hi,double,multiple\n");
        for (c, v) in k.iter().enumerate() {
            let (lo, hi) = radial::band_edges(c / radial::DIRECTIONS);
            let (t0, t1, p0, p1) = radial::direction_edges(c % radial::DIRECTIONS);
            let _ = writeln!(
                csv,
                "{},{},{t0},{t1},{p0},{p1},{:e},{:e}",
                radial::edge_text(lo),
                radial::edge_text(hi),
                v[0],
                v[1]
            );
        }
        sim::file::write_atomic(path, csv.as_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let (t, f) = (base.total(), fine.total());
    let rel = |a: f64, b: f64| {
        if b != 0.0 {
            (a - b).abs() / b.abs()
        } else {
            0.0
        }
    };
    let worst_bin = base
        .radial
        .iter()
        .zip(&fine.radial)
        .filter(|(_, f)| f[1] > 0.01 * t[1].max(1e-300))
        .map(|(b, f)| rel(b[1], f[1]))
        .fold(0.0, f64::max);
    println!("wrote {}", a.out.display());
    println!(
        "totals: double {:.6e}, multiple {:.6e} (beyond 1000 mfp: {:.3e}); model {}",
        t[0],
        t[1],
        base.radial[radial::RADIAL_BINS][1],
        a.model
    );
    println!(
        "totals at doubled resolution: double {:.6e}, multiple {:.6e}",
        f[0], f[1]
    );
    println!(
        "integration error (base against doubled resolution): double {:.2e}, multiple {:.2e} relative; worst multiple bin holding >= 1 %: {:.2e}; {:.1} s",
        rel(t[0], f[0]),
        rel(t[1], f[1]),
        worst_bin,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn eval(a: EvalArgs) -> Result<(), String> {
    use baker::double_accuracy::{Case, kernel_geometry};
    use baker::exact;
    a.material.validate()?;
    if !(0.0..90.0).contains(&a.theta_o) {
        return Err("--theta-o must be in [0, 90)".into());
    }
    if !(a.r.is_finite() && a.r >= 0.0 && a.theta_s.is_finite() && a.phi_o.is_finite()) {
        return Err("--r must be finite and non-negative, --theta-s and --phi-o finite".into());
    }
    let m = &a.material;
    let case = Case {
        albedo: m.albedo.into(),
        g: m.g.into(),
        eta: m.eta.into(),
        theta_i: m.theta_i,
        r: a.r,
        theta_s: a.theta_s,
        theta_o: a.theta_o,
        phi_o: a.phi_o,
    };
    let opts = model_options(&a.model, a.samples, a.double.model())?;
    let (d, mult) = m
        .prepared()
        .evaluate_channel(&kernel_geometry(&case), &opts, 0);
    let double = if a.exact {
        exact::double(&case.channel(), &case.geometry(), exact::Tolerance::FINE).total()
    } else {
        d.into()
    };
    println!("double,multiple\n{double:e},{mult:e}");
    Ok(())
}

fn double_accuracy(a: DoubleAccuracyArgs) -> Result<(), String> {
    use baker::double_accuracy as da;
    use baker::plot;
    use std::fmt::Write as _;
    if a.lobes.contains(&0) {
        return Err("--lobes: each K must be at least 1".into());
    }
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let cases = da::cases(a.cases, a.seed);
    let start = std::time::Instant::now();
    let mut report = progress_printer("double-accuracy".into(), "geometries", false);
    let rows = da::measure(&cases, threads, |done, total| {
        report(done as u64, total as u64, start.elapsed().as_secs_f64())
    });
    let exact_secs = start.elapsed().as_secs_f64();
    // Evaluation time of each variant over all cases, one thread, interleaved rounds so that
    // machine noise hits every variant alike.
    let prepared: Vec<_> = cases.iter().map(da::prepared).collect();
    let geos: Vec<_> = cases.iter().map(da::kernel_geometry).collect();
    let variants = da::variants();
    // All cases, and the strongly forward ones alone (whose inner rule has more nodes).
    let forward: Vec<usize> = (0..cases.len())
        .filter(|&i| cases[i].g >= f64::from(da::RULE_STEP_G))
        .collect();
    let all: Vec<usize> = (0..cases.len()).collect();
    let subsets = [&all, &forward];
    let mut nanos = vec![[0u128; 2]; variants.len()];
    let mut sink = 0.0f32;
    for _ in 0..20 {
        for (k, (_, opts)) in variants.iter().enumerate() {
            for (j, subset) in subsets.iter().enumerate() {
                let t = std::time::Instant::now();
                for &i in subset.iter() {
                    let (p, g) = (&prepared[i], &geos[i]);
                    sink +=
                        std::hint::black_box(p.evaluate(std::hint::black_box(g), opts)).double[0];
                }
                nanos[k][j] += t.elapsed().as_nanos();
            }
        }
    }
    std::hint::black_box(sink);
    let mut md = format!(
        "# Double scattering: kernel against the exact reference\n\n\
         `cargo run --release -p baker -- double-accuracy --cases {} --seed {}{}` \
         ({threads} threads, {exact_secs:.0} s for the exact values).\n\n",
        a.cases,
        a.seed,
        if a.lobes.is_empty() {
            String::new()
        } else {
            format!(
                " --lobes {}",
                a.lobes
                    .iter()
                    .map(|k| k.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            )
        }
    );
    md += &da::summary(&rows);
    if !a.lobes.is_empty() {
        let t = std::time::Instant::now();
        let values = da::lobe_values(&cases, &a.lobes, threads);
        md += &da::lobe_summary(&rows, &a.lobes, &values);
        let _ = writeln!(md, "\n(K-arc model: {:.0} s.)", t.elapsed().as_secs_f64());
    }
    let (step_med, step_worst, _) = da::spread(&da::rule_step(&cases));
    let _ = writeln!(
        md,
        "\nStep of the default (8 samples) where its inner rule changes at g = {}: every \
         geometry with g set to it over the same just below it, median {:.2} %, worst {:.2} %.",
        da::RULE_STEP_G,
        100.0 * step_med,
        100.0 * step_worst
    );
    let _ = writeln!(
        md,
        "\n| model | ns per RGB evaluation, all {} | g ≥ {} ({}) |\n|---|---|---|",
        cases.len(),
        da::RULE_STEP_G,
        forward.len()
    );
    for (k, (label, _)) in variants.iter().enumerate() {
        let ns = |j: usize| nanos[k][j] as f64 / (20 * subsets[j].len().max(1)) as f64;
        let _ = writeln!(md, "| {label} | {:.0} | {:.0} |", ns(0), ns(1));
    }
    md += "\n(One thread, mean of 20 interleaved rounds.)\n";
    let mut csv = format!(
        "albedo,g,eta,theta_i,r,theta_s,theta_o,phi_o,exact_direct,exact_reflected,{}\n",
        da::COLUMNS.join(",")
    );
    for r in &rows {
        let c = r.case;
        let _ = write!(
            csv,
            "{},{},{},{},{},{},{},{},{:e},{:e}",
            c.albedo,
            c.g,
            c.eta,
            c.theta_i,
            c.r,
            c.theta_s,
            c.theta_o,
            c.phi_o,
            r.exact.direct,
            r.exact.reflected,
        );
        for k in &r.kernel {
            let _ = write!(csv, ",{k:e}");
        }
        csv.push('\n');
    }
    let column = |name: &str| da::COLUMNS.iter().position(|c| *c == name).unwrap_or(0);
    // Points of one variant (cases.csv column `name`) for η = 1, η > 1 or all (`None`).
    let series = |name: &str, color: usize, label: &str, eta_one: Option<bool>| {
        let k = column(name);
        plot::Series {
            label: label.into(),
            color: plot::PALETTE[color],
            style: plot::Style::Points(3),
            points: rows
                .iter()
                .filter(|r| eta_one.is_none_or(|one| (r.case.eta == 1.0) == one))
                .map(|r| (r.case.g, r.kernel[k] / r.exact.total()))
                .collect(),
            errors: Vec::new(),
        }
    };
    let svg = plot::Plot {
        title: "Kernel double scattering / exact, 8 samples".into(),
        x_label: "g".into(),
        y_label: "kernel / exact".into(),
        x_log: false,
        y_log: true,
        x_range: Some((-0.5, 1.0)),
        y_range: Some((0.3, 3.0)),
        series: vec![
            series("kernel_table", 0, "table model, eta = 1", Some(true)),
            series("kernel_table", 3, "table model, eta > 1", Some(false)),
            series("kernel_paper", 1, "paper's model, eta > 1", Some(false)),
            series("kernel", 2, "default (quadrature), all eta", None),
        ],
    }
    .svg(900, 480)?;
    for (name, bytes) in [
        ("summary.md", md.as_bytes()),
        ("cases.csv", csv.as_bytes()),
        ("ratio-vs-g.svg", svg.as_bytes()),
    ] {
        let path = a.out.join(name);
        sim::file::write_atomic(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    print!("{md}");
    Ok(())
}

/// The energy issue's seven materials `(α, g, η, θi)`, or the given ones.
fn energy_materials(given: &[String]) -> Result<Vec<[f64; 4]>, String> {
    if given.is_empty() {
        Ok(vec![
            [0.9, 0.0, 1.0, 0.0],
            [0.9, 0.0, 1.0, 60.0],
            [0.95, 0.3, 1.3, 0.0],
            [0.6, 0.5, 1.3, 45.0],
            [0.8, -0.3, 1.5, 30.0],
            [0.99, 0.7, 1.2, 70.0],
            [0.999, 0.9, 1.4, 0.0],
        ])
    } else {
        parse_materials(given, "albedo,g,eta,theta_i")
    }
}

fn double_energy(a: DoubleEnergyArgs) -> Result<(), String> {
    use translucent::{DoubleModel, Options};
    let list = energy_materials(&a.material)?;
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let double = |samples, double_model| Options {
        samples,
        multiple: false,
        double_model,
        ..Options::default()
    };
    let opts = [
        double(8, DoubleModel::Quadrature),
        double(16, DoubleModel::Quadrature),
        double(8, DoubleModel::Table),
    ];
    println!(
        "Double scattering integrated over the surface and the hemisphere on the same 57 344 exits \
         (`baker::energy::double_against_exact`): the kernel over `baker::exact` (Tolerance::FAST).\n"
    );
    println!(
        "| α, g, η, θi | R₂ exact (these nodes) | default, 8 samples / exact | 16 samples / exact | table model, 8 samples / exact | seconds |"
    );
    println!("|---|---|---|---|---|---|");
    for [albedo, g, eta, theta] in list {
        let m = baker::reference64::Channel64 {
            sigma_t: 1.0,
            albedo,
            g,
            eta,
        };
        let start = std::time::Instant::now();
        let mut report = progress_printer(
            format!("double-energy {albedo},{g},{eta},{theta}"),
            "pieces",
            false,
        );
        let (kernel, exact) = baker::energy::double_against_exact(
            &m,
            theta,
            &opts,
            baker::exact::Tolerance::FAST,
            threads,
            |done, total| report(done as u64, total as u64, start.elapsed().as_secs_f64()),
        );
        println!(
            "| {albedo}, {g}, {eta}, {theta}° | {exact:.6} | {:.4} | {:.4} | {:.4} | {:.0} |",
            kernel[0] / exact,
            kernel[1] / exact,
            kernel[2] / exact,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// A baked table's grid by its name (`translucent::baked::Grid::name`).
fn parse_grid(s: &str) -> Result<translucent::baked::Grid, String> {
    use translucent::baked::Grid;
    Grid::ALL
        .into_iter()
        .find(|g| g.name() == s)
        .ok_or_else(|| {
            let names: Vec<&str> = Grid::ALL.iter().map(|g| g.name()).collect();
            format!("no grid {s:?}: one of {}", names.join(", "))
        })
}

/// The whole baked table of `p` with `opts` on `grid` on `threads` threads, with a progress
/// line (`label`), and the seconds it took.
fn timed_bake(
    p: &translucent::Prepared<'_>,
    opts: &translucent::Options,
    grid: translucent::baked::Grid,
    r_max: f32,
    threads: usize,
    label: String,
    quiet: bool,
) -> (Vec<u16>, f64) {
    let start = std::time::Instant::now();
    let mut report = progress_printer(label, "jobs", quiet);
    let table = baker::baked::bake(p, opts, grid, r_max, threads, |d, n| {
        report(d as u64, n as u64, 0.0)
    });
    (table, start.elapsed().as_secs_f64())
}

/// Three comma-separated values (`flag` names them in the error), or one for all three.
fn parse_channels(v: &str, flag: &str) -> Result<[f32; 3], String> {
    let x: Vec<f32> = v
        .split(',')
        .map(|x| {
            x.trim()
                .parse::<f32>()
                .map_err(|e| format!("{flag} {v}: {e}"))
        })
        .collect::<Result<_, _>>()?;
    match x[..] {
        [a] => Ok([a; 3]),
        [a, b, c] => Ok([a, b, c]),
        _ => Err(format!("{flag} {v}: expected r,g,b or one value")),
    }
}

/// `baker bake-material`: one material's fitted table written as a baked-table file, then read
/// back with the kernel's loader.
fn bake_material(a: BakeMaterialArgs) -> Result<(), String> {
    use translucent::baked::{self, FileInfo};
    let m = translucent::Material {
        sigma_t: parse_channels(&a.sigma_t, "--sigma-t")?,
        albedo: parse_channels(&a.albedo, "--albedo")?,
        g: a.g,
        eta: a.eta,
    };
    let p = translucent::Prepared::try_new(
        &m,
        &translucent::default_density(),
        &translucent::default_coefficients(),
        &translucent::default_profiles(),
    )
    .map_err(|e| format!("the material: {e}"))?;
    let opts = translucent::Options {
        samples: a.samples,
        ..translucent::Options::default()
    };
    let r_max = baked::default_r_max(&p);
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let label = format!("bake-material {}", a.out.display());
    let (codes, seconds) = timed_bake(&p, &opts, a.grid, r_max, threads, label, a.quiet);
    let info = FileInfo {
        grid: a.grid,
        material: m,
        r_max,
        samples: a.samples,
    };
    let mut bytes = vec![0u8; a.grid.file_len()];
    baked::write_file(&codes, &info, &mut bytes).map_err(|e| e.to_string())?;
    sim::file::write_atomic(&a.out, &bytes).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let back = std::fs::read(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let read =
        baked::read_file(&back).map_err(|e| format!("{} read back: {e}", a.out.display()))?;
    if read != info {
        return Err(format!("{} read back as {read:?}", a.out.display()));
    }
    println!(
        "wrote {} ({} bytes): {} (mean free paths of the densest channel); baked in \
         {seconds:.1} s on {threads} threads; read back and validated",
        a.out.display(),
        bytes.len(),
        baked_summary(&info)
    );
    Ok(())
}

/// What a baked-table file records, for `bake-material` and `check`.
fn baked_summary(i: &translucent::baked::FileInfo) -> String {
    let m = &i.material;
    format!(
        "baked table, σt {:?}, albedo {:?}, g {}, η {}, {} samples, r_max {}",
        m.sigma_t, m.albedo, m.g, m.eta, i.samples, i.r_max
    )
}

/// An agreement as "median % / worst % / weighted %".
fn agreement_cell(x: baker::baked::Agreement) -> String {
    format!(
        "{:.1} % / {:.1} % / {:.1} %",
        100.0 * x.median,
        100.0 * x.worst,
        100.0 * x.weighted
    )
}

fn baked_accuracy(a: BakedAccuracyArgs) -> Result<(), String> {
    use baker::baked::{self as bk, agreement};
    use baker::double_accuracy as da;
    use translucent::baked::{Baked, default_r_max};
    if let Some(s) = &a.sigma_t {
        return baked_accuracy_channels(&a, s);
    }
    if a.line {
        return baked_accuracy_line(&a);
    }
    let list = energy_materials(&a.material)?;
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let full = translucent::Options::default();
    // The evaluation baked from: the default's unless `--samples` says otherwise (then it has
    // a column of its own).
    let own_source = a.samples != full.samples;
    let source = translucent::Options {
        samples: a.samples,
        ..full
    };
    let double_only = translucent::Options {
        multiple: false,
        ..source
    };
    let geometries = da::cases(a.cases, a.seed);
    println!(
        "Baked tables (`translucent::baked`, {} grid, {} 16-bit log codes, {} KiB, fitted to the cells' centres) against their sources (the evaluation at {} samples): \
         pointwise at {} seeded geometries per material (`double-accuracy`'s distribution, seed \
         {}; median / worst |baked/source − 1| where the source is ≥ 1e−3 of its largest, and \
         Σ|baked − source| / Σ source), the double-only bake against the exact double \
         scattering (`baker::exact`, Tolerance::FINE) beside the default evaluation's, and \
         orders ≥ 2 integrated over the surface and the hemisphere (as `baker energy`).\n",
        a.grid.name(),
        a.grid.len(),
        a.grid.len() * 2 / 1024,
        a.samples,
        a.cases,
        a.seed
    );
    let (src_head, src_rule) = if own_source {
        (
            format!(" double: source ({} samples) / exact |", a.samples),
            "---|",
        )
    } else {
        (String::new(), "")
    };
    println!(
        "| α, g, η, θi | r_max (mfp) | bake s | orders ≥ 2: baked / source (median / worst / weighted) | the same at r ≥ 0.5 mfp | double: baked / exact | double: default / exact |{src_head} R≥2 baked / source | ∫\\|baked − source\\| / R≥2 source | R≥2 baked / simulator | R≥2 source / simulator |"
    );
    println!("|---|---|---|---|---|---|---|{src_rule}---|---|---|---|");
    // Per material, where the double-only bake's error lives (printed after the table).
    let mut located = Vec::new();
    for [albedo, g, eta, theta] in list {
        let p = baker::compare::grey_unit(albedo, g, eta);
        let r_max = default_r_max(&p);
        let label = format!("baked-accuracy {albedo},{g},{eta},{theta}");
        let (table, bake_seconds) = timed_bake(
            &p,
            &source,
            a.grid,
            r_max,
            threads,
            format!("{label}: bake"),
            a.quiet,
        );
        let (table2, _) = timed_bake(
            &p,
            &double_only,
            a.grid,
            r_max,
            threads,
            format!("{label}: double-only bake"),
            a.quiet,
        );
        let b =
            Baked::new(&table, r_max, [1.0; 3], g as f32, eta as f32).map_err(|e| e.to_string())?;
        let b2 = Baked::new(&table2, r_max, [1.0; 3], g as f32, eta as f32)
            .map_err(|e| e.to_string())?;
        let cases = bk::with_material(&geometries, albedo, g, eta);
        let mut report = progress_printer(format!("{label}: exact"), "cases", a.quiet);
        let rows = baker::parallel::map(
            cases.len(),
            threads,
            |i| {
                let c = &cases[i];
                let geo = da::kernel_geometry(c);
                // The default's double scattering is the full evaluation's (the same
                // integral with or without orders ≥ 3).
                let e = p.evaluate(&geo, &full);
                let d = e.double[0];
                let src = if own_source {
                    p.evaluate(&geo, &source)
                } else {
                    e
                };
                let exact = baker::exact::double(
                    &c.channel(),
                    &c.geometry(),
                    baker::exact::Tolerance::FINE,
                )
                .total();
                (
                    (bk::baked_at(&b, c), f64::from(src.orders_ge2()[0])),
                    (bk::baked_at(&b2, c), exact),
                    (f64::from(d), exact),
                    (f64::from(src.double[0]), exact),
                )
            },
            |d, n| report(d as u64, n as u64, 0.0),
        );
        // The same beyond half a mean free path from the entry point.
        let far: Vec<(f64, f64)> = rows
            .iter()
            .zip(&cases)
            .filter(|(_, c)| c.r >= 0.5)
            .map(|(r, _)| r.0)
            .collect();
        let far = agreement(&far);
        let (all, dbl, dflt, src) = (
            agreement(&rows.iter().map(|r| r.0).collect::<Vec<_>>()),
            agreement(&rows.iter().map(|r| r.1).collect::<Vec<_>>()),
            agreement(&rows.iter().map(|r| r.2).collect::<Vec<_>>()),
            agreement(&rows.iter().map(|r| r.3).collect::<Vec<_>>()),
        );
        // Baked, source and |baked − source| over the surface and the hemisphere.
        let [e_baked, e_source, l1] = bk::surface_integrals(theta, threads, |geo| {
            let (x, y) = (
                f64::from(b.evaluate(geo)[0]),
                f64::from(p.evaluate(geo, &source).orders_ge2()[0]),
            );
            [x, y, (x - y).abs()]
        });
        let (vs_sim, src_sim) = if a.photons > 0 {
            let s = simulated_totals([albedo, g, eta, theta], a.photons, threads)?;
            let truth = s.analog[1].value + s.ge3[0].value;
            (
                format!("{:.3}", e_baked / truth),
                format!("{:.3}", e_source / truth),
            )
        } else {
            ("–".into(), "–".into())
        };
        let f = agreement_cell;
        // The source's own double scattering against exact, where it is not the default.
        let src_cell = if own_source {
            format!(" {} |", f(src))
        } else {
            String::new()
        };
        println!(
            "| {albedo}, {g}, {eta}, {theta}° | {r_max:.0} | {bake_seconds:.1} | {} | {} ({} cases) | {} | {} |{src_cell} {:.4} | {:.1} % | {vs_sim} | {src_sim} |",
            f(all),
            f(far),
            far.counted,
            f(dbl),
            f(dflt),
            e_baked / e_source,
            100.0 * l1 / e_source
        );
        // The pointwise cases carry their own incidence angles: one line per (α, g, η).
        if located.iter().any(|(m, _, _)| *m == [albedo, g, eta]) {
            continue;
        }
        let doubles: Vec<(f64, f64)> = rows.iter().map(|r| r.1).collect();
        let defaults: Vec<(f64, f64)> = rows.iter().map(|r| r.2).collect();
        let misses: Vec<f64> = cases.iter().map(da::Case::miss).collect();
        let (near, beyond, share) = bk::split_agreement(&doubles, &misses, NEAR_SINGULAR);
        let (d_near, d_beyond, d_share) = bk::split_agreement(&defaults, &misses, NEAR_SINGULAR);
        let pct =
            |x: bk::Agreement| format!("{:.1} % / {:.1} %", 100.0 * x.median, 100.0 * x.worst);
        let line = format!(
            "| {albedo}, {g}, {eta} | {} / {} | {} ({}) | {:.0} % ({:.0} %) | {} ({}) |",
            near.counted,
            beyond.counted,
            pct(near),
            pct(d_near),
            100.0 * share,
            100.0 * d_share,
            pct(beyond),
            pct(d_beyond)
        );
        let mut worst = String::new();
        for (i, part) in bk::largest_errors(&doubles, a.worst) {
            let (c, (x, y)) = (&cases[i], doubles[i]);
            worst += &format!(
                "- {albedo}, {g}, {eta}: θi {:.1}°, θo {:.1}°, θs {:.1}°, r {:.3}, φo {:.1}°, miss {:.3}: baked / exact {:.3}, {:.1} % of Σ|baked − exact|\n",
                c.theta_i,
                c.theta_o,
                c.theta_s,
                c.r,
                c.phi_o,
                misses[i],
                x / y,
                100.0 * part
            );
        }
        located.push(([albedo, g, eta], line, worst));
    }
    println!(
        "\nWhere the double-only bake's error against the exact double scattering lives (the \
         default evaluation's in brackets): the cases whose refracted incident and exit rays pass \
         within {NEAR_SINGULAR} mean free paths of each other (near the singular set of double \
         scattering) and the others, median / worst |model/exact − 1| (cases ≥ 1e−3 of the \
         largest in their group), and the near cases' share of Σ|model − exact|.\n"
    );
    println!(
        "| α, g, η | cases near / beyond | near: median / worst | near: share of the error | beyond: median / worst |"
    );
    println!("|---|---|---|---|---|");
    for (_, line, _) in &located {
        println!("{line}");
    }
    if a.worst > 0 {
        println!(
            "\nPer material, the {} cases carrying most of the double-only bake's Σ|baked − exact|:\n",
            a.worst
        );
        for (_, _, worst) in &located {
            print!("{worst}");
        }
    }
    Ok(())
}

/// `baked-accuracy --line`: each material baked and looked up against its source at exit
/// points `(x, y)` beside the singular line `y = 0` that a camera along the normal sees
/// (`--line`'s help).
fn baked_accuracy_line(a: &BakedAccuracyArgs) -> Result<(), String> {
    use translucent::baked::{Baked, default_r_max};
    use translucent::{Geometry, Options, Vec3};
    const ALONG: [f32; 6] = [0.1, 0.3, 0.6, 1.0, 2.0, 3.0];
    const ACROSS: [f32; 7] = [0.005, 0.01, 0.02, 0.03, 0.06, 0.1, 0.2];
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let full = Options::default();
    println!(
        "Baked tables across the singular line of a camera along the normal: baked / source \
         (orders ≥ 2) at the exit point (x, y) mean free paths from the entry point, x \
         downstream in the plane of incidence, y across it (on y = 0 the exit ray followed \
         back meets the refracted beam); the source's value in brackets.\n"
    );
    for [albedo, g, eta, theta] in energy_materials(&a.material)? {
        let p = baker::compare::grey_unit(albedo, g, eta);
        let r_max = default_r_max(&p);
        let label = format!("baked-accuracy --line {albedo},{g},{eta},{theta}");
        let (table, _) = timed_bake(
            &p,
            &full,
            a.grid,
            r_max,
            threads,
            format!("{label}: bake"),
            a.quiet,
        );
        let b =
            Baked::new(&table, r_max, [1.0; 3], g as f32, eta as f32).map_err(|e| e.to_string())?;
        let t = (theta as f32).to_radians();
        let wi = Vec3::new(t.sin(), 0.0, -t.cos());
        println!("{albedo}, {g}, {eta}, θi {theta}°:\n");
        let head: Vec<String> = ALONG.iter().map(|x| format!("x = {x}")).collect();
        println!("| y | {} |", head.join(" | "));
        println!("|---|{}", "---|".repeat(ALONG.len()));
        for y in ACROSS {
            let cells: Vec<String> = ALONG
                .iter()
                .map(|&x| {
                    let geo = Geometry {
                        xi: Vec3::ZERO,
                        wi,
                        xo: Vec3::new(x, y, 0.0),
                        wo: Vec3::Z,
                        n: Vec3::Z,
                    };
                    let source = p.evaluate(&geo, &full).orders_ge2()[0];
                    format!("{:.3} ({source:.2e})", b.evaluate(&geo)[0] / source)
                })
                .collect();
            println!("| {y} | {} |", cells.join(" | "));
        }
        println!();
    }
    Ok(())
}

/// `baked-accuracy --sigma-t`: each material with channels of different extinction, baked and
/// looked up against its source channel by channel at the seeded geometries (their distances
/// taken in mean free paths of the densest channel, so that the thinner channels see shorter
/// ones).
fn baked_accuracy_channels(a: &BakedAccuracyArgs, sigma: &str) -> Result<(), String> {
    use baker::baked::{self as bk, agreement};
    use baker::double_accuracy as da;
    use translucent::baked::{Baked, default_r_max};
    let sigma_t = parse_channels(sigma, "--sigma-t")?;
    let top = sigma_t.iter().fold(0.0f32, |m, &s| m.max(s));
    let list = energy_materials(&a.material)?;
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let full = translucent::Options::default();
    let geometries = da::cases(a.cases, a.seed);
    println!(
        "Baked tables with channels of different extinction (σt = {sigma_t:?}; one distance \
         axis in mean free paths of the densest channel) against their sources, channel by \
         channel at {} seeded geometries per material (`double-accuracy`'s distribution, seed \
         {}, distances in mean free paths of the densest channel): median / worst \
         |baked/source − 1| where the source is ≥ 1e−3 of the channel's largest, and \
         Σ|baked − source| / Σ source.\n",
        a.cases, a.seed
    );
    println!(
        "| α, g, η | r_max (mfp of the densest) | bake s | channel 0 | channel 1 | channel 2 |"
    );
    println!("|---|---|---|---|---|---|");
    let mut done: Vec<[f64; 3]> = Vec::new();
    for [albedo, g, eta, _] in list {
        // The incidence angle plays no part here (the cases have their own).
        if done.contains(&[albedo, g, eta]) {
            continue;
        }
        done.push([albedo, g, eta]);
        let m = translucent::Material {
            sigma_t,
            albedo: [albedo as f32; 3],
            g: g as f32,
            eta: eta as f32,
        };
        let p = translucent::Prepared::new(
            &m,
            &translucent::default_density(),
            &translucent::extrapolate::default_coefficients(),
            &translucent::default_profiles(),
        );
        let r_max = default_r_max(&p);
        let label = format!("baked-accuracy {albedo},{g},{eta}, σt {sigma}");
        let (table, bake_seconds) = timed_bake(
            &p,
            &full,
            a.grid,
            r_max,
            threads,
            format!("{label}: bake"),
            a.quiet,
        );
        let b = Baked::new(&table, r_max, sigma_t, m.g, m.eta).map_err(|e| e.to_string())?;
        let cases = bk::with_material(&geometries, albedo, g, eta);
        let pairs: Vec<([f32; 3], [f32; 3])> = cases
            .iter()
            .map(|c| {
                let mut geo = da::kernel_geometry(c);
                geo.xi /= top;
                geo.xo /= top;
                (b.evaluate(&geo), p.evaluate(&geo, &full).orders_ge2())
            })
            .collect();
        let column = |k: usize| {
            agreement_cell(agreement(
                &pairs
                    .iter()
                    .map(|(b, s)| (f64::from(b[k]), f64::from(s[k])))
                    .collect::<Vec<_>>(),
            ))
        };
        println!(
            "| {albedo}, {g}, {eta} | {r_max:.0} | {bake_seconds:.1} | {} | {} | {} |",
            column(0),
            column(1),
            column(2)
        );
    }
    Ok(())
}

/// The simulator's totals for `[α, g, η, θi]` with `photons` photons (seed 7): the energy
/// closure's reference run.
fn simulated_totals(
    [albedo, g, eta, theta]: [f64; 4],
    photons: u64,
    threads: usize,
) -> Result<sim::AngleResult, String> {
    let cfg = sim::Config::totals(sim::Material { albedo, g, eta }, theta, photons, 7, threads);
    let out = sim::run(&cfg, |_, _, _| {})?;
    out.angles
        .into_iter()
        .next()
        .ok_or_else(|| "the simulator returned no incidence angle".to_string())
}

fn energy_closure(a: EnergyArgs) -> Result<(), String> {
    use baker::dipole::{BetterDipole, ClassicalDipole, Medium};
    use baker::energy;
    let list = energy_materials(&a.material)?;
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let double_model = a.double.model();
    let resolution = if a.fine {
        energy::Resolution::BASE.doubled()
    } else {
        energy::Resolution::BASE
    };
    println!(
        "| α, g, η, θi | R₂ true | R≥3 true | R₂ kernel / true | R≥3 profile / true | R≥3 paper / true | R≥2 profile / true | R≥2 paper / true | classical dipole / R≥2 | better dipole / R≥2 | radial bins ≥ 1 %: worst (its σ), beyond 5 % + 3σ | sector shares (bands ≥ 5 %): worst (σ), beyond | exit directions ≥3: profile | without tilt | noise |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for [albedo, g, eta, theta] in list {
        let s = &simulated_totals([albedo, g, eta, theta], a.photons, threads)?;
        let (r2, r3) = (s.analog[1], s.ge3[0]);
        let p = baker::compare::grey_unit(albedo, g, eta);
        let integrate = |model, azimuth| {
            let o = options_for(model, translucent::Options::default().samples, double_model);
            energy::kernel_profile(&p, theta, &o, resolution, azimuth, threads)
        };
        let profile = integrate(translucent::MultipleModel::Profile, true);
        let kp = profile.total();
        let kq = integrate(translucent::MultipleModel::Paper, false).total();
        let bins = energy::radial_deviation(&profile, s, 0.05);
        let shares = energy::sector_share_deviation(&profile, s, 0.05);
        let [dt, dn, noise] = energy::exit_direction_distances(&p, theta, s, threads);
        let medium = Medium {
            sigma_t: 1.0,
            albedo,
            g,
            eta,
        };
        let cos_i = theta.to_radians().cos();
        let (cd, bd) = (ClassicalDipole::new(&medium), BetterDipole::new(&medium));
        let cl: f64 = energy::symmetric_profile(|r, mu| cd.bssrdf(r, cos_i, mu))
            .iter()
            .sum();
        let be: f64 = energy::symmetric_profile(|r, mu| bd.bssrdf(r, cos_i, mu))
            .iter()
            .sum();
        let r23 = r2.value + r3.value;
        println!(
            "| {albedo}, {g}, {eta}, {theta}° | {:.5} ± {:.5} | {:.5} ± {:.5} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} (σ {:.3}), {}/{} | {:.3} (σ {:.3}), {}/{} | {dt:.4} | {dn:.4} | {noise:.4} |",
            r2.value,
            r2.stderr,
            r3.value,
            r3.stderr,
            kp[0] / r2.value,
            kp[1] / r3.value,
            kq[1] / r3.value,
            (kp[0] + kp[1]) / r23,
            (kq[0] + kq[1]) / r23,
            cl / r23,
            be / r23,
            bins.worst,
            bins.sigma,
            bins.over,
            bins.cells,
            shares.worst,
            shares.sigma,
            shares.over,
            shares.cells
        );
    }
    Ok(())
}

/// The `.tbl` and `.blob` files under `dir` (and its sub-folders), sorted.
fn tables_in(dir: &std::path::Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            tables_in(&p, out)?;
        } else if p
            .extension()
            .is_some_and(|x| x == "tbl" || x == "blob" || x == "baked")
        {
            out.push(p);
        }
    }
    Ok(())
}

fn check(a: CheckArgs) -> Result<(), String> {
    use translucent::table::{Kind, Table};
    let roots = if a.paths.is_empty() {
        vec![PathBuf::from("tables")]
    } else {
        a.paths
    };
    let mut files = Vec::new();
    for p in roots {
        if p.is_dir() {
            tables_in(&p, &mut files)?;
        } else {
            files.push(p);
        }
    }
    if files.is_empty() {
        return Err("no .tbl, .blob or .baked files to check".into());
    }
    let mut bad = 0;
    for f in &files {
        let bytes = std::fs::read(f).map_err(|e| format!("{}: {e}", f.display()))?;
        if f.extension().is_some_and(|x| x == "baked") {
            match translucent::baked::read_file(&bytes) {
                Ok(i) => println!(
                    "ok   {} ({} bytes): {}",
                    f.display(),
                    bytes.len(),
                    baked_summary(&i)
                ),
                Err(e) => {
                    bad += 1;
                    println!("BAD  {}: {e}", f.display());
                }
            }
            continue;
        }
        if f.extension().is_some_and(|x| x == "blob") {
            match translucent::Scene::try_from_bytes(&bytes) {
                Ok(s) => {
                    let names: Vec<&str> = (0..s.len())
                        .filter_map(|i| s.material(i).ok().map(|m| m.name))
                        .collect();
                    let made_by = s.density(0).map_or("", |d| d.table().provenance());
                    println!(
                        "ok   {} ({} bytes): scene, {} materials ({}), {} tables (density and profiles); made by: {made_by}",
                        f.display(),
                        bytes.len(),
                        s.len(),
                        names.join(", "),
                        s.table_count()
                    );
                }
                Err(e) => {
                    bad += 1;
                    println!("BAD  {}: {e}", f.display());
                }
            }
            continue;
        }
        let result = Table::try_from_bytes(&bytes).and_then(|t| {
            match t.header().kind {
                Kind::Density => translucent::DensityTable::try_from_bytes(&bytes).map(|_| ()),
                Kind::Coefficients => {
                    translucent::CoefficientTable::try_from_bytes(&bytes).map(|_| ())
                }
                Kind::Profile => translucent::ProfileTable::try_from_bytes(&bytes).map(|_| ()),
            }?;
            Ok(t)
        });
        match result {
            Ok(t) => {
                let h = t.header();
                let dims: Vec<String> = h.axes[..h.axis_count as usize]
                    .iter()
                    .map(|x| x.count.to_string())
                    .collect();
                println!(
                    "ok   {} ({} bytes): {:?}, {} nodes x {} channels; made by: {}",
                    f.display(),
                    bytes.len(),
                    h.kind,
                    dims.join(" x "),
                    h.channel_count,
                    t.provenance()
                );
            }
            Err(e) => {
                bad += 1;
                println!("BAD  {}: {e}", f.display());
            }
        }
    }
    if bad > 0 {
        return Err(format!("{bad} of {} tables invalid", files.len()));
    }
    Ok(())
}

fn report(a: ReportArgs) -> Result<(), String> {
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let mut opts = baker::report::Options::new(a.quick, threads);
    if let Some(p) = a.photons {
        if p == 0 {
            return Err("--photons must be positive".into());
        }
        opts.photons = p;
    }
    opts.class = a.class;
    if let Some(t) = a.theta_i {
        if t.is_empty() || t.iter().any(|x| !(0.0..90.0).contains(x)) {
            return Err(format!("--theta-i {t:?}: angles must lie in [0, 90)"));
        }
        opts.theta_i = Some(t);
    }
    if opts.cases().is_empty() {
        return Err(format!(
            "report: no case of class {:?} (classes: paper, isotropic/backward, forward)",
            opts.class.as_deref().unwrap_or("")
        ));
    }
    let md = baker::report::run(&opts, &a.out, &mut Progress::new("report", "cases", false))?;
    println!("{md}");
    println!("wrote {}", a.out.display());
    Ok(())
}

fn render_beam(a: RenderBeamArgs) -> Result<(), String> {
    use baker::render::{BeamOptions, render_beam};
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let mut o = BeamOptions::preset(&a.preset, threads).ok_or_else(|| {
        format!(
            "--preset: expected fig7, fig1 or fig8, found {:?}",
            a.preset
        )
    })?;
    if a.quick {
        o = o.quick();
    }
    let three = |name: &str, v: Option<Vec<f64>>, into: &mut [f64; 3]| -> Result<(), String> {
        match v {
            Some(v) if v.len() == 3 => {
                into.copy_from_slice(&v);
                Ok(())
            }
            Some(v) => Err(format!(
                "--{name}: expected three values (r,g,b), found {}",
                v.len()
            )),
            None => Ok(()),
        }
    };
    three("sigma-t", a.sigma_t, &mut o.sigma_t)?;
    three("albedo", a.albedo, &mut o.albedo)?;
    o.g = a.g.unwrap_or(o.g);
    o.eta = a.eta.unwrap_or(o.eta);
    o.theta_i_deg = a.theta_i.unwrap_or(o.theta_i_deg);
    o.camera_deg = a.camera.unwrap_or(o.camera_deg);
    o.half_width = a.half_width.unwrap_or(o.half_width);
    o.pixels = a.pixels.unwrap_or(o.pixels);
    o.supersample = a.supersample.unwrap_or(o.supersample);
    o.photons = a.photons.unwrap_or(o.photons);
    o.seed = a.seed.unwrap_or(o.seed);
    o.baked = if a.no_baked { Vec::new() } else { a.grid };
    let command = as_invoked();
    let beam = render_beam(
        &o,
        &mut Progress::new("render-beam", "reference batches", false),
    )?;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let png = beam.png()?;
    sim::file::write_atomic(&a.out.join("beam.png"), &png).map_err(|e| format!("beam.png: {e}"))?;
    let md = beam.summary(&command, "beam.png");
    write_summary(&a.out, &md)
}

/// The command as given, every override in it (for the summaries' "Produced by").
fn as_invoked() -> String {
    format!(
        "cargo run --release -p baker -- {}",
        std::env::args().skip(1).collect::<Vec<_>>().join(" ")
    )
}

/// Writes `md` as `summary.md` in `out`, prints it and where it went.
fn write_summary(out: &std::path::Path, md: &str) -> Result<(), String> {
    sim::file::write_atomic(&out.join("summary.md"), md.as_bytes())
        .map_err(|e| format!("summary.md: {e}"))?;
    println!("{md}");
    println!("wrote {}", out.display());
    Ok(())
}

fn render_objects(a: RenderArgs) -> Result<(), String> {
    use baker::objects::{ObjectOptions, png, render_objects, summary};
    let threads = a.threads.unwrap_or_else(default_threads).max(1);
    let mut o = ObjectOptions::paper(threads);
    if a.quick {
        o = o.quick();
    }
    if !a.scene.is_empty() {
        o.scenes
            .retain(|s| a.scene.iter().any(|w| s.name.contains(w.as_str())));
        if o.scenes.is_empty() {
            return Err(format!("--scene: no scene matches {:?}", a.scene));
        }
    }
    o.pixels = a.pixels.unwrap_or(o.pixels);
    o.model_spp = a.model_spp.unwrap_or(o.model_spp);
    o.reference_spp = a.reference_spp.unwrap_or(o.reference_spp);
    o.seed = a.seed.unwrap_or(o.seed);
    let command = as_invoked();
    let all = render_objects(&o, &mut Progress::new("render", "scenes", false))?;
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let mut images = Vec::new();
    for shape in ["sphere", "slab"] {
        let rows: Vec<_> = all
            .iter()
            .filter(|s| s.scene.name.starts_with(shape))
            .collect();
        if rows.is_empty() {
            continue;
        }
        let name = format!("{shape}.png");
        let bytes = png(&rows, o.pixels)?;
        sim::file::write_atomic(&a.out.join(&name), &bytes).map_err(|e| format!("{name}: {e}"))?;
        images.push(name);
    }
    let refs: Vec<&str> = images.iter().map(String::as_str).collect();
    let md = summary(&o, &all, &command, &refs);
    write_summary(&a.out, &md)
}
