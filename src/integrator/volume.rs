//! A real scattering event inside a medium: the new path vertex's next-event estimate
//! (with its equiangular MIS weight) and the next direction, drawn by the phase function
//! or steered towards the nearest lamp ([`LAMP_GUIDE_SHARE`]).

use glam::Vec3;

use super::direct::{EquiangularMis, Guide, Scatter, sample_direct, volume_direction_pdf};
use super::tracer::{LAMP_GUIDE_SHARE, PathState, SUN_GUIDE_MIN_G, SUN_GUIDE_SHARE, Tracer};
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
    // A real collision (probability σ_t/σ_maj at the hero wavelength) scatters off medium k
    // chosen by its hero-σ_s share, so the event's pdf is T_maj·σ_t·σ_s,k/σ_s at the hero
    // wavelength, the same decisions' pdf at wavelength λ feeds r_u, and the throughput
    // takes T_maj·σ_s,k: the albedo σ_s,k/σ_t when the medium is grey (absorption as a
    // weight; see `li`). A purely absorbing point (σ_s = 0) ends the path.
    let (phase, sigma_s) = mp.choose_scatterer(rng.next_f32());
    let sigma_t = mp.sigma_a + mp.sigma_s;
    let share = (sigma_s / mp.sigma_s).map(|v| if v.is_finite() { v } else { 0.0 });
    let pdf = t_maj[0] * sigma_t[0] * share[0];
    if !(pdf > 0.0) {
        return None;
    }
    st.beta *= t_maj * sigma_s / pdf;
    st.r_u *= t_maj * sigma_t * share / pdf;
    if st.beta.is_black() || st.r_u.is_black() {
        return None;
    }
    let eq = seg.eq_seg.map(|s| EquiangularMis {
        seg: s,
        r_u_pre: seg.r_u_pre,
        t: (p - seg.o).dot(seg.d),
        sigma_s,
    });
    let g = phase.mean_cosine();
    let ctx = LightContext::medium(p).with_phase(seg.d, g);
    let lamp = if settings.lamp_guiding {
        t.scene.lights.nearest_lamp(p).and_then(|q| {
            let axis = (q - p).normalize_or_zero();
            (axis != Vec3::ZERO).then_some(Guide::Lamp(axis))
        })
    } else {
        None
    };
    let guide = lamp.or_else(|| {
        if settings.sun_guiding && g >= SUN_GUIDE_MIN_G {
            t.scene.lights.sun_direction().map(|axis| Guide::Sun { axis, g })
        } else {
            None
        }
    });
    let wo = seg.wo;
    st.l += st.beta
        * sample_direct::<MEDIA>(t, rng, &ctx, wo, Scatter::Volume { phase, guide }, st.r_u, eq);
    let u_dir = t.sampler.next_2d();
    let u_guide = t.sampler.next_1d();
    let wi = match guide {
        Some(Guide::Lamp(axis)) if u_guide < LAMP_GUIDE_SHARE => {
            Some(sample_uniform_angle(axis, u_dir))
        }
        Some(Guide::Sun { axis, g }) if u_guide < SUN_GUIDE_SHARE => {
            Some(crate::media::sample_henyey_greenstein(-axis, g, u_dir))
        }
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
    let u_rr = t.sampler.next_1d();
    if !st.survives_roulette(u_rr) {
        return None;
    }
    Some(Ray::new(p, wi))
}
