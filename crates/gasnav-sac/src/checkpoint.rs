//! Checkpoints in safetensors: weights named PyTorch-style, optimiser state,
//! temperature, RNG state, counters and optionally the replay buffer.
//!
//! Tensors: every network parameter under its name (`actor.conv0.weight`,
//! `q1.lstm.weight_hh_l0`, ...), Adam moments as `optim.{name}.exp_avg` /
//! `.exp_avg_sq`, and with the replay buffer `replay.frames`
//! `[capacity, c, h, w]` (F32), `replay.actions` (U32), `replay.rewards`
//! (F32), `replay.flags` (U8). Metadata (string map): `format`
//! (`gasnav-sac/1`), `trainer_config` and `state` (JSON). Files are written
//! to a temporary sibling, fsynced and renamed over the target.

use crate::adam::ScalarAdam;
use crate::environment::Environment;
use crate::environment::ObservationSpec;
use crate::error::{Result, SacError};
use crate::network::{Network, NetworkConfig};
use crate::replay::ReplayBuffer;
use crate::sac::SacAgent;
use crate::trainer::{LoopState, Trainer, TrainerConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use safetensors::tensor::{Dtype, TensorView};
use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

const FORMAT: &str = "gasnav-sac/1";

#[derive(serde::Serialize, serde::Deserialize)]
struct SavedState {
    loop_state: LoopState,
    rng: ChaCha8Rng,
    log_alpha: f32,
    alpha_adam: ScalarAdam,
    updates: u64,
    replay: Option<SavedReplay>,
}

#[derive(serde::Serialize, serde::Deserialize)]
struct SavedReplay {
    written: u64,
    open: bool,
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn io_err(path: &Path, source: std::io::Error) -> SacError {
    SacError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` atomically: temporary sibling, fsync, rename, fsync of the directory.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    let name = path
        .file_name()
        .ok_or_else(|| io_err(path, std::io::Error::other("path has no file name")))?;
    let mut tmp_name = name.to_os_string();
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = match dir {
        Some(d) => d.join(&tmp_name),
        None => tmp_name.into(),
    };
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)?;
        if let Some(d) = dir
            && let Ok(df) = std::fs::File::open(d)
        {
            // Best effort: not every platform can fsync a directory.
            let _ = df.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| io_err(path, e))
}

struct Owned {
    name: String,
    dtype: Dtype,
    shape: Vec<usize>,
    data: Vec<u8>,
}

fn collect_networks(agent: &SacAgent, out: &mut Vec<Owned>) {
    for (_, net) in agent.networks() {
        for p in net.params() {
            out.push(Owned {
                name: p.name.clone(),
                dtype: Dtype::F32,
                shape: p.shape.clone(),
                data: f32_bytes(&p.value),
            });
            if !p.adam_m.is_empty() {
                for (suffix, v) in [("exp_avg", &p.adam_m), ("exp_avg_sq", &p.adam_v)] {
                    out.push(Owned {
                        name: format!("optim.{}.{suffix}", p.name),
                        dtype: Dtype::F32,
                        shape: p.shape.clone(),
                        data: f32_bytes(v),
                    });
                }
            }
        }
    }
}

fn serialize(tensors: &[Owned], meta: HashMap<String, String>) -> Result<Vec<u8>> {
    let views = tensors
        .iter()
        .map(|t| {
            TensorView::new(t.dtype, t.shape.clone(), &t.data)
                .map(|v| (t.name.clone(), v))
                .map_err(|e| SacError::CheckpointFormat(format!("tensor {}: {e}", t.name)))
        })
        .collect::<Result<Vec<_>>>()?;
    safetensors::serialize(views, Some(meta)).map_err(|e| SacError::CheckpointFormat(e.to_string()))
}

struct Reader<'a> {
    st: safetensors::SafeTensors<'a>,
    meta: HashMap<String, String>,
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8]) -> Result<Self> {
        let (_, metadata) = safetensors::SafeTensors::read_metadata(bytes)
            .map_err(|e| SacError::CheckpointFormat(e.to_string()))?;
        let meta = metadata.metadata().clone().unwrap_or_default();
        let st = safetensors::SafeTensors::deserialize(bytes)
            .map_err(|e| SacError::CheckpointFormat(e.to_string()))?;
        Ok(Self { st, meta })
    }

    fn meta(&self, key: &str) -> Result<&str> {
        self.meta
            .get(key)
            .map(String::as_str)
            .ok_or_else(|| SacError::Metadata {
                key: key.into(),
                reason: "missing".into(),
            })
    }

    fn json<T: serde::de::DeserializeOwned>(&self, key: &str) -> Result<T> {
        serde_json::from_str(self.meta(key)?).map_err(|e| SacError::Metadata {
            key: key.into(),
            reason: e.to_string(),
        })
    }

    fn raw(&self, name: &str, dtype: Dtype, shape: &[usize]) -> Result<&'a [u8]> {
        let t = self
            .st
            .tensor(name)
            .map_err(|_| SacError::MissingTensor(name.into()))?;
        if t.dtype() != dtype || t.shape() != shape {
            return Err(SacError::TensorMismatch {
                name: name.into(),
                expected: format!("{dtype:?} {shape:?}"),
                found: format!("{:?} {:?}", t.dtype(), t.shape()),
            });
        }
        Ok(t.data())
    }

    fn f32_into(&self, name: &str, shape: &[usize], out: &mut [f32]) -> Result<()> {
        let data = self.raw(name, Dtype::F32, shape)?;
        for (o, c) in out.iter_mut().zip(data.chunks_exact(4)) {
            *o = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        }
        Ok(())
    }
}

fn load_network(r: &Reader<'_>, net: &mut Network, with_optim: bool) -> Result<()> {
    for p in net.params_mut() {
        let shape = p.shape.clone();
        r.f32_into(&p.name, &shape, &mut p.value)?;
        if with_optim {
            let m = format!("optim.{}.exp_avg", p.name);
            if r.st.tensor(&m).is_ok() {
                p.adam_m = vec![0.0; p.value.len()];
                p.adam_v = vec![0.0; p.value.len()];
                r.f32_into(&m, &shape, &mut p.adam_m)?;
                r.f32_into(
                    &format!("optim.{}.exp_avg_sq", p.name),
                    &shape,
                    &mut p.adam_v,
                )?;
            } else {
                p.adam_m.clear();
                p.adam_v.clear();
            }
        }
    }
    Ok(())
}

fn read_file(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| io_err(path, e))
}

impl<E: Environment> Trainer<E> {
    /// Saves everything needed to continue this run exactly; `include_replay`
    /// adds the replay buffer (needed for an exact resume).
    ///
    /// # Errors
    /// [`SacError::Io`] on file-system errors.
    pub fn save(&self, path: impl AsRef<Path>, include_replay: bool) -> Result<()> {
        let mut tensors = Vec::new();
        collect_networks(&self.agent, &mut tensors);
        let rb = &self.replay;
        let replay = if include_replay {
            let s = rb.spec;
            tensors.push(Owned {
                name: "replay.frames".into(),
                dtype: Dtype::F32,
                shape: vec![rb.capacity, s.channels, s.height, s.width],
                data: f32_bytes(&rb.frames),
            });
            tensors.push(Owned {
                name: "replay.actions".into(),
                dtype: Dtype::U32,
                shape: vec![rb.capacity],
                data: rb.actions.iter().flat_map(|a| a.to_le_bytes()).collect(),
            });
            tensors.push(Owned {
                name: "replay.rewards".into(),
                dtype: Dtype::F32,
                shape: vec![rb.capacity],
                data: f32_bytes(&rb.rewards),
            });
            tensors.push(Owned {
                name: "replay.flags".into(),
                dtype: Dtype::U8,
                shape: vec![rb.capacity],
                data: rb.flags.clone(),
            });
            Some(SavedReplay {
                written: rb.written,
                open: rb.open,
            })
        } else {
            None
        };
        let state = SavedState {
            loop_state: self.state.clone(),
            rng: self.rng.clone(),
            log_alpha: self.agent.log_alpha,
            alpha_adam: self.agent.alpha_adam,
            updates: self.agent.updates,
            replay,
        };
        let to_json = |v: &dyn erased::Json| v.json();
        let mut meta = HashMap::new();
        meta.insert("format".to_string(), FORMAT.to_string());
        meta.insert("trainer_config".to_string(), to_json(&self.config)?);
        meta.insert("state".to_string(), to_json(&state)?);
        let bytes = serialize(&tensors, meta)?;
        write_atomic(path.as_ref(), &bytes)
    }

    /// Restores a run saved by [`Trainer::save`] onto `env` (a fresh
    /// environment of the same kind). An interrupted episode is rebuilt by
    /// replaying its actions. Without a saved replay buffer the buffer starts
    /// empty and the interrupted episode is dropped.
    ///
    /// # Errors
    /// [`SacError::CheckpointFormat`], [`SacError::MissingTensor`],
    /// [`SacError::TensorMismatch`], [`SacError::Metadata`], or environment errors.
    pub fn load(path: impl AsRef<Path>, env: E) -> Result<Self> {
        let path = path.as_ref();
        let bytes = read_file(path)?;
        let r = Reader::new(&bytes)?;
        if r.meta("format")? != FORMAT {
            return Err(SacError::Metadata {
                key: "format".into(),
                reason: format!("expected {FORMAT}"),
            });
        }
        let config: TrainerConfig = r.json("trainer_config")?;
        config.validate()?;
        let state: SavedState = r.json("state")?;
        let spec = env.spec();
        // Weights are overwritten below; the init RNG only fixes shapes.
        let mut init = ChaCha8Rng::seed_from_u64(0);
        let mut agent = SacAgent::new(config.sac.clone(), spec, env.num_actions(), &mut init)?;
        for net in agent.networks_mut() {
            load_network(&r, net, true)?;
        }
        agent.log_alpha = state.log_alpha;
        agent.alpha_adam = state.alpha_adam;
        agent.updates = state.updates;
        let mut replay = ReplayBuffer::new(spec, config.replay_capacity)?;
        let mut loop_state = state.loop_state;
        if let Some(saved) = state.replay {
            let cap = replay.capacity;
            let s = spec;
            r.f32_into(
                "replay.frames",
                &[cap, s.channels, s.height, s.width],
                &mut replay.frames,
            )?;
            let a = r.raw("replay.actions", Dtype::U32, &[cap])?;
            for (o, c) in replay.actions.iter_mut().zip(a.chunks_exact(4)) {
                *o = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
            }
            r.f32_into("replay.rewards", &[cap], &mut replay.rewards)?;
            replay
                .flags
                .copy_from_slice(r.raw("replay.flags", Dtype::U8, &[cap])?);
            replay.written = saved.written;
            replay.open = saved.open;
        } else if loop_state.in_episode {
            loop_state.in_episode = false;
            loop_state.episode_actions.clear();
        }
        let mut trainer = Trainer::assemble(config, env, agent, replay, state.rng, loop_state);
        trainer.restore_episode()?;
        Ok(trainer)
    }
}

/// Loads only the actor of a checkpoint (written by [`Trainer::save`] or
/// [`save_actor`]) for inference. `config` must be the architecture it was
/// trained with.
///
/// # Errors
/// As [`Trainer::load`], naming the first missing or mismatched tensor.
pub fn load_actor(
    path: impl AsRef<Path>,
    config: &NetworkConfig,
    spec: ObservationSpec,
    num_actions: usize,
) -> Result<Network> {
    let bytes = read_file(path.as_ref())?;
    let r = Reader::new(&bytes)?;
    let mut init = ChaCha8Rng::seed_from_u64(0);
    let mut net = Network::new(config, spec, num_actions, "actor", &mut init)?;
    load_network(&r, &mut net, false)?;
    Ok(net)
}

/// Saves one network's weights (no optimiser state) atomically.
///
/// # Errors
/// [`SacError::Io`] on file-system errors.
pub fn save_actor(path: impl AsRef<Path>, actor: &Network) -> Result<()> {
    let tensors: Vec<Owned> = actor
        .params()
        .iter()
        .map(|p| Owned {
            name: p.name.clone(),
            dtype: Dtype::F32,
            shape: p.shape.clone(),
            data: f32_bytes(&p.value),
        })
        .collect();
    let mut meta = HashMap::new();
    meta.insert("format".to_string(), FORMAT.to_string());
    write_atomic(path.as_ref(), &serialize(&tensors, meta)?)
}

mod erased {
    use crate::error::{Result, SacError};

    pub(super) trait Json {
        fn json(&self) -> Result<String>;
    }

    impl<T: serde::Serialize> Json for T {
        fn json(&self) -> Result<String> {
            serde_json::to_string(self).map_err(|e| SacError::Metadata {
                key: "json".into(),
                reason: e.to_string(),
            })
        }
    }
}
