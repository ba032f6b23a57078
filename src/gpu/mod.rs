//! The Vulkan layer: one [`Gpu`] owns the instance, device, queue, command
//! pool and the gpu-allocator allocator; [`Buffer`], [`Image`] and
//! [`Pipeline`] free themselves in `Drop` and carry debug names (to the
//! allocator and to `VK_EXT_debug_utils`). The device is created without any
//! window or surface, so capture, tests and a preview share one path.
//!
//! With validation on, `VK_LAYER_KHRONOS_validation` is enabled and every
//! message of severity warning or error it reports is kept; callers (tests)
//! read them with [`Gpu::validation_messages`].

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{
    Allocation, AllocationCreateDesc, AllocationScheme, Allocator, AllocatorCreateDesc,
};
use std::ffi::{CStr, CString, c_void};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum GpuError {
    #[error(
        "cannot load the Vulkan loader ({0}); install a Vulkan driver: on Debian/Ubuntu without a GPU, `apt-get install mesa-vulkan-drivers` (lavapipe, Mesa's CPU Vulkan)"
    )]
    NoLoader(String),
    #[error(
        "no usable Vulkan 1.3 device ({0}); on Debian/Ubuntu without a GPU, `apt-get install mesa-vulkan-drivers` (lavapipe, Mesa's CPU Vulkan)"
    )]
    NoDevice(String),
    #[error(
        "validation was requested but VK_LAYER_KHRONOS_validation is not installed; on Debian/Ubuntu: `apt-get install vulkan-validationlayers`"
    )]
    NoValidationLayer,
    #[error("Vulkan call {what} failed: {result}")]
    Vk {
        what: &'static str,
        result: vk::Result,
    },
    #[error("GPU memory allocation for {name} failed: {reason}")]
    Alloc { name: String, reason: String },
    #[error("shader {name}: {reason}")]
    Shader { name: String, reason: String },
}

/// `result.map_err` for a Vulkan call named `what`.
pub trait VkContext<T> {
    fn vk(self, what: &'static str) -> Result<T, GpuError>;
}

impl<T> VkContext<T> for Result<T, vk::Result> {
    fn vk(self, what: &'static str) -> Result<T, GpuError> {
        self.map_err(|result| GpuError::Vk { what, result })
    }
}

/// How to create the device.
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Enable `VK_LAYER_KHRONOS_validation` and record its messages.
    pub validation: bool,
    /// Extra instance extensions (the window-system surface ones, for the
    /// preview; `ash_window::enumerate_required_extensions`).
    pub instance_extensions: Vec<*const std::ffi::c_char>,
    /// Enable `VK_KHR_swapchain` on the device (the preview).
    pub swapchain: bool,
}

type MessageLog = Mutex<Vec<String>>;

pub struct Gpu {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    debug_device: Option<ash::ext::debug_utils::Device>,
    pub physical: vk::PhysicalDevice,
    pub device: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    command_pool: vk::CommandPool,
    log: *const MessageLog,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f64,
    pub device_name: String,
}

// The raw pointer is an `Arc<MessageLog>` owned by this value (see Drop).
unsafe impl Send for Gpu {}
unsafe impl Sync for Gpu {}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    if severity.intersects(
        vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
            | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
    ) && !data.is_null()
        && !user.is_null()
    {
        // SAFETY: the layer passes valid callback data; `user` is the log
        // pointer given at messenger creation, alive until the messenger is
        // destroyed.
        let (msg, log) = unsafe {
            let d = &*data;
            let msg = if d.p_message.is_null() {
                "(no message)".into()
            } else {
                CStr::from_ptr(d.p_message).to_string_lossy().into_owned()
            };
            (msg, &*(user as *const MessageLog))
        };
        if let Ok(mut l) = log.lock() {
            l.push(format!("{severity:?}: {msg}"));
        }
    }
    vk::FALSE
}

impl Gpu {
    /// Creates the instance and a headless device (prefers a discrete GPU,
    /// then any other; lavapipe on machines without one).
    pub fn new(options: &GpuOptions) -> Result<Arc<Gpu>, GpuError> {
        // SAFETY: loading the system Vulkan loader; failure is reported.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::NoLoader(e.to_string()))?;
        let layer_name = c"VK_LAYER_KHRONOS_validation";
        let (layers, extensions) = unsafe {
            let layers = entry
                .enumerate_instance_layer_properties()
                .vk("vkEnumerateInstanceLayerProperties")?;
            let exts = entry
                .enumerate_instance_extension_properties(None)
                .vk("vkEnumerateInstanceExtensionProperties")?;
            (layers, exts)
        };
        let has_layer = layers
            .iter()
            .any(|l| l.layer_name_as_c_str().ok() == Some(layer_name));
        if options.validation && !has_layer {
            return Err(GpuError::NoValidationLayer);
        }
        let has_debug_utils = extensions
            .iter()
            .any(|e| e.extension_name_as_c_str().ok() == Some(ash::ext::debug_utils::NAME))
            || options.validation;
        let app_name = c"closedlight";
        let app = vk::ApplicationInfo::default()
            .application_name(app_name)
            .api_version(vk::API_VERSION_1_3);
        let layer_ptrs: Vec<*const i8> = if options.validation {
            vec![layer_name.as_ptr()]
        } else {
            vec![]
        };
        let mut ext_ptrs: Vec<*const i8> = if has_debug_utils {
            vec![ash::ext::debug_utils::NAME.as_ptr()]
        } else {
            vec![]
        };
        ext_ptrs.extend(options.instance_extensions.iter().copied());
        let log: Arc<MessageLog> = Arc::new(Mutex::new(Vec::new()));
        let log_ptr = Arc::into_raw(log);
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                    | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(debug_callback))
            .user_data(log_ptr as *mut c_void);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layer_ptrs)
            .enabled_extension_names(&ext_ptrs);
        if options.validation {
            // Also catch messages from instance creation itself.
            info = info.push_next(&mut messenger_info);
        }
        let free_log = || unsafe { drop(Arc::from_raw(log_ptr)) };
        // SAFETY: valid create info; the instance is destroyed in Drop.
        let instance = match unsafe { entry.create_instance(&info, None) } {
            Ok(i) => i,
            Err(e) => {
                free_log();
                return Err(if e == vk::Result::ERROR_INCOMPATIBLE_DRIVER {
                    GpuError::NoDevice("no Vulkan 1.3 driver is installed".into())
                } else {
                    GpuError::Vk {
                        what: "vkCreateInstance",
                        result: e,
                    }
                });
            }
        };
        let debug = if options.validation {
            let du = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let m = unsafe { du.create_debug_utils_messenger(&messenger_info, None) }
                .vk("vkCreateDebugUtilsMessengerEXT")?;
            Some((du, m))
        } else {
            None
        };
        let result = Self::make_device(
            entry,
            instance,
            debug,
            has_debug_utils,
            log_ptr,
            options.swapchain,
        );
        result.map(Arc::new)
    }

    fn make_device(
        entry: ash::Entry,
        instance: ash::Instance,
        debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
        has_debug_utils: bool,
        log_ptr: *const MessageLog,
        swapchain: bool,
    ) -> Result<Gpu, GpuError> {
        let cleanup = |instance: &ash::Instance,
                       debug: &Option<(
            ash::ext::debug_utils::Instance,
            vk::DebugUtilsMessengerEXT,
        )>| unsafe {
            if let Some((du, m)) = debug {
                du.destroy_debug_utils_messenger(*m, None);
            }
            instance.destroy_instance(None);
            drop(Arc::from_raw(log_ptr));
        };
        // SAFETY: enumerating devices of a live instance.
        let physicals = match unsafe { instance.enumerate_physical_devices() } {
            Ok(p) => p,
            Err(e) => {
                cleanup(&instance, &debug);
                return Err(GpuError::NoDevice(format!(
                    "vkEnumeratePhysicalDevices: {e}"
                )));
            }
        };
        let mut best: Option<(u32, vk::PhysicalDevice, u32, vk::PhysicalDeviceProperties)> = None;
        for pd in physicals {
            let props = unsafe { instance.get_physical_device_properties(pd) };
            if props.api_version < vk::API_VERSION_1_3 {
                continue;
            }
            let queues = unsafe { instance.get_physical_device_queue_family_properties(pd) };
            let Some(qf) = queues
                .iter()
                .position(|q| q.queue_flags.contains(vk::QueueFlags::GRAPHICS))
            else {
                continue;
            };
            let rank = match props.device_type {
                vk::PhysicalDeviceType::DISCRETE_GPU => 3,
                vk::PhysicalDeviceType::INTEGRATED_GPU => 2,
                _ => 1,
            };
            if best.as_ref().is_none_or(|b| rank > b.0) {
                best = Some((rank, pd, qf as u32, props));
            }
        }
        let Some((_, physical, queue_family, props)) = best else {
            cleanup(&instance, &debug);
            return Err(GpuError::NoDevice(
                "no device with Vulkan 1.3 and a graphics queue".into(),
            ));
        };
        let priorities = [1.0f32];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(queue_family)
            .queue_priorities(&priorities)];
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(true)
            .synchronization2(true);
        let device_exts: Vec<*const i8> = if swapchain {
            vec![ash::khr::swapchain::NAME.as_ptr()]
        } else {
            vec![]
        };
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_extension_names(&device_exts)
            .push_next(&mut f13);
        // SAFETY: a valid physical device and create info.
        let device = match unsafe { instance.create_device(physical, &device_info, None) } {
            Ok(d) => d,
            Err(e) => {
                cleanup(&instance, &debug);
                return Err(GpuError::NoDevice(format!("vkCreateDevice: {e}")));
            }
        };
        let queue = unsafe { device.get_device_queue(queue_family, 0) };
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|e| GpuError::Alloc {
            name: "allocator".into(),
            reason: e.to_string(),
        })?;
        let pool_info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        let command_pool =
            unsafe { device.create_command_pool(&pool_info, None) }.vk("vkCreateCommandPool")?;
        let debug_device =
            has_debug_utils.then(|| ash::ext::debug_utils::Device::new(&instance, &device));
        let device_name = props
            .device_name_as_c_str()
            .map(|c| c.to_string_lossy().into_owned())
            .unwrap_or_default();
        Ok(Gpu {
            entry,
            instance,
            debug,
            debug_device,
            physical,
            device,
            queue,
            queue_family,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            command_pool,
            log: log_ptr,
            timestamp_period_ns: props.limits.timestamp_period as f64,
            device_name,
        })
    }

    /// Warnings and errors the validation layer reported so far (drained).
    pub fn validation_messages(&self) -> Vec<String> {
        // SAFETY: `log` is alive for as long as self.
        let log = unsafe { &*self.log };
        std::mem::take(&mut *log.lock().unwrap())
    }

    /// Names a Vulkan object for debuggers and validation messages.
    pub fn name<H: vk::Handle>(&self, handle: H, name: &str) {
        if let Some(du) = &self.debug_device {
            let cname = CString::new(name.replace('\0', " ")).unwrap_or_default();
            let info = vk::DebugUtilsObjectNameInfoEXT::default()
                .object_handle(handle)
                .object_name(&cname);
            // SAFETY: a live handle of this device. A failure to name is not an error.
            let _ = unsafe { du.set_debug_utils_object_name(&info) };
        }
    }

    /// Records commands with `f` into a one-time command buffer, submits it
    /// and waits for completion.
    pub fn submit_and_wait(&self, f: impl FnOnce(vk::CommandBuffer)) -> Result<(), GpuError> {
        self.submit_and_wait_with(&[], &[], f)
    }

    /// [`Gpu::submit_and_wait`] that also waits on `wait` semaphores (at
    /// their stages) and signals `signal` (the preview's swapchain).
    pub fn submit_and_wait_with(
        &self,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags)],
        signal: &[vk::Semaphore],
        f: impl FnOnce(vk::CommandBuffer),
    ) -> Result<(), GpuError> {
        let d = &self.device;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: commands recorded and submitted on this device; the fence
        // wait ends their use before the buffer is freed.
        unsafe {
            let cmd = d
                .allocate_command_buffers(&alloc)
                .vk("vkAllocateCommandBuffers")?[0];
            self.name(cmd, "one-time commands");
            d.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .vk("vkBeginCommandBuffer")?;
            f(cmd);
            d.end_command_buffer(cmd).vk("vkEndCommandBuffer")?;
            let fence = d
                .create_fence(&vk::FenceCreateInfo::default(), None)
                .vk("vkCreateFence")?;
            let cmds = [cmd];
            let (wait_sems, wait_stages): (Vec<vk::Semaphore>, Vec<vk::PipelineStageFlags>) =
                wait.iter().copied().unzip();
            let submit = [vk::SubmitInfo::default()
                .command_buffers(&cmds)
                .wait_semaphores(&wait_sems)
                .wait_dst_stage_mask(&wait_stages)
                .signal_semaphores(signal)];
            let r = d
                .queue_submit(self.queue, &submit, fence)
                .vk("vkQueueSubmit")
                .and_then(|_| {
                    d.wait_for_fences(&[fence], true, u64::MAX)
                        .vk("vkWaitForFences")
                });
            d.destroy_fence(fence, None);
            d.free_command_buffers(self.command_pool, &cmds);
            r
        }
    }

    fn allocate(
        &self,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Allocation, GpuError> {
        self.allocator
            .lock()
            .unwrap()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|e| GpuError::Alloc {
                name: name.into(),
                reason: e.to_string(),
            })
    }

    fn free(&self, a: Allocation) {
        let _ = self.allocator.lock().unwrap().free(a);
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        // SAFETY: every resource holds an Arc<Gpu>, so none is alive here.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device.destroy_command_pool(self.command_pool, None);
            ManuallyDrop::drop(&mut self.allocator);
            self.device.destroy_device(None);
            if let Some((du, m)) = &self.debug {
                du.destroy_debug_utils_messenger(*m, None);
            }
            self.instance.destroy_instance(None);
            drop(Arc::from_raw(self.log));
        }
    }
}

/// A buffer with its memory.
pub struct Buffer {
    gpu: Arc<Gpu>,
    pub raw: vk::Buffer,
    alloc: Option<Allocation>,
    pub size: u64,
}

impl Buffer {
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer, GpuError> {
        let size = size.max(16);
        let info = vk::BufferCreateInfo::default()
            .size(size)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        let req = unsafe { gpu.device.get_buffer_memory_requirements(raw) };
        let alloc = match gpu.allocate(name, req, location, true) {
            Ok(a) => a,
            Err(e) => {
                unsafe { gpu.device.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        unsafe {
            gpu.device
                .bind_buffer_memory(raw, alloc.memory(), alloc.offset())
        }
        .vk("vkBindBufferMemory")?;
        gpu.name(raw, name);
        Ok(Buffer {
            gpu: gpu.clone(),
            raw,
            alloc: Some(alloc),
            size,
        })
    }

    /// A host-visible buffer holding `data`.
    pub fn with_data<T: bytemuck::Pod>(
        gpu: &Arc<Gpu>,
        name: &str,
        usage: vk::BufferUsageFlags,
        data: &[T],
    ) -> Result<Buffer, GpuError> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let mut b = Buffer::new(
            gpu,
            name,
            bytes.len() as u64,
            usage,
            MemoryLocation::CpuToGpu,
        )?;
        b.mapped_mut()[..bytes.len()].copy_from_slice(bytes);
        Ok(b)
    }

    pub fn mapped(&self) -> &[u8] {
        self.alloc
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .expect("host-visible buffer")
    }

    pub fn mapped_mut(&mut self) -> &mut [u8] {
        self.alloc
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .expect("host-visible buffer")
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe { self.gpu.device.destroy_buffer(self.raw, None) };
        if let Some(a) = self.alloc.take() {
            self.gpu.free(a);
        }
    }
}

/// A 2D image with one view.
pub struct Image {
    gpu: Arc<Gpu>,
    pub raw: vk::Image,
    pub view: vk::ImageView,
    alloc: Option<Allocation>,
    pub format: vk::Format,
    pub width: u32,
    pub height: u32,
}

impl Image {
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        width: u32,
        height: u32,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image, GpuError> {
        Self::with_mips(gpu, name, width, height, 1, format, usage, aspect)
    }

    /// An image with `mips` mip levels (the view covers all of them).
    #[allow(clippy::too_many_arguments)]
    pub fn with_mips(
        gpu: &Arc<Gpu>,
        name: &str,
        width: u32,
        height: u32,
        mips: u32,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image, GpuError> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width,
                height,
                depth: 1,
            })
            .mip_levels(mips)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_image(&info, None) }.vk("vkCreateImage")?;
        let req = unsafe { gpu.device.get_image_memory_requirements(raw) };
        let alloc = match gpu.allocate(name, req, MemoryLocation::GpuOnly, false) {
            Ok(a) => a,
            Err(e) => {
                unsafe { gpu.device.destroy_image(raw, None) };
                return Err(e);
            }
        };
        unsafe {
            gpu.device
                .bind_image_memory(raw, alloc.memory(), alloc.offset())
        }
        .vk("vkBindImageMemory")?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(vk::ImageSubresourceRange {
                level_count: mips,
                ..subresource(aspect)
            });
        let view =
            unsafe { gpu.device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        gpu.name(raw, name);
        gpu.name(view, &format!("{name} view"));
        Ok(Image {
            gpu: gpu.clone(),
            raw,
            view,
            alloc: Some(alloc),
            format,
            width,
            height,
        })
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe {
            self.gpu.device.destroy_image_view(self.view, None);
            self.gpu.device.destroy_image(self.raw, None);
        }
        if let Some(a) = self.alloc.take() {
            self.gpu.free(a);
        }
    }
}

/// The whole image, one mip level, one layer.
pub fn subresource(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

/// A graphics pipeline with its layout and descriptor-set layout.
pub struct Pipeline {
    gpu: Arc<Gpu>,
    pub raw: vk::Pipeline,
    pub layout: vk::PipelineLayout,
    pub set_layout: vk::DescriptorSetLayout,
}

/// A vertex attribute: `(location, format, byte offset)`.
pub type VertexAttribute = (u32, vk::Format, u32);

/// What a [`Pipeline`] is made of.
pub struct PipelineDesc<'a> {
    pub name: &'a str,
    pub vertex_spv: &'a [u32],
    pub fragment_spv: &'a [u32],
    pub color_formats: &'a [vk::Format],
    pub depth_format: Option<vk::Format>,
    /// Vertex stride and `(location, format, offset)` attributes; none for a fullscreen pass.
    pub vertex: Option<(u32, &'a [VertexAttribute])>,
    pub bindings: &'a [vk::DescriptorSetLayoutBinding<'a>],
    pub push_constant_bytes: u32,
}

impl Pipeline {
    pub fn new(gpu: &Arc<Gpu>, desc: &PipelineDesc) -> Result<Pipeline, GpuError> {
        let d = &gpu.device;
        // SAFETY: objects created here are owned by the returned value (or
        // destroyed on the error paths below, by the guard).
        unsafe {
            let set_layout = d
                .create_descriptor_set_layout(
                    &vk::DescriptorSetLayoutCreateInfo::default().bindings(desc.bindings),
                    None,
                )
                .vk("vkCreateDescriptorSetLayout")?;
            gpu.name(set_layout, &format!("{} set layout", desc.name));
            let set_layouts = [set_layout];
            let ranges = [vk::PushConstantRange::default()
                .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)
                .offset(0)
                .size(desc.push_constant_bytes)];
            let mut layout_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
            if desc.push_constant_bytes > 0 {
                layout_info = layout_info.push_constant_ranges(&ranges);
            }
            let layout = d
                .create_pipeline_layout(&layout_info, None)
                .vk("vkCreatePipelineLayout")?;
            gpu.name(layout, &format!("{} layout", desc.name));
            let mut guard = Pipeline {
                gpu: gpu.clone(),
                raw: vk::Pipeline::null(),
                layout,
                set_layout,
            };
            let vs = d
                .create_shader_module(
                    &vk::ShaderModuleCreateInfo::default().code(desc.vertex_spv),
                    None,
                )
                .vk("vkCreateShaderModule")?;
            let fs = match d.create_shader_module(
                &vk::ShaderModuleCreateInfo::default().code(desc.fragment_spv),
                None,
            ) {
                Ok(f) => f,
                Err(e) => {
                    d.destroy_shader_module(vs, None);
                    return Err(GpuError::Vk {
                        what: "vkCreateShaderModule",
                        result: e,
                    });
                }
            };
            let entry = c"main";
            let stages = [
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::VERTEX)
                    .module(vs)
                    .name(entry),
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::FRAGMENT)
                    .module(fs)
                    .name(entry),
            ];
            let (bindings, attrs): (
                Vec<vk::VertexInputBindingDescription>,
                Vec<vk::VertexInputAttributeDescription>,
            ) = match desc.vertex {
                Some((stride, list)) => (
                    vec![vk::VertexInputBindingDescription {
                        binding: 0,
                        stride,
                        input_rate: vk::VertexInputRate::VERTEX,
                    }],
                    list.iter()
                        .map(
                            |&(location, format, offset)| vk::VertexInputAttributeDescription {
                                location,
                                binding: 0,
                                format,
                                offset,
                            },
                        )
                        .collect(),
                ),
                None => (vec![], vec![]),
            };
            let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
                .vertex_binding_descriptions(&bindings)
                .vertex_attribute_descriptions(&attrs);
            let assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
                .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
            let viewport = vk::PipelineViewportStateCreateInfo::default()
                .viewport_count(1)
                .scissor_count(1);
            let raster = vk::PipelineRasterizationStateCreateInfo::default()
                .polygon_mode(vk::PolygonMode::FILL)
                .cull_mode(vk::CullModeFlags::NONE)
                .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
                .line_width(1.0);
            let multisample = vk::PipelineMultisampleStateCreateInfo::default()
                .rasterization_samples(vk::SampleCountFlags::TYPE_1);
            let depth = vk::PipelineDepthStencilStateCreateInfo::default()
                .depth_test_enable(desc.depth_format.is_some())
                .depth_write_enable(desc.depth_format.is_some())
                .depth_compare_op(vk::CompareOp::LESS);
            let blend_attachments: Vec<vk::PipelineColorBlendAttachmentState> = desc
                .color_formats
                .iter()
                .map(|_| {
                    vk::PipelineColorBlendAttachmentState::default()
                        .color_write_mask(vk::ColorComponentFlags::RGBA)
                })
                .collect();
            let blend =
                vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
            let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
            let dynamic =
                vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
            let mut rendering = vk::PipelineRenderingCreateInfo::default()
                .color_attachment_formats(desc.color_formats);
            if let Some(df) = desc.depth_format {
                rendering = rendering.depth_attachment_format(df);
            }
            let info = vk::GraphicsPipelineCreateInfo::default()
                .stages(&stages)
                .vertex_input_state(&vertex_input)
                .input_assembly_state(&assembly)
                .viewport_state(&viewport)
                .rasterization_state(&raster)
                .multisample_state(&multisample)
                .depth_stencil_state(&depth)
                .color_blend_state(&blend)
                .dynamic_state(&dynamic)
                .layout(layout)
                .push_next(&mut rendering);
            let result = d.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None);
            d.destroy_shader_module(vs, None);
            d.destroy_shader_module(fs, None);
            let raw = result.map_err(|(_, e)| GpuError::Vk {
                what: "vkCreateGraphicsPipelines",
                result: e,
            })?[0];
            gpu.name(raw, desc.name);
            guard.raw = raw;
            Ok(guard)
        }
    }
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe {
            if self.raw != vk::Pipeline::null() {
                self.gpu.device.destroy_pipeline(self.raw, None);
            }
            self.gpu.device.destroy_pipeline_layout(self.layout, None);
            self.gpu
                .device
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// A descriptor pool from which sets are allocated; frees them all in Drop.
pub struct DescriptorPool {
    gpu: Arc<Gpu>,
    pub raw: vk::DescriptorPool,
}

impl DescriptorPool {
    pub fn new(gpu: &Arc<Gpu>, name: &str, max_sets: u32) -> Result<DescriptorPool, GpuError> {
        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER,
                descriptor_count: 4 * max_sets,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::SAMPLED_IMAGE,
                descriptor_count: 8 * max_sets,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::SAMPLER,
                descriptor_count: 4 * max_sets,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::STORAGE_BUFFER,
                descriptor_count: 4 * max_sets,
            },
        ];
        let info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(max_sets)
            .pool_sizes(&sizes);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_descriptor_pool(&info, None) }
            .vk("vkCreateDescriptorPool")?;
        gpu.name(raw, name);
        Ok(DescriptorPool {
            gpu: gpu.clone(),
            raw,
        })
    }

    pub fn allocate(&self, layout: vk::DescriptorSetLayout) -> Result<vk::DescriptorSet, GpuError> {
        let layouts = [layout];
        let info = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(self.raw)
            .set_layouts(&layouts);
        // SAFETY: a live pool and layout.
        Ok(unsafe { self.gpu.device.allocate_descriptor_sets(&info) }
            .vk("vkAllocateDescriptorSets")?[0])
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe { self.gpu.device.destroy_descriptor_pool(self.raw, None) };
    }
}

/// A nearest-filtering sampler (the G-buffer and HDR reads use texelFetch).
pub struct Sampler {
    gpu: Arc<Gpu>,
    pub raw: vk::Sampler,
}

impl Sampler {
    pub fn nearest(gpu: &Arc<Gpu>, name: &str) -> Result<Sampler, GpuError> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_sampler(&info, None) }.vk("vkCreateSampler")?;
        gpu.name(raw, name);
        Ok(Sampler {
            gpu: gpu.clone(),
            raw,
        })
    }
}

impl Sampler {
    /// A sampler with the given wrap modes and filters; `max_lod` limits
    /// the mip levels used (0: base level only).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        wrap_u: vk::SamplerAddressMode,
        wrap_v: vk::SamplerAddressMode,
        mag: vk::Filter,
        min: vk::Filter,
        mip: vk::SamplerMipmapMode,
        max_lod: f32,
    ) -> Result<Sampler, GpuError> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(mag)
            .min_filter(min)
            .mipmap_mode(mip)
            .address_mode_u(wrap_u)
            .address_mode_v(wrap_v)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .min_lod(0.0)
            .max_lod(max_lod);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_sampler(&info, None) }.vk("vkCreateSampler")?;
        gpu.name(raw, name);
        Ok(Sampler {
            gpu: gpu.clone(),
            raw,
        })
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe { self.gpu.device.destroy_sampler(self.raw, None) };
    }
}

/// A timestamp query pool of `count` queries.
pub struct QueryPool {
    gpu: Arc<Gpu>,
    pub raw: vk::QueryPool,
    pub count: u32,
}

impl QueryPool {
    pub fn timestamps(gpu: &Arc<Gpu>, name: &str, count: u32) -> Result<QueryPool, GpuError> {
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(count);
        // SAFETY: valid create info; destroyed in Drop.
        let raw = unsafe { gpu.device.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
        gpu.name(raw, name);
        Ok(QueryPool {
            gpu: gpu.clone(),
            raw,
            count,
        })
    }

    /// The timestamps in nanoseconds (after the commands that wrote them completed).
    pub fn read_ns(&self) -> Result<Vec<f64>, GpuError> {
        let mut data = vec![0u64; self.count as usize];
        // SAFETY: all queries were written by completed commands.
        unsafe {
            self.gpu.device.get_query_pool_results(
                self.raw,
                0,
                &mut data,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .vk("vkGetQueryPoolResults")?;
        Ok(data
            .iter()
            .map(|&t| t as f64 * self.gpu.timestamp_period_ns)
            .collect())
    }
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use.
        unsafe { self.gpu.device.destroy_query_pool(self.raw, None) };
    }
}
