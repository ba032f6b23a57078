//! [`Pipeline`]: a graphics pipeline for dynamic rendering, or a compute
//! pipeline ([`Pipeline::compute`]), with its pipeline layout and
//! descriptor-set layout. Built step by step into a
//! value whose `Drop` destroys whatever exists, so a failure at any step
//! leaks nothing.

use super::device::Gpu;
use super::error::{GpuError, VkContext};
use ash::vk;
use std::sync::Arc;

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
    /// The depth test (`LESS`; `GREATER` for reversed Z).
    pub depth_compare: vk::CompareOp,
    /// Vertex stride and `(location, format, offset)` attributes; none for a fullscreen pass.
    pub vertex: Option<(u32, &'a [VertexAttribute])>,
    pub bindings: &'a [vk::DescriptorSetLayoutBinding<'a>],
    pub push_constant_bytes: u32,
    /// The colour attachments (bit `i`: location `i`) that blend
    /// `a src + (1 - a) dst`, `a` the dynamic blend constants' alpha (a
    /// running mean: accumulated samples); 0 blends none.
    pub blend: u32,
}

/// The two shader modules, destroyed when this goes out of scope.
struct Modules<'a> {
    device: &'a ash::Device,
    raw: [vk::ShaderModule; 2],
}

impl Drop for Modules<'_> {
    fn drop(&mut self) {
        for m in self.raw {
            if m != vk::ShaderModule::null() {
                // SAFETY: modules are only needed during pipeline creation.
                unsafe { self.device.destroy_shader_module(m, None) };
            }
        }
    }
}

impl Pipeline {
    pub fn new(gpu: &Arc<Gpu>, desc: &PipelineDesc) -> Result<Pipeline, GpuError> {
        let d = &gpu.device;
        let stages = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
        let mut p = Pipeline::with_layouts(
            gpu,
            desc.name,
            desc.bindings,
            (desc.push_constant_bytes, stages),
        )?;
        // SAFETY: every handle made here is stored in `p` (or `modules`)
        // at once, and their Drop destroys it on any later error.
        unsafe {
            let mut modules = Modules {
                device: d,
                raw: [vk::ShaderModule::null(); 2],
            };
            for (slot, code) in [desc.vertex_spv, desc.fragment_spv].iter().enumerate() {
                gpu.check_fault("vkCreateShaderModule")?;
                modules.raw[slot] = d
                    .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(code), None)
                    .vk("vkCreateShaderModule")?;
            }
            let entry = c"main";
            let stages = [
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::VERTEX)
                    .module(modules.raw[0])
                    .name(entry),
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::FRAGMENT)
                    .module(modules.raw[1])
                    .name(entry),
            ];
            let (bindings, attrs) = vertex_input(desc);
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
                .depth_compare_op(desc.depth_compare);
            let blend_attachments = blend_attachments(desc);
            let blend =
                vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
            let dynamic_states: &[vk::DynamicState] = if desc.blend != 0 {
                &[
                    vk::DynamicState::VIEWPORT,
                    vk::DynamicState::SCISSOR,
                    vk::DynamicState::BLEND_CONSTANTS,
                ]
            } else {
                &[vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR]
            };
            let dynamic =
                vk::PipelineDynamicStateCreateInfo::default().dynamic_states(dynamic_states);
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
                .layout(p.layout)
                .push_next(&mut rendering);
            gpu.check_fault("vkCreateGraphicsPipelines")?;
            p.raw = d
                .create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
                .map_err(|(_, e)| GpuError::Vk {
                    what: "vkCreateGraphicsPipelines",
                    result: e,
                })?[0];
            gpu.name(p.raw, desc.name);
            Ok(p)
        }
    }

    /// A compute pipeline of the shader `spv` (entry `main`), its set's
    /// `bindings` and `push_constant_bytes` of push constants.
    pub fn compute(
        gpu: &Arc<Gpu>,
        name: &str,
        spv: &[u32],
        bindings: &[vk::DescriptorSetLayoutBinding],
        push_constant_bytes: u32,
    ) -> Result<Pipeline, GpuError> {
        let d = &gpu.device;
        let stage = vk::ShaderStageFlags::COMPUTE;
        let mut p = Pipeline::with_layouts(gpu, name, bindings, (push_constant_bytes, stage))?;
        // SAFETY: the module is destroyed by `modules` on every path; the
        // pipeline is stored in `p` at once.
        unsafe {
            let mut modules = Modules {
                device: d,
                raw: [vk::ShaderModule::null(); 2],
            };
            gpu.check_fault("vkCreateShaderModule")?;
            modules.raw[0] = d
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(spv), None)
                .vk("vkCreateShaderModule")?;
            let info = vk::ComputePipelineCreateInfo::default()
                .stage(
                    vk::PipelineShaderStageCreateInfo::default()
                        .stage(stage)
                        .module(modules.raw[0])
                        .name(c"main"),
                )
                .layout(p.layout);
            gpu.check_fault("vkCreateComputePipelines")?;
            p.raw = d
                .create_compute_pipelines(vk::PipelineCache::null(), &[info], None)
                .map_err(|(_, e)| GpuError::Vk {
                    what: "vkCreateComputePipelines",
                    result: e,
                })?[0];
            gpu.name(p.raw, name);
        }
        Ok(p)
    }

    /// A pipeline value with its descriptor-set layout (`bindings`) and
    /// pipeline layout (push constants of `push.0` bytes for the stages
    /// `push.1`) made, its pipeline still null: what any kind of pipeline
    /// starts from.
    fn with_layouts(
        gpu: &Arc<Gpu>,
        name: &str,
        bindings: &[vk::DescriptorSetLayoutBinding],
        (push_constant_bytes, push_stages): (u32, vk::ShaderStageFlags),
    ) -> Result<Pipeline, GpuError> {
        let d = &gpu.device;
        let mut p = Pipeline {
            gpu: gpu.clone(),
            raw: vk::Pipeline::null(),
            layout: vk::PipelineLayout::null(),
            set_layout: vk::DescriptorSetLayout::null(),
        };
        // SAFETY: every handle made here is stored in `p` at once, and its
        // Drop destroys it on any later error.
        unsafe {
            gpu.check_fault("vkCreateDescriptorSetLayout")?;
            p.set_layout = d
                .create_descriptor_set_layout(
                    &vk::DescriptorSetLayoutCreateInfo::default().bindings(bindings),
                    None,
                )
                .vk("vkCreateDescriptorSetLayout")?;
            gpu.name(p.set_layout, &format!("{name} set layout"));
            let set_layouts = [p.set_layout];
            let ranges = [vk::PushConstantRange::default()
                .stage_flags(push_stages)
                .offset(0)
                .size(push_constant_bytes)];
            let mut layout_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
            if push_constant_bytes > 0 {
                layout_info = layout_info.push_constant_ranges(&ranges);
            }
            gpu.check_fault("vkCreatePipelineLayout")?;
            p.layout = d
                .create_pipeline_layout(&layout_info, None)
                .vk("vkCreatePipelineLayout")?;
            gpu.name(p.layout, &format!("{name} layout"));
        }
        Ok(p)
    }
}

/// The vertex buffer's binding and attributes (none for a fullscreen pass).
fn vertex_input(
    desc: &PipelineDesc,
) -> (
    Vec<vk::VertexInputBindingDescription>,
    Vec<vk::VertexInputAttributeDescription>,
) {
    match desc.vertex {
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
    }
}

/// One blend state per colour attachment: writes all channels; those in
/// `blend`'s mask blend by the constant alpha.
fn blend_attachments(desc: &PipelineDesc) -> Vec<vk::PipelineColorBlendAttachmentState> {
    (0..desc.color_formats.len())
        .map(|i| {
            let a = vk::PipelineColorBlendAttachmentState::default()
                .color_write_mask(vk::ColorComponentFlags::RGBA);
            if desc.blend & (1 << i) != 0 {
                a.blend_enable(true)
                    .src_color_blend_factor(vk::BlendFactor::CONSTANT_ALPHA)
                    .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_CONSTANT_ALPHA)
                    .color_blend_op(vk::BlendOp::ADD)
                    .src_alpha_blend_factor(vk::BlendFactor::CONSTANT_ALPHA)
                    .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_CONSTANT_ALPHA)
                    .alpha_blend_op(vk::BlendOp::ADD)
            } else {
                a
            }
        })
        .collect()
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        // SAFETY: callers wait for the GPU before dropping resources in use;
        // null handles (a failed creation) are skipped.
        unsafe {
            let d = &self.gpu.device;
            if self.raw != vk::Pipeline::null() {
                d.destroy_pipeline(self.raw, None);
            }
            if self.layout != vk::PipelineLayout::null() {
                d.destroy_pipeline_layout(self.layout, None);
            }
            if self.set_layout != vk::DescriptorSetLayout::null() {
                d.destroy_descriptor_set_layout(self.set_layout, None);
            }
        }
    }
}
