//! The logical device, which owns the instance it was made from: every object made from the
//! device holds it (see [`super::owned::Owned`]), so the device, then the instance, go last.

use ash::{ext::debug_utils, vk};

use super::instance::Instance;

pub struct Device {
    pub raw: ash::Device,
    pub(super) debug: Option<debug_utils::Device>,
    pub instance: Instance,
}

impl std::ops::Deref for Device {
    type Target = ash::Device;

    fn deref(&self) -> &ash::Device {
        &self.raw
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: every object made from the device holds it, so none is left; waiting idle
        // makes sure no submission is in flight. The instance field drops after this.
        unsafe {
            let _ = self.raw.device_wait_idle();
            self.raw.destroy_device(None);
        }
    }
}

/// A real GPU when there is one (discrete, then integrated, then virtual), the CPU driver
/// otherwise, or the first device whose name contains `wanted`. It needs a queue that does
/// compute and graphics.
pub fn pick_device(
    instance: &ash::Instance,
    wanted: Option<&str>,
    can_present: impl Fn(vk::PhysicalDevice, u32) -> bool,
) -> Result<(vk::PhysicalDevice, u32), super::GpuError> {
    use super::{GpuError, VkContext};
    // SAFETY: plain queries on a valid instance.
    let devices =
        unsafe { instance.enumerate_physical_devices() }.context("vkEnumeratePhysicalDevices")?;
    let mut candidates = Vec::new();
    for pd in devices {
        // SAFETY: as above.
        let (props, families) = unsafe {
            (
                instance.get_physical_device_properties(pd),
                instance.get_physical_device_queue_family_properties(pd),
            )
        };
        let name = props
            .device_name_as_c_str()
            .map_or_else(|_| String::new(), |n| n.to_string_lossy().into_owned());
        let family = families.iter().enumerate().position(|(i, f)| {
            f.queue_flags
                .contains(vk::QueueFlags::COMPUTE | vk::QueueFlags::GRAPHICS)
                && can_present(pd, i as u32)
        });
        if let Some(family) = family {
            let rank = match props.device_type {
                vk::PhysicalDeviceType::DISCRETE_GPU => 0,
                vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
                vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
                vk::PhysicalDeviceType::CPU => 3,
                _ => 4,
            };
            candidates.push((rank, name, pd, family as u32));
        }
    }
    if candidates.is_empty() {
        return Err(GpuError::NoDevice);
    }
    if let Some(wanted) = wanted {
        let w = wanted.to_lowercase();
        return candidates
            .iter()
            .find(|c| c.1.to_lowercase().contains(&w))
            .map(|c| (c.2, c.3))
            .ok_or_else(|| GpuError::DeviceNotFound {
                wanted: wanted.to_string(),
                available: candidates.iter().map(|c| c.1.clone()).collect(),
            });
    }
    candidates.sort_by_key(|c| c.0);
    Ok((candidates[0].2, candidates[0].3))
}
