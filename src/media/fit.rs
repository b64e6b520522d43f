//! From the scene's medium descriptions to the media a render tracks: unbounded fog
//! (`--fog` without `min`/`max`) is fitted to a box around the scene and the camera, media
//! no path can enter are dropped, and the rest are built ([`build_media`]).
//!
//! An unbounded medium would extinguish every light at infinity (sun, sky) completely, so
//! a fog given without bounds fills the scene's bounds grown to hold the eye, plus a margin
//! of 10 % of that box's diagonal on every side ([`fit_box`]).

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::build::build_media;
use super::tracking::MediaSet;
use crate::scene::{BoundsDesc, MediumDesc, MeshData};

/// The box an unbounded fog fills: `scene` (min, max; m) grown to contain `eye`, then by
/// 10 % of its diagonal (at least 0.1 mm) on every side. `None` when `scene` is empty
/// (min > max on some axis): there is nothing to fit.
pub fn fit_box(scene: (Vec3, Vec3), eye: Vec3) -> Option<(Vec3, Vec3)> {
    let (lo, hi) = scene;
    if !lo.cmple(hi).all() {
        return None;
    }
    let (lo, hi) = (lo.min(eye), hi.max(eye));
    let margin = 0.1 * (hi - lo).length().max(1e-3);
    Some((lo - Vec3::splat(margin), hi + Vec3::splat(margin)))
}

/// Everything [`build_scene_media`] reads.
pub struct SceneMediaRequest<'a> {
    /// The scene's media as described (scene file, glTF, `--fog`).
    pub descs: &'a [MediumDesc],
    /// Indices into `descs` of the unbounded media to fit to the scene ([`fit_box`]);
    /// out-of-range indices and media that have bounds are ignored.
    pub fit: &'a [usize],
    /// World bounds of the scene's geometry (min, max), m.
    pub scene_bounds: (Vec3, Vec3),
    /// The camera's position, m.
    pub eye: Vec3,
    /// True for a boundary mesh that is also drawn as an *opaque* surface: no path can
    /// enter it, so its medium is skipped (tracking it would only cost time). Transmissive
    /// boundaries (KHR_materials_volume glass) keep their interior medium.
    pub drawn_opaque: &'a dyn Fn(&Arc<MeshData>) -> bool,
}

impl std::fmt::Debug for SceneMediaRequest<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneMediaRequest")
            .field("descs", &self.descs.len())
            .field("fit", &self.fit)
            .field("scene_bounds", &self.scene_bounds)
            .field("eye", &self.eye)
            .finish_non_exhaustive()
    }
}

/// The media a render tracks (see the module docs) and the notes that say what was fitted
/// or skipped. `Err` is [`build_media`]'s message.
pub fn build_scene_media(req: &SceneMediaRequest<'_>) -> Result<(MediaSet, Vec<String>), String> {
    let (descs, notes) = prepare_scene_media(req);
    Ok((build_media(&descs, Path::new("."))?, notes))
}

/// [`build_scene_media`] before the build: the fitted and filtered descriptions, and the
/// notes.
pub fn prepare_scene_media(req: &SceneMediaRequest<'_>) -> (Vec<MediumDesc>, Vec<String>) {
    let mut descs = req.descs.to_vec();
    let mut notes = Vec::new();
    if let Some((lo, hi)) = fit_box(req.scene_bounds, req.eye) {
        for &i in req.fit {
            let Some(d) = descs.get_mut(i) else { continue };
            if matches!(d.bounds, BoundsDesc::Infinite) {
                d.bounds = BoundsDesc::Box {
                    transform: Mat4::from_translation(0.5 * (lo + hi)) * Mat4::from_scale(hi - lo),
                };
                notes.push(format!(
                    "medium '{}' fills the box {:?} .. {:?} m around the scene and the camera (give min/max to choose)",
                    d.name,
                    lo.to_array(),
                    hi.to_array()
                ));
            }
        }
    }
    descs.retain(|d| match &d.bounds {
        BoundsDesc::Mesh { mesh, .. } if (req.drawn_opaque)(mesh) => {
            notes.push(format!(
                "medium '{}' skipped: its boundary is an opaque surface (no path can enter it)",
                d.name
            ));
            false
        }
        _ => true,
    });
    (descs, notes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_fog_spec;

    fn fog(name: &str) -> MediumDesc {
        let mut m = parse_fog_spec("visibility=300m").expect("a valid fog spec");
        m.name = name.into();
        m
    }

    fn request<'a>(
        descs: &'a [MediumDesc],
        fit: &'a [usize],
        drawn_opaque: &'a dyn Fn(&Arc<MeshData>) -> bool,
    ) -> SceneMediaRequest<'a> {
        SceneMediaRequest {
            descs,
            fit,
            scene_bounds: (Vec3::ZERO, Vec3::ONE),
            eye: Vec3::new(0.5, 0.5, 3.0),
            drawn_opaque,
        }
    }

    #[test]
    fn fit_box_holds_the_scene_and_the_eye_with_a_ten_percent_margin() {
        let (lo, hi) = fit_box((Vec3::ZERO, Vec3::ONE), Vec3::new(0.5, 0.5, 3.0)).unwrap();
        // Scene ∪ eye is [0,1]×[0,1]×[0,3]: diagonal √11, margin 0.1·√11 on every side.
        let m = 0.1 * 11f32.sqrt();
        let (want_lo, want_hi) = (Vec3::splat(-m), Vec3::new(1.0, 1.0, 3.0) + m);
        // One rounding in the margin and one in each sum: a few ulps of 3.
        assert!((lo - want_lo).abs().max_element() < 1e-6, "{lo} vs {want_lo}");
        assert!((hi - want_hi).abs().max_element() < 1e-6, "{hi} vs {want_hi}");
        assert!(fit_box((Vec3::ONE, Vec3::ZERO), Vec3::ZERO).is_none(), "empty scene");
    }

    #[test]
    fn unbounded_fog_is_fitted_and_bounded_fog_kept() {
        let mut boxed = fog("boxed");
        let given = Mat4::from_scale(Vec3::splat(2.0));
        boxed.bounds = BoundsDesc::Box { transform: given };
        let descs = [fog("unbounded"), boxed, fog("everywhere")];
        let never = |_: &Arc<MeshData>| false;
        // Index 2 is not in the fit list: it stays infinite; index 1 has bounds; 7 is absent.
        let (out, notes) = prepare_scene_media(&request(&descs, &[0, 1, 7], &never));
        let (lo, hi) = fit_box((Vec3::ZERO, Vec3::ONE), Vec3::new(0.5, 0.5, 3.0)).unwrap();
        let BoundsDesc::Box { transform } = out[0].bounds else { panic!("fitted: {:?}", out[0]) };
        // The unit box [−0.5, 0.5]³ maps onto the fitted box (centre ± half the size: a
        // rounding or two, a few ulps of 3).
        for (corner, want) in [(-0.5, lo), (0.5, hi)] {
            let got = transform.transform_point3(Vec3::splat(corner));
            assert!((got - want).abs().max_element() < 1e-6, "corner {corner}: {got} vs {want}");
        }
        assert!(matches!(out[1].bounds, BoundsDesc::Box { transform } if transform == given));
        assert!(matches!(out[2].bounds, BoundsDesc::Infinite));
        assert_eq!(notes.len(), 1, "{notes:?}");
        assert!(notes[0].starts_with("medium 'unbounded' fills the box"), "{notes:?}");
    }

    #[test]
    fn medium_inside_an_opaque_drawn_mesh_is_skipped() {
        let mesh = Arc::new(MeshData::default());
        let mut inside = fog("inside");
        inside.bounds = BoundsDesc::Mesh { mesh: mesh.clone(), transform: Mat4::IDENTITY };
        let descs = [inside, fog("outside")];
        let opaque = |m: &Arc<MeshData>| Arc::ptr_eq(m, &mesh);
        let (out, notes) = prepare_scene_media(&request(&descs, &[], &opaque));
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].name, "outside");
        assert!(notes[0].contains("'inside' skipped"), "{notes:?}");
        let transparent = |_: &Arc<MeshData>| false;
        let (out, _) = prepare_scene_media(&request(&descs, &[], &transparent));
        assert_eq!(out.len(), 2, "a boundary that is not drawn opaque keeps its medium");
    }
}
