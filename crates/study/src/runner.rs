//! Running a study: tasks of (field, block of realisations), parallel over realisations,
//! written atomically one file per task, resumable and shardable.

use crate::manifest::{write_atomic, Manifest};
use crate::study::{Study, TaskId};
use crate::tally::{DetectionRecord, Tally};
use crate::StudyError;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use wlmap_core::{Dimensionality, Reconstruction};
use wlmap_detect::{Detection, DetectionClass};
use wlmap_sim::FieldSimulator;

/// The results of one task, as written to `tasks/<file>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskResult {
    /// Configuration hash of the study that produced it.
    pub config_hash: String,
    /// Field id.
    pub field_id: u32,
    /// Block index.
    pub block: u64,
    /// Realisations [first, end).
    pub first: u64,
    /// End (exclusive).
    pub end: u64,
    /// One tally per method, in configuration order.
    pub tallies: Vec<Tally>,
}

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// `Some((i, n))`: only shard i of n (0-based).
    pub shard: Option<(usize, usize)>,
    /// Worker threads (None: rayon's default, all cores).
    pub threads: Option<usize>,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunSummary {
    /// Tasks computed now.
    pub computed: usize,
    /// Tasks found finished and skipped.
    pub skipped: usize,
    /// Tasks of this shard.
    pub shard_tasks: usize,
    /// Tasks of the whole study.
    pub total_tasks: usize,
}

/// Receives progress reports (the CLI draws a bar or prints lines).
pub trait Progress: Sync {
    /// Called when a task starts being processed (`done` tasks of `total` finished so far).
    fn task_started(&self, _task: &TaskId, _done: usize, _total: usize) {}
    /// Called after each task (computed or skipped).
    fn task_finished(&self, task: &TaskId, done: usize, total: usize, skipped: bool);
}

/// Progress that reports nothing.
pub struct NoProgress;

impl Progress for NoProgress {
    fn task_finished(&self, _: &TaskId, _: usize, _: usize, _: bool) {}
}

fn class_name(c: DetectionClass) -> &'static str {
    match c {
        DetectionClass::True => "true",
        DetectionClass::False => "false",
        DetectionClass::DiscardedEdge => "discarded",
        DetectionClass::BeyondZMax => "beyond_z_max",
    }
}

/// Everything one method produced on one realisation.
struct MethodOutcome {
    detections: Vec<(Detection, DetectionClass)>,
    map: Option<Vec<f64>>,
}

impl Study {
    /// Runs the study's tasks (or one shard of them) into `dir`: creates `dir` (its parent must
    /// exist), writes `manifest.json` (or checks that an existing one has this configuration),
    /// skips tasks whose file exists with this configuration hash, and writes each computed
    /// task atomically to `dir/tasks/`.
    pub fn run(
        &self,
        dir: &Path,
        options: &RunOptions,
        progress: &dyn Progress,
    ) -> Result<RunSummary, StudyError> {
        if let Some((i, n)) = options.shard {
            if n == 0 || i >= n {
                return Err(StudyError::Config {
                    origin: "--shard".into(),
                    message: format!("shard {i}/{n}: expected i/N with 0 ≤ i < N"),
                });
            }
        }
        self.prepare_dir(dir)?;
        let tasks = self.shard_tasks(options.shard);
        let total_tasks = self.tasks().len();
        let pool = {
            let mut b = rayon::ThreadPoolBuilder::new();
            if let Some(t) = options.threads {
                b = b.num_threads(t.max(1));
            }
            b.build().map_err(|e| StudyError::Config {
                origin: "--threads".into(),
                message: e.to_string(),
            })?
        };
        let mut computed = 0;
        let mut skipped = 0;
        let mut sim: Option<FieldSimulator> = None;
        for (k, task) in tasks.iter().enumerate() {
            let path = dir.join("tasks").join(task.file_name());
            if self.task_done(&path) {
                skipped += 1;
                progress.task_finished(task, k + 1, tasks.len(), true);
                continue;
            }
            progress.task_started(task, k, tasks.len());
            let field = &self.fields[task.field_index];
            if sim.as_ref().map(|s| s.field().id) != Some(field.id) {
                sim = Some(FieldSimulator::new(&self.sim_config, field)?);
            }
            let result = pool.install(|| self.run_task(task, sim.as_ref().expect("set above")))?;
            let json = serde_json::to_vec(&result).expect("task results serialise");
            write_atomic(&path, &json)?;
            computed += 1;
            progress.task_finished(task, k + 1, tasks.len(), false);
        }
        Ok(RunSummary {
            computed,
            skipped,
            shard_tasks: tasks.len(),
            total_tasks,
        })
    }

    fn prepare_dir(&self, dir: &Path) -> Result<(), StudyError> {
        if let Some(parent) = dir.parent() {
            if !parent.as_os_str().is_empty() && !parent.is_dir() {
                return Err(StudyError::io(dir, "parent directory does not exist"));
            }
        }
        std::fs::create_dir_all(dir.join("tasks")).map_err(|e| StudyError::io(dir, e))?;
        let manifest = Manifest::of(self);
        let mpath = dir.join("manifest.json");
        if mpath.exists() {
            let old = Manifest::read(dir)?;
            if old.config_hash != manifest.config_hash {
                return Err(StudyError::Results {
                    path: dir.display().to_string(),
                    message: format!(
                        "holds results of a different configuration (\"{}\", hash {}…) than this one (\"{}\", hash {}…); use another directory",
                        old.name,
                        &old.config_hash[..12],
                        manifest.name,
                        &manifest.config_hash[..12]
                    ),
                });
            }
        } else {
            let json = serde_json::to_vec_pretty(&manifest).expect("manifest serialises");
            write_atomic(&mpath, &json)?;
        }
        Ok(())
    }

    fn task_done(&self, path: &PathBuf) -> bool {
        std::fs::read(path)
            .ok()
            .and_then(|b| serde_json::from_slice::<TaskResult>(&b).ok())
            .is_some_and(|t| t.config_hash == self.hash && t.tallies.len() == self.methods.len())
    }

    /// Computes one task: realisations in parallel, then folded in realisation order.
    pub fn run_task(&self, task: &TaskId, sim: &FieldSimulator) -> Result<TaskResult, StudyError> {
        let seed = self.config.study.seed;
        let mean_map = self.wants_mean_map(task.field_id);
        let outcomes: Vec<Vec<MethodOutcome>> = (task.first..task.end)
            .into_par_iter()
            .map(|r| self.run_realisation(sim, seed, r, mean_map))
            .collect::<Result<_, _>>()?;
        let (nx, ny) = (self.survey.grid.nx, self.survey.grid.ny);
        let record = self.config.study.record_detections;
        let mut tallies: Vec<Tally> = self
            .methods
            .iter()
            .map(|_| {
                let mut t = Tally::new(nx, ny);
                if record {
                    t.detections = Some(Vec::new());
                }
                t
            })
            .collect();
        let zmax = self.config.classification.z_max;
        for (offset, per_method) in outcomes.into_iter().enumerate() {
            let r = task.first + offset as u64;
            for (t, out) in tallies.iter_mut().zip(per_method) {
                t.realisations += 1;
                let mut n_true = 0u64;
                let mut n_true_zcut = 0u64;
                let mut n_false = 0u64;
                for (d, class) in &out.detections {
                    t.hist_x.add(d.x);
                    t.hist_y.add(d.y);
                    let in_z = d.z.is_none_or(|z| z <= zmax);
                    match class {
                        DetectionClass::True => {
                            n_true += 1;
                            if in_z {
                                n_true_zcut += 1;
                            }
                            if let Some(z) = d.z {
                                t.hist_z_true.add(z);
                            }
                            let v = [d.x, d.y, d.z.unwrap_or(0.0), d.peak, d.sum];
                            for ((s, s2), x) in
                                t.true_sums.iter_mut().zip(t.true_sums_sq.iter_mut()).zip(v)
                            {
                                *s += x;
                                *s2 += x * x;
                            }
                        }
                        DetectionClass::False => {
                            n_false += 1;
                            t.false_detections += 1;
                            if in_z {
                                t.false_detections_zcut += 1;
                            }
                            if let Some(z) = d.z {
                                t.hist_z_false.add(z);
                            }
                        }
                        DetectionClass::DiscardedEdge | DetectionClass::BeyondZMax => {
                            t.discarded_edge += 1
                        }
                    }
                    if let Some(list) = t.detections.as_mut() {
                        list.push(DetectionRecord {
                            realisation: r,
                            x: d.x,
                            y: d.y,
                            z: d.z,
                            peak_x: Some(d.peak_x),
                            peak_y: Some(d.peak_y),
                            peak_z: d.peak_z,
                            peak: d.peak,
                            npix: d.npix,
                            sum: d.sum,
                            class: class_name(*class).to_string(),
                        });
                    }
                }
                t.true_detections += n_true;
                if n_true > 0 {
                    t.detected += 1;
                }
                if n_true_zcut > 0 {
                    t.detected_zcut += 1;
                }
                t.false_per_map.add(n_false as f64);
                if let Some(m) = out.map {
                    match t.map_sum.as_mut() {
                        Some(s) => s.iter_mut().zip(&m).for_each(|(a, b)| *a += b),
                        None => t.map_sum = Some(m),
                    }
                }
            }
        }
        Ok(TaskResult {
            config_hash: self.hash.clone(),
            field_id: task.field_id,
            block: task.block,
            first: task.first,
            end: task.end,
            tallies,
        })
    }

    /// One realisation: draw the noise once, give the same data to every method (2D methods
    /// get the projection of the same galaxies), reconstruct each distinct reconstructor once,
    /// detect, classify.
    fn run_realisation(
        &self,
        sim: &FieldSimulator,
        seed: u64,
        r: u64,
        mean_map: bool,
    ) -> Result<Vec<MethodOutcome>, StudyError> {
        let data3 = sim.realisation(seed, r);
        let data2 = data3.projected();
        let mut recs: Vec<Option<Reconstruction>> =
            (0..self.reconstructors.len()).map(|_| None).collect();
        let mut out = Vec::with_capacity(self.methods.len());
        for m in &self.methods {
            let slot = &mut recs[m.reconstruction];
            if slot.is_none() {
                let pr = &self.reconstructors[m.reconstruction];
                let data = match pr.method.dimensionality() {
                    Dimensionality::TwoD => &data2,
                    Dimensionality::ThreeD => &data3,
                };
                let rec = pr.plan.reconstruct(data).map_err(|e| StudyError::Method {
                    label: m.label.clone(),
                    source: e,
                })?;
                *slot = Some(rec);
            }
            let rec = slot.as_ref().expect("filled above");
            let dets = m.detector.detect(rec).map_err(|e| StudyError::Method {
                label: m.label.clone(),
                source: e,
            })?;
            let classes = self
                .classifier
                .classify(&dets, self.survey.grid.nx, self.survey.grid.ny);
            let detections = dets.into_iter().zip(classes.labels).collect();
            out.push(MethodOutcome {
                detections,
                map: mean_map.then(|| rec.map.iter().copied().collect()),
            });
        }
        Ok(out)
    }
}
