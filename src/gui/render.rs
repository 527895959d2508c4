//! The particle renderer: a wgpu pipeline that draws every particle as an
//! instanced, depth-tested sprite (a shaded disc facing the camera, sized by
//! the particle) into an off-screen texture that egui shows as an image.
//! Rendering off-screen keeps the pipeline independent of egui's own render
//! pass (no shared depth buffer needed) and works the same in a window, in
//! the kittest harness and for screenshots.

use eframe::egui;
use eframe::egui_wgpu::{self, wgpu};
use nalgebra::{Matrix4, Point3, Vector3};

const SHADER: &str = r#"
struct Uniforms {
    view_proj: mat4x4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
};
@group(0) @binding(0) var<uniform> u: Uniforms;

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32,
           @location(0) center: vec3<f32>,
           @location(1) radius: f32,
           @location(2) color: vec4<f32>) -> VsOut {
    var corners = array<vec2<f32>, 4>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0),
        vec2<f32>(-1.0, 1.0), vec2<f32>(1.0, 1.0));
    let c = corners[vi];
    let world = center + (u.right.xyz * c.x + u.up.xyz * c.y) * radius;
    var out: VsOut;
    out.pos = u.view_proj * vec4<f32>(world, 1.0);
    out.uv = c;
    out.color = color;
    return out;
}

@fragment
fn fs_main(v: VsOut) -> @location(0) vec4<f32> {
    let r2 = dot(v.uv, v.uv);
    if (r2 > 1.0) {
        discard;
    }
    let shade = 0.55 + 0.45 * sqrt(1.0 - r2);
    return vec4<f32>(v.color.rgb * shade, 1.0);
}
"#;

/// One particle on the GPU [km, linear RGBA].
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Instance {
    pub center_km: [f32; 3],
    pub radius_km: f32,
    pub color: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Uniforms {
    view_proj: [[f32; 4]; 4],
    right: [f32; 4],
    up: [f32; 4],
}

/// The orbit camera shared by the viewports (linked cameras).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub target_km: [f32; 3],
    pub distance_km: f32,
    pub yaw: f32,
    pub pitch: f32,
    /// Top-down orthographic view of the xy plane, as the paper's figures.
    pub xy: bool,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            target_km: [0.0; 3],
            distance_km: 8000.0,
            yaw: 0.6,
            pitch: 0.5,
            xy: true,
        }
    }
}

impl Camera {
    /// View-projection matrix (wgpu clip space, z in [0, 1]) and the
    /// camera's right and up vectors for the sprites.
    pub fn matrices(&self, aspect: f32) -> (Matrix4<f32>, Vector3<f32>, Vector3<f32>) {
        let target = Point3::from(self.target_km);
        let (eye, up) = if self.xy {
            (
                target + Vector3::new(0.0, 0.0, self.distance_km),
                Vector3::y(),
            )
        } else {
            let (cy, sy, cp, sp) = (
                self.yaw.cos(),
                self.yaw.sin(),
                self.pitch.cos(),
                self.pitch.sin(),
            );
            (
                target + Vector3::new(cp * sy, -cp * cy, sp) * self.distance_km,
                Vector3::z(),
            )
        };
        let view = Matrix4::look_at_rh(&eye, &target, &up);
        let far = 4.0 * self.distance_km + 1e5;
        let proj = if self.xy {
            let half = 0.5 * self.distance_km;
            Matrix4::new_orthographic(-half * aspect, half * aspect, -half, half, 1.0, far)
        } else {
            Matrix4::new_perspective(aspect, 0.8, 0.01 * self.distance_km, far)
        };
        // nalgebra projects z to [-1, 1] (OpenGL); wgpu wants [0, 1].
        let gl_to_wgpu = Matrix4::new(
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0, 1.0,
        );
        let right = Vector3::new(view[(0, 0)], view[(0, 1)], view[(0, 2)]);
        let cam_up = Vector3::new(view[(1, 0)], view[(1, 1)], view[(1, 2)]);
        (gl_to_wgpu * proj * view, right, cam_up)
    }

    /// Frames the bulk of the given points: the 2nd to 98th percentile on
    /// each axis, so a few far ejecta do not shrink the bodies to dots.
    pub fn fit(&mut self, points_km: &[[f32; 3]]) {
        if points_km.is_empty() {
            return;
        }
        let mut lo = [0.0_f32; 3];
        let mut hi = [0.0_f32; 3];
        let mut axis: Vec<f32> = Vec::with_capacity(points_km.len());
        for d in 0..3 {
            axis.clear();
            axis.extend(points_km.iter().map(|p| p[d]).filter(|v| v.is_finite()));
            if axis.is_empty() {
                return;
            }
            axis.sort_by(f32::total_cmp);
            let at = |q: f32| axis[((axis.len() - 1) as f32 * q).round() as usize];
            lo[d] = at(0.02);
            hi[d] = at(0.98);
        }
        self.target_km = [
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        ];
        let span = (0..3).map(|d| hi[d] - lo[d]).fold(1e-6_f32, f32::max);
        self.distance_km = 1.4 * span;
    }
}

struct Target {
    size: [u32; 2],
    color: wgpu::Texture,
    depth: wgpu::TextureView,
    texture_id: egui::TextureId,
    instances: wgpu::Buffer,
    capacity: usize,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// The pipeline and one render target per viewport.
pub struct ParticleRenderer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    targets: Vec<Option<Target>>,
}

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

impl ParticleRenderer {
    pub fn new(device: &wgpu::Device, viewports: usize) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("particles"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("particles"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("particles"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("particles"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Instance>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32x4],
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            pipeline,
            layout,
            targets: (0..viewports).map(|_| None).collect(),
        }
    }

    fn target(
        &mut self,
        rs: &egui_wgpu::RenderState,
        k: usize,
        size: [u32; 2],
        n: usize,
    ) -> &mut Target {
        let device = &rs.device;
        let fits = self.targets[k]
            .as_ref()
            .is_some_and(|t| t.size == size && t.capacity >= n);
        if !fits {
            let texture = |format, usage, label| {
                device.create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size[0],
                        height: size[1],
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
            };
            let color = texture(
                COLOR_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
                "particles colour",
            );
            let depth = texture(
                DEPTH_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
                "particles depth",
            )
            .create_view(&Default::default());
            let view = color.create_view(&Default::default());
            let mut renderer = rs.renderer.write();
            let texture_id = match self.targets[k].take() {
                Some(old) => {
                    renderer.update_egui_texture_from_wgpu_texture(
                        device,
                        &view,
                        wgpu::FilterMode::Linear,
                        old.texture_id,
                    );
                    old.texture_id
                }
                None => renderer.register_native_texture(device, &view, wgpu::FilterMode::Linear),
            };
            let capacity = n.max(1024).next_power_of_two();
            let instances = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("particles"),
                size: (capacity * std::mem::size_of::<Instance>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("camera"),
                size: std::mem::size_of::<Uniforms>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("camera"),
                layout: &self.layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                }],
            });
            self.targets[k] = Some(Target {
                size,
                color,
                depth,
                texture_id,
                instances,
                capacity,
                uniforms,
                bind_group,
            });
        }
        self.targets[k].as_mut().expect("target just made")
    }

    /// Draws `instances` as seen by `camera` into viewport `k`'s texture of
    /// `size` pixels and returns the egui texture to show.
    pub fn draw(
        &mut self,
        rs: &egui_wgpu::RenderState,
        k: usize,
        size: [u32; 2],
        camera: &Camera,
        instances: &[Instance],
    ) -> egui::TextureId {
        let size = [size[0].clamp(16, 4096), size[1].clamp(16, 4096)];
        let (view_proj, right, up) = camera.matrices(size[0] as f32 / size[1] as f32);
        let pipeline = self.pipeline.clone();
        let t = self.target(rs, k, size, instances.len());
        let u = Uniforms {
            view_proj: view_proj.into(),
            right: [right.x, right.y, right.z, 0.0],
            up: [up.x, up.y, up.z, 0.0],
        };
        rs.queue
            .write_buffer(&t.uniforms, 0, bytemuck::bytes_of(&u));
        rs.queue
            .write_buffer(&t.instances, 0, bytemuck::cast_slice(instances));
        let view = t.color.create_view(&Default::default());
        let mut encoder = rs
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("particles"),
            });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("particles"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.012,
                            g: 0.012,
                            b: 0.02,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &t.bind_group, &[]);
            pass.set_vertex_buffer(0, t.instances.slice(..));
            pass.draw(0..4, 0..instances.len() as u32);
        }
        rs.queue.submit([encoder.finish()]);
        t.texture_id
    }
}

/// sRGB byte to linear light (the colour texture is sRGB).
pub fn linear([r, g, b]: [u8; 3]) -> [f32; 4] {
    let f = |c: u8| {
        let c = f32::from(c) / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    [f(r), f(g), f(b), 1.0]
}
