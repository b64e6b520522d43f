//! A real scattering event inside a medium: the new path vertex's next-event estimate
//! (with its equiangular MIS weight) and the next direction, drawn by the phase function
//! or steered towards the nearest lamp ([`LAMP_GUIDE_SHARE`]).

use glam::Vec3;

use super::direct::{EquiangularMis, Scatter, sample_direct, volume_direction_pdf};
use super::tracer::{LAMP_GUIDE_SHARE, PathState, Tracer};
use crate::geometry::Ray;
use crate::lights::LightContext;
use crate::media::{MediumPoint, RaySegment};
use crate::sampling::{Pcg32, sample_uniform_angle};
use crate::spectral::SampledSpectrum;

/// The ray segment a tentative collision lies on, as the scattering vertex's MIS sees it.
pub(super) struct SegmentView<'s> {
    /// The segment's closed form when equiangular sampling ran on it.
    pub eq_seg: Option<&'s RaySegment>,
    /// Origin, m.
    pub o: Vec3,
    /// Unit direction.
    pub d: Vec3,
    /// `r_u` at the origin.
    pub r_u_pre: SampledSpectrum,
    /// Direction back along the segment (−d).
    pub wo: Vec3,
}

/// Scatter at `p` (a tentative collision that delta tracking made real): count the
/// vertex, weigh by the chosen medium's σ_s, add the next-event estimate, and draw the
/// next direction. Returns the next ray, or `None` when the path ends here.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn scatter_in_medium<const MEDIA: bool>(
    t: &mut Tracer<'_, '_>,
    st: &mut PathState,
    seg: &SegmentView<'_>,
    p: Vec3,
    mp: &MediumPoint,
    t_maj: SampledSpectrum,
    rng: &mut Pcg32,
) -> Option<Ray> {
    let settings = t.settings;
    st.depth += 1;
    st.volume_events += 1;
    if st.depth >= settings.max_depth.max(1) || st.volume_events > settings.max_volume_events {
        return None;
    }
    // Pick the scattering medium by its hero-σ_s share; the event's pdf is T_maj·σ_s,k at
    // the hero wavelength.
    let (phase, sigma_s) = mp.choose_scatterer(rng.next_f32());
    let pdf = t_maj[0] * sigma_s[0];
    if !(pdf > 0.0) {
        return None;
    }
    st.beta *= t_maj * sigma_s / pdf;
    st.r_u *= t_maj * sigma_s / pdf;
    if st.beta.is_black() || st.r_u.is_black() {
        return None;
    }
    let eq = seg.eq_seg.map(|s| EquiangularMis {
        seg: s,
        r_u_pre: seg.r_u_pre,
        t: (p - seg.o).dot(seg.d),
        sigma_s,
    });
    let ctx = LightContext::medium(p).with_phase(seg.d, phase.mean_cosine());
    let guide = if settings.lamp_guiding {
        t.scene.lights.nearest_lamp(p).and_then(|q| {
            let axis = (q - p).normalize_or_zero();
            (axis != Vec3::ZERO).then_some(axis)
        })
    } else {
        None
    };
    let wo = seg.wo;
    st.l += st.beta
        * sample_direct::<MEDIA>(t, rng, &ctx, wo, Scatter::Volume { phase, guide }, st.r_u, eq);
    let u_dir = t.sampler.next_2d();
    let u_guide = t.sampler.next_1d();
    let wi = match guide {
        Some(axis) if u_guide < LAMP_GUIDE_SHARE => Some(sample_uniform_angle(axis, u_dir)),
        _ => phase.sample(wo, u_dir).map(|ps| ps.wi),
    }?;
    let pv = phase.eval(wo, wi);
    let pdf = volume_direction_pdf(phase, guide, wo, wi);
    if !(pdf > 0.0 && pdf.is_finite() && pv > 0.0) {
        return None;
    }
    st.beta *= pv / pdf;
    st.r_l = st.r_u / pdf;
    st.prev_ctx = ctx;
    st.specular = false;
    Some(Ray::new(p, wi))
}
