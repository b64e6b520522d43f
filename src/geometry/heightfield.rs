//! Height fields intersected directly: a regular grid of heights, each cell two watertight
//! triangles, found by walking a min/max quadtree (a "maximum mipmap", Tevs, Ihrke & Seidel
//! 2008, "Maximum Mipmaps for Fast, Accurate, and Scalable Dynamic Height Field Rendering")
//! in front-to-back order.
//!
//! The grid is axis-aligned in its own space, which is world space (translation and scale
//! only: the ray needs no transform) or a rigid frame (a rotated field: the ray is rotated
//! into the frame, which keeps `t`). The cells' triangles go through the same watertight test as mesh triangles
//! (Woop et al. 2013) with vertex coordinates computed by one function of the grid index —
//! neighbouring cells share bit-identical edges and no ray slips between them — and hit
//! points get the same barycentric error bound (PBR 4e §6.8.5) as triangles.
//!
//! Memory: one f32 per sample plus one (min, max) pair per quadtree node (about ⅓ of a pair
//! per cell), against ~100 bytes per triangle pair of the exploded mesh.

use glam::{Vec2, Vec3};

use super::frame::{RigidFrame, ShapeHit, ShapeSurface};
use super::triangle::{ShearedRay, barycentric_point_error};

/// One level of the min/max quadtree: `w × h` nodes, each the (min, max) height of the
/// cells below it.
#[derive(Clone, Debug, PartialEq)]
struct Level {
    w: u32,
    h: u32,
    min_max: Vec<[f32; 2]>,
}

/// A height field over an axis-aligned world rectangle.
#[derive(Clone, Debug, PartialEq)]
pub struct HeightField {
    /// Samples along x and z (≥ 2 each).
    nx: u32,
    nz: u32,
    /// World x, z of sample (0, 0), m.
    origin: Vec2,
    /// Sample spacing along x and z, m (> 0).
    spacing: Vec2,
    /// World heights y, m, row-major (`j * nx + i`).
    heights: Vec<f32>,
    /// Quadtree levels, finest (one node per cell) first.
    levels: Vec<Level>,
    /// Texture repeats over the field.
    uv_scale: f32,
    /// Local → world rigid frame of a rotated field (`None`: the grid is in world space).
    frame: Option<RigidFrame>,
}

impl HeightField {
    /// A field of `nx × nz` world heights `heights` (row-major, x fastest) spanning the
    /// rectangle from `origin` (world x, z) with total extent `size` (m). `None` when the
    /// grid is smaller than 2 × 2, the counts do not match, or a value is not finite.
    pub fn new(
        nx: u32,
        nz: u32,
        heights: Vec<f32>,
        origin: Vec2,
        size: Vec2,
        uv_scale: f32,
    ) -> Option<Self> {
        if nx < 2 || nz < 2 || heights.len() != nx as usize * nz as usize {
            return None;
        }
        if !(size.x > 0.0 && size.y > 0.0 && size.is_finite() && origin.is_finite()) {
            return None;
        }
        if !heights.iter().all(|h| h.is_finite()) {
            return None;
        }
        let spacing = size / Vec2::new((nx - 1) as f32, (nz - 1) as f32);
        let mut hf =
            Self { nx, nz, origin, spacing, heights, levels: Vec::new(), uv_scale, frame: None };
        hf.build_levels();
        Some(hf)
    }

    fn build_levels(&mut self) {
        let (w, h) = (self.nx - 1, self.nz - 1);
        let mut mm = Vec::with_capacity((w * h) as usize);
        for j in 0..h {
            for i in 0..w {
                let v = [self.y(i, j), self.y(i + 1, j), self.y(i, j + 1), self.y(i + 1, j + 1)];
                let lo = v.iter().copied().fold(f32::INFINITY, f32::min);
                let hi = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                mm.push([lo, hi]);
            }
        }
        self.levels.push(Level { w, h, min_max: mm });
        while {
            let l = self.levels.last().expect("level 0 exists");
            l.w > 1 || l.h > 1
        } {
            let l = self.levels.last().expect("level exists");
            let (w, h) = (l.w.div_ceil(2), l.h.div_ceil(2));
            let mut mm = vec![[f32::INFINITY, f32::NEG_INFINITY]; (w * h) as usize];
            for j in 0..l.h {
                for i in 0..l.w {
                    let c = l.min_max[(j * l.w + i) as usize];
                    let p = &mut mm[((j / 2) * w + i / 2) as usize];
                    p[0] = p[0].min(c[0]);
                    p[1] = p[1].max(c[1]);
                }
            }
            self.levels.push(Level { w, h, min_max: mm });
        }
    }

    /// Height at sample (i, j), m.
    #[inline]
    fn y(&self, i: u32, j: u32) -> f32 {
        self.heights[(j * self.nx + i) as usize]
    }

    /// World position of sample (i, j). Every use goes through here, so shared cell edges
    /// are bit-identical.
    #[inline]
    fn vertex(&self, i: u32, j: u32) -> Vec3 {
        Vec3::new(
            self.origin.x + i as f32 * self.spacing.x,
            self.y(i, j),
            self.origin.y + j as f32 * self.spacing.y,
        )
    }

    /// Samples along x and z.
    pub fn resolution(&self) -> (u32, u32) {
        (self.nx, self.nz)
    }

    /// Bytes of the height samples and the quadtree.
    pub fn memory_bytes(&self) -> usize {
        self.heights.len() * 4 + self.levels.iter().map(|l| l.min_max.len() * 8).sum::<usize>()
    }

    /// The two triangles of cell (i, j): (v00, v10, v11) and (v00, v11, v01), both counter-
    /// clockwise seen from above (+Y).
    #[inline]
    pub fn cell_triangles(&self, i: u32, j: u32) -> [[Vec3; 3]; 2] {
        let (v00, v10, v01, v11) = (
            self.vertex(i, j),
            self.vertex(i + 1, j),
            self.vertex(i, j + 1),
            self.vertex(i + 1, j + 1),
        );
        [[v00, v11, v10], [v00, v01, v11]]
    }

    /// Place the field (built in its local space) with a rigid local → world frame. `None`
    /// when the frame is not finite.
    pub fn with_frame(mut self, frame: RigidFrame) -> Option<Self> {
        if !(frame.origin.is_finite() && frame.rot.is_finite()) {
            return None;
        }
        self.frame = Some(frame);
        Some(self)
    }

    /// World bounds (min, max): the local box, or for a rotated field the world box of the
    /// local box's corners, padded by the rotation's rounding.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let (lo, hi) = self.local_bounds();
        let Some(f) = self.frame else { return (lo, hi) };
        let (mut a, mut b) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for corner in super::frame::box_corners(lo, hi) {
            let (p, err) = f.to_world_point(corner);
            a = a.min(p - err);
            b = b.max(p + err);
        }
        (a, b)
    }

    /// Bounds (min, max) in the field's own space.
    fn local_bounds(&self) -> (Vec3, Vec3) {
        let top = self.levels.last().expect("levels").min_max[0];
        let a = self.vertex(0, 0);
        let b = self.vertex(self.nx - 1, self.nz - 1);
        let lo = Vec3::new(a.x.min(b.x), top[0], a.z.min(b.z));
        let hi = Vec3::new(a.x.max(b.x), top[1], a.z.max(b.z));
        let pad = (lo.abs().max(hi.abs())) * (8.0 * f32::EPSILON);
        (lo - pad, hi + pad)
    }

    /// Surface area, m² (sum over the triangles; computed on demand).
    pub fn area(&self) -> f32 {
        let mut a = 0.0f64;
        for j in 0..self.nz - 1 {
            for i in 0..self.nx - 1 {
                for [p0, p1, p2] in self.cell_triangles(i, j) {
                    a += 0.5 * (p1 - p0).cross(p2 - p0).length() as f64;
                }
            }
        }
        a as f32
    }

    /// Closest hit with `0 < t < t_max` along `o + t d` (world space). The hit's `local`
    /// packs (b₁, b₂, cell code as f32 bits) for [`HeightField::surface`]; codes are below
    /// 2³¹, so their bit patterns are finite floats and survive copies.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<ShapeHit> {
        match &self.frame {
            None => self.intersect_local(o, d, t_max),
            // A rotation keeps lengths, so `t` is the same in both spaces.
            Some(f) => self.intersect_local(f.to_local_point(o), f.to_local_vector(d), t_max),
        }
    }

    /// [`HeightField::intersect`] in the field's own space.
    fn intersect_local(&self, o: Vec3, d: Vec3, mut t_max: f32) -> Option<ShapeHit> {
        let sheared = ShearedRay::new(o, d);
        let inv = Vec3::ONE / d;
        let top = self.levels.len() - 1;
        // Stack of (level, i, j); children are pushed far-to-near so the nearest pops first.
        let mut stack = [(0u8, 0u32, 0u32); 4 * 32];
        let mut sp = 0usize;
        stack[sp] = (top as u8, 0, 0);
        sp += 1;
        let mut best: Option<ShapeHit> = None;
        while sp > 0 {
            sp -= 1;
            let (level, i, j) = stack[sp];
            let Some(t_near) = self.node_entry(level as usize, i, j, o, inv, t_max) else {
                continue;
            };
            if t_near >= t_max {
                continue;
            }
            if level == 0 {
                for (k, [v0, v1, v2]) in self.cell_triangles(i, j).into_iter().enumerate() {
                    if let Some(h) = sheared.intersect(v0, v1, v2, t_max) {
                        t_max = h.t;
                        let code = ((j * (self.nx - 1) + i) << 1) | k as u32;
                        let local = Vec3::new(h.b[1], h.b[2], f32::from_bits(code));
                        best = Some(ShapeHit { t: h.t, local });
                    }
                }
                continue;
            }
            let child = &self.levels[level as usize - 1];
            let mut kids = [(0.0f32, 0u32, 0u32); 4];
            let mut n = 0;
            for (ci, cj) in
                [(2 * i, 2 * j), (2 * i + 1, 2 * j), (2 * i, 2 * j + 1), (2 * i + 1, 2 * j + 1)]
            {
                if ci >= child.w || cj >= child.h {
                    continue;
                }
                if let Some(t) = self.node_entry(level as usize - 1, ci, cj, o, inv, t_max) {
                    kids[n] = (t, ci, cj);
                    n += 1;
                }
            }
            kids[..n].sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
            for &(_, ci, cj) in &kids[..n] {
                stack[sp] = (level - 1, ci, cj);
                sp += 1;
            }
        }
        best
    }

    /// Entry parameter of the ray into node (i, j) of `level`, or `None` when it misses
    /// the node's box within `(0, t_max)`. The slab test is made conservative by scaling the
    /// exit by 1 + 2γ₃ (PBR 4e §6.8.2 "Robust ray–bounds intersection") and padding the
    /// box by a few ulps.
    #[inline]
    fn node_entry(
        &self,
        level: usize,
        i: u32,
        j: u32,
        o: Vec3,
        inv: Vec3,
        t_max: f32,
    ) -> Option<f32> {
        let l = &self.levels[level];
        let mm = l.min_max[(j * l.w + i) as usize];
        let span = 1u32 << level;
        let (i0, j0) = (i * span, j * span);
        let (i1, j1) = ((i0 + span).min(self.nx - 1), (j0 + span).min(self.nz - 1));
        let a = Vec3::new(
            self.origin.x + i0 as f32 * self.spacing.x,
            mm[0],
            self.origin.y + j0 as f32 * self.spacing.y,
        );
        let b = Vec3::new(
            self.origin.x + i1 as f32 * self.spacing.x,
            mm[1],
            self.origin.y + j1 as f32 * self.spacing.y,
        );
        let pad = a.abs().max(b.abs()) * (4.0 * f32::EPSILON);
        let (a, b) = (a - pad, b + pad);
        let (mut t0, mut t1) = (0.0f32, t_max);
        for k in 0..3 {
            let (mut tn, mut tf) = ((a[k] - o[k]) * inv[k], (b[k] - o[k]) * inv[k]);
            if tn > tf {
                std::mem::swap(&mut tn, &mut tf);
            }
            // NaN (0 · ∞ for a ray in the slab's plane) must not shrink the interval.
            tf *= 1.0 + 2.0 * super::ray::gamma(3);
            if tn > t0 {
                t0 = tn;
            }
            if tf < t1 {
                t1 = tf;
            }
            if t0 > t1 {
                return None;
            }
        }
        Some(t0)
    }

    /// Cell and triangle (k = 0, 1) of a hit code from [`HeightField::intersect`].
    #[inline]
    fn decode(&self, code: u32) -> (u32, u32, usize) {
        let cell = code >> 1;
        (cell % (self.nx - 1), cell / (self.nx - 1), (code & 1) as usize)
    }

    /// Smooth vertex normal at sample (i, j) from central differences.
    #[inline]
    fn vertex_normal(&self, i: u32, j: u32) -> Vec3 {
        let (il, ir) = (i.saturating_sub(1), (i + 1).min(self.nx - 1));
        let (jl, jr) = (j.saturating_sub(1), (j + 1).min(self.nz - 1));
        let dhdx = (self.y(ir, j) - self.y(il, j)) / ((ir - il) as f32 * self.spacing.x);
        let dhdz = (self.y(i, jr) - self.y(i, jl)) / ((jr - jl) as f32 * self.spacing.y);
        Vec3::new(-dhdx, 1.0, -dhdz).normalize()
    }

    /// World surface at a hit (`local` as packed by [`HeightField::intersect`]): the hit
    /// triangle's normal as geometric normal, bilinearly interpolated vertex normals for
    /// shading, UVs over the whole field. A rotated field's point adds the frame's rounding
    /// bound (PBR 4e §6.8.3) to the barycentric one.
    pub fn surface(&self, local: Vec3) -> ShapeSurface {
        let s = self.surface_local(local);
        let Some(f) = &self.frame else { return s };
        let (p, err) = f.to_world_point(s.p);
        ShapeSurface {
            p,
            p_error: f.rot_abs() * s.p_error + err,
            n: f.to_world_vector(s.n).normalize_or(s.n),
            ns: f.to_world_vector(s.ns).normalize_or(s.ns),
            uv: s.uv,
            dpdu: f.to_world_vector(s.dpdu),
        }
    }

    /// [`HeightField::surface`] in the field's own space.
    fn surface_local(&self, local: Vec3) -> ShapeSurface {
        let (i, j, k) = self.decode(local.z.to_bits());
        let [v0, v1, v2] = self.cell_triangles(i, j)[k];
        let b = [1.0 - local.x - local.y, local.x, local.y];
        let p = v0 * b[0] + v1 * b[1] + v2 * b[2];
        let p_error = barycentric_point_error(b, v0, v1, v2);
        let n = (v1 - v0).cross(v2 - v0).normalize_or(Vec3::Y);
        let fx = ((p.x - self.origin.x) / self.spacing.x - i as f32).clamp(0.0, 1.0);
        let fz = ((p.z - self.origin.y) / self.spacing.y - j as f32).clamp(0.0, 1.0);
        let ns = (self.vertex_normal(i, j) * ((1.0 - fx) * (1.0 - fz))
            + self.vertex_normal(i + 1, j) * (fx * (1.0 - fz))
            + self.vertex_normal(i, j + 1) * ((1.0 - fx) * fz)
            + self.vertex_normal(i + 1, j + 1) * (fx * fz))
            .normalize_or(n);
        let size = self.spacing * Vec2::new((self.nx - 1) as f32, (self.nz - 1) as f32);
        let uv = Vec2::new((p.x - self.origin.x) / size.x, (p.z - self.origin.y) / size.y)
            * self.uv_scale;
        // ∂p/∂u along +x over the field, tilted with the local slope.
        let dpdu = Vec3::new(size.x / self.uv_scale, 0.0, 0.0);
        let dpdu = dpdu - n * n.dot(dpdu);
        ShapeSurface { p, p_error, n, ns, uv, dpdu }
    }
}
