//! A learned method's checkpoint: one safetensors file (readable from Python with `safetensors`
//! or `python/diffusion_reference.py`'s `load_safetensors`) holding everything its run needs.
//! What every method's file holds (each method adds its own tensors, `crate::diffusion::checkpoint`
//! and `crate::baselines::train` list theirs):
//!
//! ```text
//! meta.json                           U8     UTF-8 JSON: the method's settings, shapes, dataset, step
//! model.<name>                        F32    the trained weights
//! optimizer.exp_avg.<name>            F32    AdamW's first moments   (`super::resume`)
//! optimizer.exp_avg_sq.<name>         F32    AdamW's second moments
//! normalizer.{observation,goal,action}.{min,max}  F64  (D,) fitted ranges
//! state.rng                           U8     (56,) the batch generator's ChaCha8 state
//! history.loss                        F32    (steps,) training loss of every step
//! checksums.json                      U8     UTF-8 JSON: every other tensor's name → SHA-256
//!                                            of its raw (little-endian) bytes
//! ```
//!
//! Reading verifies every tensor against `checksums.json`: a changed byte is an error naming
//! the file and the tensor. A checkpoint written before the checksums loads with a warning.
//! Files are written under a temporary name, synced and renamed, so an interrupted write (even
//! `kill -9`) leaves the previous checkpoint whole.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use tch::{Kind, Tensor};

use super::error::LearningError;
use super::normalizer::{MinMax, Normalizer};
use crate::files;

/// Which data a run trains on.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DatasetRecord {
    pub path: PathBuf,
    /// SHA-256 of the file's bytes, hex.
    pub sha256: String,
    /// Indices of the demos trained on and held out, in file order.
    pub training_demos: Vec<usize>,
    pub validation_demos: Vec<usize>,
}

/// Refuses to resume the checkpoint `file` when `differences` names settings it was trained
/// with otherwise (`section.key: checkpoint …, study …`), or when it was trained on another
/// dataset than `dataset_path` (SHA-256 `sha256`).
pub fn check_resumable(
    file: &TensorFile,
    differences: &[String],
    record: &DatasetRecord,
    sha256: &str,
    dataset_path: &Path,
) -> Result<(), LearningError> {
    if !differences.is_empty() {
        return Err(file.error(format!(
            "cannot resume: the checkpoint was trained with other settings ({}); use another --out",
            differences.join("; ")
        )));
    }
    if record.sha256 != sha256 {
        return Err(file.error(format!(
            "cannot resume: the checkpoint was trained on {} (SHA-256 {}), and {} differs",
            record.path.display(),
            record.sha256,
            dataset_path.display()
        )));
    }
    Ok(())
}

/// A safetensors file read into memory, for lookups that name the file in every error.
#[derive(Debug)]
pub struct TensorFile {
    path: PathBuf,
    tensors: HashMap<String, Tensor>,
}

impl TensorFile {
    /// Reads `path`; a missing, empty, truncated or foreign file is an error naming it.
    pub fn open(path: &Path) -> Result<Self, LearningError> {
        let error = |message: String| LearningError::Checkpoint {
            path: path.to_path_buf(),
            message,
        };
        match std::fs::metadata(path) {
            Err(source) => return Err(error(format!("cannot read: {source}"))),
            Ok(metadata) if metadata.len() == 0 => {
                return Err(error("the file is empty (0 bytes)".into()));
            }
            Ok(_) => {}
        }
        let tensors = Tensor::read_safetensors(path).map_err(|source| {
            error(format!(
                "not a readable safetensors file (truncated, or still being written?): {source}"
            ))
        })?;
        let file = Self {
            path: path.to_path_buf(),
            tensors: tensors.into_iter().collect(),
        };
        file.verify()?;
        Ok(file)
    }

    /// Every tensor against `checksums.json`; without one (a checkpoint from before them), a
    /// warning naming the file.
    fn verify(&self) -> Result<(), LearningError> {
        let Some(checksums) = self.tensors.get(CHECKSUMS) else {
            eprintln!(
                "legible: warning: {} has no {CHECKSUMS} (written before checkpoints carried \
                 checksums): its tensors are not verified",
                self.path.display()
            );
            return Ok(());
        };
        let bytes = Vec::<u8>::try_from(checksums)
            .map_err(|error| self.error(format!("{CHECKSUMS}: {error}")))?;
        let expected: std::collections::BTreeMap<String, String> = serde_json::from_slice(&bytes)
            .map_err(|error| {
            self.error(format!("{CHECKSUMS} is not the JSON it should be: {error}"))
        })?;
        for (name, tensor) in &self.tensors {
            if name == CHECKSUMS {
                continue;
            }
            match expected.get(name) {
                Some(sha256) if *sha256 == tensor_sha256(tensor) => {}
                Some(_) => {
                    return Err(self.error(format!(
                        "tensor `{name}` does not match its checksum: the file is corrupted"
                    )));
                }
                None => {
                    return Err(self.error(format!("tensor `{name}` has no checksum")));
                }
            }
        }
        if let Some(missing) = expected
            .keys()
            .find(|name| !self.tensors.contains_key(*name))
        {
            return Err(self.error(format!("tensor `{missing}` is missing")));
        }
        Ok(())
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// An error about this file.
    pub fn error(&self, message: String) -> LearningError {
        LearningError::Checkpoint {
            path: self.path.clone(),
            message,
        }
    }

    /// The tensor `name`, or an error naming it.
    pub fn tensor(&self, name: &str) -> Result<&Tensor, LearningError> {
        self.tensors.get(name).ok_or_else(|| {
            let mut prefixes: Vec<&str> = self
                .tensors
                .keys()
                .map(|key| key.split('.').next().unwrap_or(key))
                .collect();
            prefixes.sort_unstable();
            prefixes.dedup();
            self.error(format!(
                "no tensor `{name}` (the file holds {} tensors under {prefixes:?})",
                self.tensors.len()
            ))
        })
    }

    /// Every tensor name, sorted.
    pub fn names(&self) -> impl Iterator<Item = &String> {
        let mut names: Vec<&String> = self.tensors.keys().collect();
        names.sort();
        names.into_iter()
    }

    /// A tensor's values as f64, checking its shape.
    pub fn values(&self, name: &str, shape: &[i64]) -> Result<Vec<f64>, LearningError> {
        let tensor = self.tensor(name)?;
        if tensor.size() != shape {
            return Err(self.error(format!(
                "tensor `{name}` has shape {:?}, expected {shape:?}",
                tensor.size()
            )));
        }
        Vec::<f64>::try_from(tensor.to_kind(Kind::Double).flatten(0, -1))
            .map_err(|source| self.error(format!("tensor `{name}`: {source}")))
    }

    /// A U8 tensor's bytes.
    pub fn bytes(&self, name: &str) -> Result<Vec<u8>, LearningError> {
        let tensor = self.tensor(name)?;
        if tensor.kind() != Kind::Uint8 || tensor.dim() != 1 {
            return Err(self.error(format!("tensor `{name}` is not a U8 vector")));
        }
        Vec::<u8>::try_from(tensor)
            .map_err(|source| self.error(format!("tensor `{name}`: {source}")))
    }

    /// The three normalizers, of D_o and D_a dimensions.
    pub fn normalizer(
        &self,
        observation_dim: usize,
        action_dim: usize,
    ) -> Result<Normalizer, LearningError> {
        let range = |name: &str, dim: usize| -> Result<MinMax, LearningError> {
            Ok(MinMax {
                min: self.values(&format!("normalizer.{name}.min"), &[dim as i64])?,
                max: self.values(&format!("normalizer.{name}.max"), &[dim as i64])?,
            })
        };
        Ok(Normalizer {
            observation: range("observation", observation_dim)?,
            goal: range("goal", observation_dim)?,
            action: range("action", action_dim)?,
        })
    }
}

/// The name of the checksums tensor.
pub const CHECKSUMS: &str = "checksums.json";

/// The method whose `legible train` wrote a checkpoint's `meta.json`: its `method` field
/// (the baselines': `"ibc"`, `"c-bet"`), or `"diffusion"` for the diffusion network's, which
/// has `training` instead; `None` when it is neither.
pub fn meta_method(meta_json: &[u8]) -> Option<String> {
    let meta: serde_json::Value = serde_json::from_slice(meta_json).ok()?;
    match (meta.get("method"), meta.get("training")) {
        (Some(method), _) => method.as_str().map(str::to_string),
        (None, Some(_)) => Some("diffusion".to_string()),
        (None, None) => None,
    }
}

/// SHA-256 of a tensor's raw bytes (contiguous, on the CPU), hex.
pub fn tensor_sha256(tensor: &Tensor) -> String {
    let tensor = tensor.to_device(tch::Device::Cpu).contiguous();
    let numel = tensor.numel();
    let mut bytes = vec![0u8; numel * tensor.kind().elt_size_in_bytes()];
    tensor.copy_data_u8(&mut bytes, numel);
    files::sha256_hex(&bytes)
}

/// The normalizer's tensors.
pub fn normalizer_tensors(normalizer: &Normalizer) -> Vec<(String, Tensor)> {
    let mut tensors = Vec::new();
    for (name, range) in [
        ("observation", &normalizer.observation),
        ("goal", &normalizer.goal),
        ("action", &normalizer.action),
    ] {
        tensors.push((
            format!("normalizer.{name}.min"),
            Tensor::from_slice(&range.min),
        ));
        tensors.push((
            format!("normalizer.{name}.max"),
            Tensor::from_slice(&range.max),
        ));
    }
    tensors
}

/// Writes `tensors` to `path` atomically: a temporary file in the same folder, synced, renamed.
pub fn write(path: &Path, tensors: &[(String, Tensor)]) -> Result<(), LearningError> {
    let io = |source: std::io::Error| files::WriteError {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        files::create_dir_all(parent).map_err(io)?;
    }
    let checksums: std::collections::BTreeMap<&str, String> = tensors
        .iter()
        .map(|(name, tensor)| (name.as_str(), tensor_sha256(tensor)))
        .collect();
    let checksums = Tensor::from_slice(&serde_json::to_vec_pretty(&checksums).expect("names"));
    let mut all: Vec<(&str, &Tensor)> = tensors.iter().map(|(n, t)| (n.as_str(), t)).collect();
    all.push((CHECKSUMS, &checksums));
    let temporary = files::temporary_path(path);
    let written = Tensor::write_safetensors(&all, &temporary).map_err(|error| match error {
        // The disk's refusal (full, read-only) is the file's, said as one line.
        tch::TchError::SafeTensorError {
            err: safetensors::SafeTensorError::IoError(source),
            ..
        } => LearningError::from(io(source)),
        other => other.into(),
    });
    files::discard_on_error(&temporary, written)?;
    let synced = std::fs::File::open(&temporary).and_then(|file| file.sync_all());
    files::discard_on_error(&temporary, synced).map_err(io)?;
    files::commit(&temporary, path)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::meta_method;

    #[test]
    fn a_checkpoints_method_is_read_from_its_meta() {
        assert_eq!(
            meta_method(br#"{"method": "ibc", "format": 1}"#).as_deref(),
            Some("ibc")
        );
        assert_eq!(
            meta_method(br#"{"training": {}, "format": 1}"#).as_deref(),
            Some("diffusion")
        );
        assert_eq!(meta_method(br#"{"format": 1}"#), None);
        assert_eq!(meta_method(b"not json"), None);
    }
}
