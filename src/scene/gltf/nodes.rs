//! The node walk: world transforms, mesh placements (with EXT_mesh_gpu_instancing),
//! cameras and KHR_lights_punctual lights.

use super::Loader;
use super::media::parse_extras;
use crate::scene::error::SceneErrorKind as K;
use crate::scene::medium::volume_medium;
use crate::scene::types::*;
use glam::{Mat4, Vec3};
use gltf::accessor::{DataType, Dimensions};
use std::sync::Arc;

/// Deepest node hierarchy accepted (guards the recursive walk; real files are far below).
const MAX_NODE_DEPTH: usize = 512;

impl<'a> Loader<'a> {
    pub(super) fn walk(
        &mut self,
        node: gltf::Node,
        parent: Mat4,
        stack: &mut Vec<usize>,
    ) -> Result<(), K> {
        if stack.contains(&node.index()) {
            return Err(K::Gltf(format!("node {} is its own ancestor (cycle)", node.index())));
        }
        if stack.len() >= MAX_NODE_DEPTH {
            return Err(K::Gltf(format!("node hierarchy deeper than {MAX_NODE_DEPTH}")));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(K::InvalidValue {
                key: format!("nodes[{}].transform", node.index()),
                message: "non-finite transform".into(),
            });
        }
        let node_name =
            node.name().map(str::to_string).unwrap_or_else(|| format!("node{}", node.index()));

        if let Some(mesh) = node.mesh() {
            let prims = self.mesh(&mesh)?;
            let extras = parse_extras(node.extras());
            let transforms: Vec<Mat4> = match self.gpu_instances(&node)? {
                Some(locals) => {
                    self.features.gpu_instanced_nodes += 1;
                    locals.into_iter().map(|m| world * m).collect()
                }
                None => vec![world],
            };
            let is_medium = match &extras {
                Some(ex) => self.medium_node(&node, &node_name, &mesh, &prims, ex, &transforms)?,
                None => false,
            };
            if !is_medium {
                let volumes = self.volume_interiors(&prims);
                for t in transforms {
                    for m in &prims {
                        self.scene.meshes.push(MeshInstance {
                            mesh: Arc::clone(m),
                            transform: t,
                            node_name: node_name.clone(),
                            extras: extras.clone(),
                        });
                    }
                    for (m, sigma_a, name) in &volumes {
                        self.scene.media.push(volume_medium(
                            format!("{node_name}: {name} (KHR_materials_volume)"),
                            *sigma_a,
                            Arc::clone(m),
                            t,
                        ));
                    }
                }
            }
        }
        if node.mesh().is_none()
            && parse_extras(node.extras()).is_some_and(|e| e.get("participating_medium").is_some())
        {
            self.scene.info.warnings.push(format!(
                "node \"{node_name}\" has participating_medium in its extras but no mesh to \
                 bound it; ignored"
            ));
        }
        if let Some(cam) = node.camera() {
            let key = format!("cameras[{}]", cam.index());
            let projection = match cam.projection() {
                gltf::camera::Projection::Perspective(p) => {
                    let yfov = p.yfov();
                    if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                        return Err(K::InvalidValue {
                            key: format!("{key}.yfov"),
                            message: format!("{yfov} not in (0, π)"),
                        });
                    }
                    let aspect = p.aspect_ratio().filter(|a| a.is_finite() && *a > 0.0);
                    Projection::Perspective { yfov_rad: yfov, aspect }
                }
                gltf::camera::Projection::Orthographic(o) => {
                    let (xmag, ymag) = (o.xmag(), o.ymag());
                    if !(xmag.is_finite() && ymag.is_finite() && xmag != 0.0 && ymag != 0.0) {
                        return Err(K::InvalidValue {
                            key: format!("{key}.orthographic"),
                            message: format!(
                                "xmag {xmag}, ymag {ymag} must be finite and non-zero"
                            ),
                        });
                    }
                    Projection::Orthographic { xmag_m: xmag.abs(), ymag_m: ymag.abs() }
                }
            };
            let (_, rot, trans) = world.to_scale_rotation_translation();
            let rot = if rot.is_finite() { rot.normalize() } else { glam::Quat::IDENTITY };
            self.scene.cameras.push(CameraDesc {
                name: cam.name().map(str::to_string).unwrap_or_else(|| node_name.clone()),
                projection,
                transform: Mat4::from_rotation_translation(rot, trans),
            });
        }
        if let Some(light) = node.light() {
            self.light(&light, world, &node_name)?;
        }
        stack.push(node.index());
        for child in node.children() {
            self.walk(child, world, stack)?;
        }
        stack.pop();
        Ok(())
    }
    /// EXT_mesh_gpu_instancing: per-instance local transforms (T · R · S), if the node has
    /// the extension with float attributes.
    fn gpu_instances(&mut self, node: &gltf::Node) -> Result<Option<Vec<Mat4>>, K> {
        let Some(ext) = node.extension_value("EXT_mesh_gpu_instancing") else {
            return Ok(None);
        };
        let what = format!("node {} EXT_mesh_gpu_instancing", node.index());
        let attrs = ext.get("attributes").and_then(|a| a.as_object());
        let accessor = |name: &str| -> Result<Option<gltf::Accessor<'a>>, K> {
            match attrs.and_then(|a| a.get(name)) {
                None => Ok(None),
                Some(v) => {
                    let i = v
                        .as_u64()
                        .ok_or_else(|| K::Gltf(format!("{what}: {name} is not an index")))?;
                    self.doc.accessors().nth(i as usize).map(Some).ok_or_else(|| {
                        K::Gltf(format!("{what}: {name} accessor {i} does not exist"))
                    })
                }
            }
        };
        let (t, r, s) = (accessor("TRANSLATION")?, accessor("ROTATION")?, accessor("SCALE")?);
        if [&t, &r, &s].iter().any(|a| a.as_ref().is_some_and(|a| a.data_type() != DataType::F32)) {
            self.scene
                .info
                .warnings
                .push(format!("{what}: quantized attributes not supported; instancing ignored"));
            return Ok(None);
        }
        let buffers = self.buffers;
        let get = |b: gltf::Buffer<'a>| buffers.get(b.index()).map(Vec::as_slice);
        let mut count: Option<usize> = None;
        let mut read3 =
            |acc: &Option<gltf::Accessor<'a>>, name: &str| -> Result<Option<Vec<Vec3>>, K> {
                let Some(acc) = acc else { return Ok(None) };
                if !self.check_accessor(
                    acc,
                    &format!("{what} {name}"),
                    &[DataType::F32],
                    Dimensions::Vec3,
                )? {
                    return Ok(None);
                }
                let v: Vec<Vec3> = gltf::accessor::Iter::<[f32; 3]>::new(acc.clone(), get)
                    .map(|it| it.map(Vec3::from_array).collect())
                    .unwrap_or_default();
                count = Some(count.unwrap_or(v.len()).min(v.len()));
                Ok(Some(v))
            };
        let tr = read3(&t, "TRANSLATION")?;
        let sc = read3(&s, "SCALE")?;
        let mut rot: Option<Vec<glam::Quat>> = None;
        if let Some(acc) = &r {
            if self.check_accessor(
                acc,
                &format!("{what} ROTATION"),
                &[DataType::F32],
                Dimensions::Vec4,
            )? {
                let v: Vec<glam::Quat> = gltf::accessor::Iter::<[f32; 4]>::new(acc.clone(), get)
                    .map(|it| it.map(glam::Quat::from_array).collect())
                    .unwrap_or_default();
                count = Some(count.unwrap_or(v.len()).min(v.len()));
                rot = Some(v);
            }
        }
        let Some(n) = count else { return Ok(None) };
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let t = tr.as_ref().and_then(|v| v.get(i)).copied().unwrap_or(Vec3::ZERO);
            let s = sc.as_ref().and_then(|v| v.get(i)).copied().unwrap_or(Vec3::ONE);
            let q = rot.as_ref().and_then(|v| v.get(i)).copied().unwrap_or(glam::Quat::IDENTITY);
            let m = Mat4::from_scale_rotation_translation(s, q.normalize(), t);
            if !m.is_finite() {
                return Err(K::InvalidValue {
                    key: format!("{what} instance {i}"),
                    message: "non-finite transform".into(),
                });
            }
            out.push(m);
        }
        Ok(Some(out))
    }

    fn light(
        &mut self,
        light: &gltf::khr_lights_punctual::Light,
        world: Mat4,
        node_name: &str,
    ) -> Result<(), K> {
        use gltf::khr_lights_punctual::Kind;
        let key = format!("KHR_lights_punctual.lights[{}]", light.index());
        let intensity = light.intensity();
        if !(intensity.is_finite() && intensity >= 0.0) {
            return Err(K::InvalidValue {
                key: format!("{key}.intensity"),
                message: format!("{intensity} must be finite and ≥ 0"),
            });
        }
        let color = light.color();
        if !color.iter().all(|c| c.is_finite() && *c >= 0.0) {
            return Err(K::InvalidValue {
                key: format!("{key}.color"),
                message: format!("{color:?} must be finite and ≥ 0"),
            });
        }
        let kind = match light.kind() {
            Kind::Directional => LightKind::Directional { illuminance_lux: intensity },
            Kind::Point => LightKind::Point { intensity_cd: intensity },
            Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                let half_pi = std::f32::consts::FRAC_PI_2;
                if !(inner_cone_angle >= 0.0
                    && inner_cone_angle < outer_cone_angle
                    && outer_cone_angle <= half_pi + 1e-6)
                {
                    return Err(K::InvalidValue {
                        key: format!("{key}.spot"),
                        message: format!(
                            "need 0 ≤ inner ({inner_cone_angle}) < outer ({outer_cone_angle}) ≤ π/2"
                        ),
                    });
                }
                LightKind::Spot {
                    intensity_cd: intensity,
                    inner_cone_rad: inner_cone_angle,
                    outer_cone_rad: outer_cone_angle.min(half_pi),
                }
            }
        };
        let range = light.range().filter(|r| r.is_finite() && *r > 0.0);
        self.scene.lights.push(Light {
            name: light.name().map(str::to_string).unwrap_or_else(|| node_name.to_string()),
            kind,
            color,
            position: world.transform_point3(Vec3::ZERO),
            direction: world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
            range_m: range,
        });
        Ok(())
    }
}
