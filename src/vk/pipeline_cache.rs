//! The pipeline cache, kept on disk between runs: every pipeline crowd makes goes through it,
//! so that a driver that caches what it compiled (NVIDIA, AMD, Intel) builds a pipeline once
//! per machine rather than once per run. One file per device and driver, under the user's
//! cache folder; a file that is not this device's and driver's cache (another device, an older
//! driver, a truncated or corrupt write) is not given to the driver but replaced.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use ash::vk;

use super::device::Device;
use super::{GpuError, VkContext};

/// The folder pipeline caches go in: `CROWD_CACHE_DIR`, else `$XDG_CACHE_HOME/crowd`, else
/// `$HOME/.cache/crowd`; `None` with `CROWD_PIPELINE_CACHE=0` or no home.
pub fn default_folder() -> Option<PathBuf> {
    if std::env::var("CROWD_PIPELINE_CACHE").is_ok_and(|v| v == "0") {
        return None;
    }
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
    var("CROWD_CACHE_DIR").map(PathBuf::from).or_else(|| {
        var("XDG_CACHE_HOME")
            .map(|d| PathBuf::from(d).join("crowd"))
            .or_else(|| var("HOME").map(|h| PathBuf::from(h).join(".cache").join("crowd")))
    })
}

/// The cache file's name for this device and driver.
pub fn file_name(properties: &vk::PhysicalDeviceProperties) -> String {
    let uuid: String = properties
        .pipeline_cache_uuid
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    format!(
        "pipelines-{:04x}-{:04x}-{:08x}-{uuid}.bin",
        properties.vendor_id, properties.device_id, properties.driver_version
    )
}

/// Bytes of `VkPipelineCacheHeaderVersionOne`.
const HEADER_BYTES: usize = 32;
/// The largest cache file read back: more is not a cache crowd wrote.
const MAX_BYTES: u64 = 256 << 20;

/// Whether `data` starts with a version-one header for this device and driver (the check
/// the driver makes too, made here so that a foreign or damaged file never reaches it).
pub fn fits(data: &[u8], properties: &vk::PhysicalDeviceProperties) -> bool {
    if data.len() < HEADER_BYTES {
        return false;
    }
    let word = |k: usize| u32::from_le_bytes([data[k], data[k + 1], data[k + 2], data[k + 3]]);
    let header_bytes = word(0) as usize;
    header_bytes >= HEADER_BYTES
        && header_bytes <= data.len()
        && word(4) == vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32
        && word(8) == properties.vendor_id
        && word(12) == properties.device_id
        && data[16..32] == properties.pipeline_cache_uuid
}

/// A `VkPipelineCache`, read from its file when made and written back when dropped.
pub struct PipelineCache {
    raw: vk::PipelineCache,
    /// Where it is kept; `None`: in memory only.
    path: Option<PathBuf>,
    device: Arc<Device>,
}

impl PipelineCache {
    /// The cache for this device, from `folder`'s file where it fits, else empty.
    pub fn open(
        device: &Arc<Device>,
        properties: &vk::PhysicalDeviceProperties,
        folder: Option<&Path>,
    ) -> Result<PipelineCache, GpuError> {
        let path = folder.map(|f| f.join(file_name(properties)));
        let data = path
            .as_deref()
            .and_then(|p| {
                let small = std::fs::metadata(p).ok()?.len() <= MAX_BYTES;
                small.then(|| std::fs::read(p).ok()).flatten()
            })
            .filter(|d| fits(d, properties))
            .unwrap_or_default();
        let info = vk::PipelineCacheCreateInfo::default().initial_data(&data);
        // SAFETY: valid device; the initial data is this device's and driver's cache.
        let raw = unsafe { device.create_pipeline_cache(&info, None) }
            .context("vkCreatePipelineCache")?;
        Ok(PipelineCache {
            raw,
            path,
            device: Arc::clone(device),
        })
    }

    pub fn raw(&self) -> vk::PipelineCache {
        self.raw
    }

    /// Where the cache is kept, if on disk.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Writes the cache to its file: to a file beside it first, then renamed over it, so that
    /// another run reading it meanwhile sees the old cache or the new one, whole.
    fn save(&self, path: &Path) -> std::io::Result<()> {
        // SAFETY: the cache belongs to this device.
        let data = unsafe { self.device.get_pipeline_cache_data(self.raw) }
            .map_err(std::io::Error::other)?;
        if let Some(folder) = path.parent() {
            std::fs::create_dir_all(folder)?;
        }
        let partial = path.with_extension(format!("{}.partial", std::process::id()));
        std::fs::write(&partial, &data)?;
        std::fs::rename(&partial, path).inspect_err(|_| {
            let _ = std::fs::remove_file(&partial);
        })
    }
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        if let Some(path) = &self.path {
            if let Err(e) = self.save(path) {
                // A cache: the next run compiles again.
                eprintln!(
                    "note: the pipeline cache could not be written to {}: {e}",
                    path.display()
                );
            }
        }
        // SAFETY: every pipeline made through the cache has been made; the cache is no
        // longer used.
        unsafe { self.device.destroy_pipeline_cache(self.raw, None) };
    }
}
