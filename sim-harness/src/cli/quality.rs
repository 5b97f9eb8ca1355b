//! `budge-sim quality`: the grasp oracle on a saved heap, or on one mesh on the floor.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{io_err, SimError};
use crate::geometry::{heap_scene, single_mesh_state};
use crate::grasp::{
    evaluate_with_metric, BestGrasp, FerrariCannyConfig, GraspConfig, QualityMetric,
};
use crate::objects::Library;
use crate::state::{BinSpec, HeapState};

/// `--size` without a value: a 6 cm object, metres.
const DEFAULT_MESH_SIZE: f32 = 0.06;
/// `--density` without a value: water, kg/m³.
const DEFAULT_MESH_DENSITY: f32 = 1000.0;

/// Arguments of `budge-sim quality`.
#[derive(Clone, Debug, clap::Args)]
pub struct QualityArgs {
    /// Heap file to score.
    #[arg(long, required_unless_present = "mesh", conflicts_with = "mesh")]
    pub heap: Option<PathBuf>,
    /// Instead of a heap: one OBJ mesh (its convex pieces are the OBJ's objects, or its
    /// hull), resting on the floor of the default bin at its centre.
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// With --mesh: longest bounding-box side of the mesh, metres [default: 0.06].
    #[arg(long, requires = "mesh")]
    pub size: Option<f32>,
    /// With --mesh: the mesh's rotation before it is set down, a quaternion "x,y,z,w".
    #[arg(long, value_delimiter = ',', requires = "mesh")]
    pub pose: Option<Vec<f32>>,
    /// With --mesh: density, kg/m³ [default: 1000].
    #[arg(long, requires = "mesh")]
    pub density: Option<f32>,
    /// Seed of grasp sampling and perturbations (default: the heap's seed; 0 with --mesh).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Print the full result as JSON (format version in the output) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Folder of OBJ meshes (default: the folder the heap file records, else the bundled
    /// assets); every mesh the heap uses must match the content hash it records.
    #[arg(long, conflicts_with = "mesh")]
    pub assets: Option<PathBuf>,
    /// What the grasps are scored by: robust wrench resistance (the study's metric) or the
    /// mean Ferrari–Canny ε over the same perturbed trials (parallel-jaw grasps only).
    #[arg(long, value_enum, default_value_t = MetricName::WrenchResistance)]
    pub metric: MetricName,
    /// With --metric ferrari-canny: point contacts, no soft-finger torsion.
    #[arg(long)]
    pub hard_fingers: bool,
    /// With --metric ferrari-canny: factor on torques, 1/m [default: 1 / the object's
    /// largest vertex distance from its centre of mass].
    #[arg(long)]
    pub torque_scaling: Option<f64>,
}

/// `--metric` values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MetricName {
    /// Fraction of perturbed trials that hold the object against gravity.
    WrenchResistance,
    /// Mean Ferrari–Canny ε over the perturbed trials.
    FerrariCanny,
}

impl QualityArgs {
    /// The metric the arguments ask for; refuses the ε options without `--metric ferrari-canny`.
    pub fn quality_metric(&self) -> Result<QualityMetric, SimError> {
        match self.metric {
            MetricName::WrenchResistance => {
                if self.hard_fingers || self.torque_scaling.is_some() {
                    return Err(SimError::InvalidParameter(
                        "--hard-fingers and --torque-scaling go with --metric ferrari-canny".into(),
                    ));
                }
                Ok(QualityMetric::WrenchResistance)
            }
            MetricName::FerrariCanny => Ok(QualityMetric::FerrariCanny(FerrariCannyConfig {
                soft_fingers: !self.hard_fingers,
                torque_scaling: self.torque_scaling,
            })),
        }
    }
}

impl QualityArgs {
    /// Arguments scoring the heap file `heap` with the defaults.
    pub fn for_heap(heap: PathBuf) -> Self {
        Self {
            heap: Some(heap),
            mesh: None,
            size: None,
            pose: None,
            density: None,
            seed: None,
            json: false,
            assets: None,
            metric: MetricName::WrenchResistance,
            hard_fingers: false,
            torque_scaling: None,
        }
    }
}

/// The scene to score: a saved heap (with its μ), or one mesh on the floor; the path names it
/// in errors and in the table.
fn scene_of(args: &QualityArgs) -> Result<(PathBuf, HeapState, Library, GraspConfig), SimError> {
    // Checked here: clap's `requires = "mesh"` lets `--heap H --size S` through.
    if args.mesh.is_none() {
        for (given, name) in [
            (args.size.is_some(), "--size"),
            (args.density.is_some(), "--density"),
            (args.pose.is_some(), "--pose"),
        ] {
            if given {
                return Err(SimError::InvalidParameter(format!(
                    "{name} describes the object of --mesh; a heap file records its own"
                )));
            }
        }
    }
    if let Some(mesh) = &args.mesh {
        let bad = |message: String| SimError::Mesh {
            path: mesh.clone(),
            message,
        };
        if mesh.extension().is_none_or(|x| x != "obj") {
            return Err(bad("not an .obj file".into()));
        }
        let folder = mesh
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = mesh
            .file_stem()
            .and_then(|n| n.to_str())
            .ok_or_else(|| bad("the file name is not UTF-8".into()))?;
        if !mesh.is_file() {
            return Err(bad("no such file".into()));
        }
        let lib = Library::open(folder)?;
        let rotation = match args.pose.as_deref() {
            None => [0.0, 0.0, 0.0, 1.0],
            Some([x, y, z, w]) => [*x, *y, *z, *w],
            Some(_) => {
                return Err(SimError::InvalidParameter(
                    "--pose takes four numbers x,y,z,w".into(),
                ))
            }
        };
        let state = single_mesh_state(
            &lib,
            name,
            args.size.unwrap_or(DEFAULT_MESH_SIZE),
            rotation,
            BinSpec::default(),
            args.density.unwrap_or(DEFAULT_MESH_DENSITY),
        )?;
        return Ok((mesh.clone(), state, lib, GraspConfig::default()));
    }
    let heap = args
        .heap
        .clone()
        .ok_or_else(|| SimError::InvalidParameter("give --heap FILE or --mesh FILE.obj".into()))?;
    let state = HeapState::load(&heap)?;
    let lib = Library::for_state(args.assets.as_deref(), &state)?;
    // The heap's own μ, as the study scored it, so a recorded Q* replays from the heap file.
    let cfg = state.grasp_config(&GraspConfig::default());
    Ok((heap, state, lib, cfg))
}

/// `budge-sim quality`: per object the grasps sampled and kept, the best parallel-jaw and
/// suction quality and the overall best; then the heap's Q*_j, Q*_s, Q*_o.
pub fn run_quality(args: &QualityArgs, out: &mut dyn Write) -> Result<(), SimError> {
    let metric = args.quality_metric()?;
    let (path, state, lib, cfg) = scene_of(args)?;
    let seed = args.seed.unwrap_or(state.seed);
    let scene = heap_scene(&state, &lib, &path)?;
    let q = evaluate_with_metric(&scene, &cfg, seed, &metric).map_err(|e| SimError::BadFile {
        path: path.clone(),
        message: format!("grasp oracle: {e}"),
    })?;
    let err = io_err(&path);
    if args.json {
        let text = serde_json::to_string_pretty(&q)
            .map_err(|e| SimError::Internal(format!("quality to JSON: {e}")))?;
        writeln!(out, "{text}").map_err(&err)?;
        return Ok(());
    }
    let scored_by = match metric {
        QualityMetric::WrenchResistance => "",
        QualityMetric::FerrariCanny(_) => {
            ", Q = robust Ferrari–Canny ε (parallel jaw only, suction not scored)"
        }
    };
    writeln!(
        out,
        "{}: seed {seed}, {} objects{scored_by}",
        path.display(),
        q.objects.len()
    )
    .map_err(&err)?;
    writeln!(
        out,
        "{:>4} {:>9} {:>8} {:>6} {:>9} {:>8} {:>6} {:>7}",
        "id", "jaw_samp", "jaw_kept", "Q_jaw", "suc_samp", "suc_kept", "Q_suc", "Q_best"
    )
    .map_err(&err)?;
    for o in &q.objects {
        let best = o.best_overall().map_or(0.0, |b| b.quality);
        writeln!(
            out,
            "{:>4} {:>9} {:>8} {:>6.2} {:>9} {:>8} {:>6.2} {:>7.2}",
            o.id,
            o.parallel_jaw.sampled,
            o.parallel_jaw.kept,
            o.parallel_jaw.best_quality(),
            o.suction.sampled,
            o.suction.kept,
            o.suction.best_quality(),
            best
        )
        .map_err(&err)?;
    }
    let on = |b: &Option<BestGrasp>| b.map_or("-".to_string(), |b| b.object_id.to_string());
    writeln!(
        out,
        "Q*_j {:.2} (object {})  Q*_s {:.2} (object {})  Q*_o {:.2} (object {})",
        q.q_jaw,
        on(&q.best_jaw),
        q.q_suction,
        on(&q.best_suction),
        q.q_overall,
        on(&q.best_overall)
    )
    .map_err(&err)?;
    Ok(())
}
