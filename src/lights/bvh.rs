//! A bounding-volume hierarchy over lights for many-light sampling (Conty Estevez & Kulla
//! 2018; PBR 4e §12.6.3 `BVHLightSampler`): each node bounds its lights' positions,
//! normals and intensity ([`LightBounds`]); sampling descends from the root, choosing a
//! child in proportion to an importance evaluated for the shading point.
//!
//! Small subtrees are *clusters* (at most [`CLUSTER`] lights): their importance is the
//! exact sum of their members' importances, not the node's bound, and a light is chosen
//! among the members in proportion to its own importance. A node's bound is loose where it
//! mixes lights of different strengths and orientations (a strong spot aimed elsewhere
//! and a weak window lend a cluster the spot's intensity and the window's directions);
//! exact sums near the leaves keep such a node from drawing samples its lights cannot
//! use. In a scene of at most [`CLUSTER`] lights the root is a cluster: every light is
//! weighed by its own importance. (Cycles' light tree likewise keeps several emitters per
//! leaf and picks among them by their own importance.)
//!
//! The tree is generic in the importance: the same nodes serve shading points
//! ([`LightBounds::importance`]) and ray segments for equiangular sampling
//! ([`LightBounds::segment_importance`]).
//!
//! [`LightBvh::pmf`] returns exactly the probability [`LightBvh::sample`] used: it walks
//! from the light's leaf to the root with parent links, records the branch probabilities,
//! and multiplies them root first, the same floating-point operations in the same order.

use super::bounds::LightBounds;

/// No node / no light.
const NONE: u32 = u32::MAX;

/// Deepest tree the build makes (the pmf walk keeps one branch probability per level on
/// the stack). The build switches to balanced splits when a subtree could exceed it.
pub const MAX_DEPTH: usize = 64;

/// Most lights in a cluster (a subtree weighed by its members' exact importances).
pub const CLUSTER: usize = 16;

/// Buckets per axis for the split search (PBR 4e uses 12).
const BUCKETS: usize = 12;

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: LightBounds,
    /// Index of the first child (the second follows it), or `NONE` for a leaf.
    child: u32,
    /// Parent node (`NONE` for the root).
    parent: u32,
    /// The node's items: `sorted[first .. first + count]`.
    first: u32,
    count: u32,
}

/// A light BVH over `n` items (one item per leaf).
#[derive(Clone, Debug, Default)]
pub struct LightBvh {
    nodes: Vec<Node>,
    /// Items in tree order: every node's items are contiguous.
    sorted: Vec<u32>,
    /// Their bounds, in the same order (cluster sums read them in sequence).
    sorted_bounds: Vec<LightBounds>,
    /// Per item: its leaf node.
    leaf: Vec<u32>,
}

impl LightBvh {
    /// Build over `items`: each item's bounds (items with `phi = 0` are left out: they are
    /// never sampled and their pmf is 0).
    pub fn build(items: &[LightBounds]) -> Self {
        let mut order: Vec<u32> =
            (0..items.len() as u32).filter(|&i| items[i as usize].phi > 0.0).collect();
        let mut tree = Self {
            nodes: Vec::with_capacity(2 * order.len()),
            sorted: Vec::new(),
            sorted_bounds: Vec::new(),
            leaf: vec![NONE; items.len()],
        };
        if !order.is_empty() {
            let n = order.len() as u32;
            tree.nodes.push(Node {
                bounds: items[order[0] as usize],
                child: NONE,
                parent: NONE,
                first: 0,
                count: n,
            });
            let root = order
                .iter()
                .skip(1)
                .fold(items[order[0] as usize], |acc, &i| acc.union(&items[i as usize]));
            tree.build_node(0, root, items, &mut order, 0, 0);
            tree.sorted_bounds = order.iter().map(|&i| items[i as usize]).collect();
            tree.sorted = order;
        }
        tree
    }

    /// True when no item can be sampled.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Depth of the deepest leaf (the root is depth 0).
    pub fn depth(&self) -> usize {
        let mut max = 0;
        for &l in &self.leaf {
            if l == NONE {
                continue;
            }
            let (mut d, mut n) = (0, l);
            while self.nodes[n as usize].parent != NONE {
                n = self.nodes[n as usize].parent;
                d += 1;
            }
            max = max.max(d);
        }
        max
    }

    /// Build `node` over `order` (whose union is `bounds`, from the parent's split).
    fn build_node(
        &mut self,
        node: usize,
        bounds: LightBounds,
        items: &[LightBounds],
        order: &mut [u32],
        first: u32,
        depth: usize,
    ) {
        self.nodes[node].bounds = bounds;
        self.nodes[node].first = first;
        self.nodes[node].count = order.len() as u32;
        if order.len() == 1 {
            self.leaf[order[0] as usize] = node as u32;
            return;
        }
        let (mid, left_bounds, right_bounds) = split(items, order, &bounds, depth);
        let child = self.nodes.len();
        let parent = node as u32;
        let blank = Node { bounds, child: NONE, parent, first, count: 0 };
        self.nodes.push(blank);
        self.nodes.push(blank);
        self.nodes[node].child = child as u32;
        let (left, right) = order.split_at_mut(mid);
        self.build_node(child, left_bounds, items, left, first, depth + 1);
        self.build_node(child + 1, right_bounds, items, right, first + mid as u32, depth + 1);
    }

    /// A node's importance, halved (importances reach f32::MAX at a light's own position,
    /// so pairs are halved before they are added): the exact sum over its members for a
    /// cluster, whose halved member importances are left in `buf`, else its bound.
    #[inline]
    fn node_importance(
        &self,
        node: usize,
        importance: &impl Fn(&LightBounds) -> f32,
        buf: &mut [f32; CLUSTER],
    ) -> f32 {
        let n = &self.nodes[node];
        if n.count as usize <= CLUSTER {
            let first = n.first as usize;
            let mut sum = 0.0f32;
            for (k, b) in self.sorted_bounds[first..first + n.count as usize].iter().enumerate() {
                let v = 0.5 * importance(b).max(0.0);
                buf[k] = v;
                sum += v;
            }
            sum
        } else {
            0.5 * importance(&n.bounds).max(0.0)
        }
    }

    /// The importance of the whole tree at a point (the members' exact sum when the root
    /// is a cluster, else the root's bound), halved.
    #[inline(always)]
    pub fn root_importance(&self, importance: impl Fn(&LightBounds) -> f32) -> RootImportance {
        let mut root = RootImportance { sum: 0.0, members: [0.0; CLUSTER] };
        if let Some(n) = self.nodes.first() {
            if n.count as usize <= CLUSTER {
                root.sum = self.node_importance(0, &importance, &mut root.members);
            } else {
                root.sum = 0.5 * importance(&n.bounds).max(0.0);
            }
        }
        root
    }

    /// Probability of the first of two children with (halved) importances `i0`, `i1`.
    ///
    /// A node's bound is looser than its children's, so both children can have importance
    /// 0 below a node that had some. Nothing in that subtree can contribute; the choice
    /// then falls back to the children's intensities, so that sampling always reaches a
    /// light and the pmfs of all lights sum to exactly the tree's share (such samples carry
    /// no light, as they would have had the walk stopped).
    #[inline]
    fn branch_probability(&self, c: usize, i0: f32, i1: f32) -> f32 {
        let sum = i0 + i1;
        if sum > 0.0 {
            return i0 / sum;
        }
        let (p0, p1) = (0.5 * self.nodes[c].bounds.phi, 0.5 * self.nodes[c + 1].bounds.phi);
        if p0 + p1 > 0.0 { p0 / (p0 + p1) } else { 0.5 }
    }

    /// Share of member `k` of cluster `node`, from the members' halved importances `buf`
    /// and their sum: importance over the sum, or, when all are 0, intensity over theirs.
    #[inline]
    fn member_share(&self, node: usize, k: usize, buf: &[f32; CLUSTER], sum: f32) -> f32 {
        if sum > 0.0 {
            return buf[k] / sum;
        }
        let n = &self.nodes[node];
        let members = &self.sorted_bounds[n.first as usize..(n.first + n.count) as usize];
        let phi: f32 = members.iter().map(|b| 0.5 * b.phi).sum();
        if phi > 0.0 { 0.5 * members[k].phi / phi } else { 0.0 }
    }

    /// Choose an item with probability proportional to `importance` along the tree:
    /// (item, probability). `None` when the root's importance is 0 (no item can
    /// contribute).
    #[inline]
    pub fn sample(&self, u: f32, importance: impl Fn(&LightBounds) -> f32) -> Option<(u32, f32)> {
        let root = self.root_importance(&importance);
        self.sample_from(&root, u, importance)
    }

    /// [`LightBvh::sample`] with the root's importance already evaluated by
    /// [`LightBvh::root_importance`] with the same `importance` (bit-identical results).
    #[inline]
    pub fn sample_from(
        &self,
        root: &RootImportance,
        mut u: f32,
        importance: impl Fn(&LightBounds) -> f32,
    ) -> Option<(u32, f32)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut bufs = [root.members, [0.0f32; CLUSTER]];
        let root_sum = root.sum;
        if !(root_sum > 0.0) {
            return None;
        }
        let (mut node, mut which, mut sum) = (0usize, 0usize, root_sum);
        let mut pmf = 1.0f32;
        while self.nodes[node].count as usize > CLUSTER {
            let c = self.nodes[node].child as usize;
            let [b0, b1] = &mut bufs;
            let i0 = self.node_importance(c, &importance, b0);
            let i1 = self.node_importance(c + 1, &importance, b1);
            let p0 = self.branch_probability(c, i0, i1);
            if u < p0 {
                (node, which, sum) = (c, 0, i0);
                pmf *= p0;
                u = (u / p0).min(ONE_MINUS_EPSILON);
            } else {
                (node, which, sum) = (c + 1, 1, i1);
                pmf *= 1.0 - p0;
                u = ((u - p0) / (1.0 - p0)).clamp(0.0, ONE_MINUS_EPSILON);
            }
        }
        // A cluster: pick a member in proportion to its share (the shares `pmf` uses).
        let buf = &bufs[which];
        let first = self.nodes[node].first as usize;
        let mut chosen = None;
        for k in 0..self.nodes[node].count as usize {
            let share = self.member_share(node, k, buf, sum);
            if !(share > 0.0) {
                continue;
            }
            chosen = Some((k, share));
            if u < share {
                break;
            }
            u -= share;
        }
        let (k, share) = chosen?;
        Some((self.sorted[first + k], pmf * share))
    }

    /// Probability that [`LightBvh::sample`] with the same `importance` returns `item`.
    #[inline]
    pub fn pmf(&self, item: u32, importance: impl Fn(&LightBounds) -> f32) -> f32 {
        self.pmf_from(None, item, importance)
    }

    /// [`LightBvh::pmf`], reusing the root's importance where the caller has it (from
    /// [`LightBvh::root_importance`] with the same `importance`; bit-identical results).
    #[inline]
    pub fn pmf_from(
        &self,
        root: Option<&RootImportance>,
        item: u32,
        importance: impl Fn(&LightBounds) -> f32,
    ) -> f32 {
        let Some(&leaf) = self.leaf.get(item as usize) else { return 0.0 };
        if leaf == NONE {
            return 0.0;
        }
        let mut buf = [0.0f32; CLUSTER];
        let mut scratch = [0.0f32; CLUSTER];
        // The cluster holding the item: its highest ancestor of at most CLUSTER lights.
        let mut cluster = leaf as usize;
        loop {
            let parent = self.nodes[cluster].parent;
            if parent == NONE || self.nodes[parent as usize].count as usize > CLUSTER {
                break;
            }
            cluster = parent as usize;
        }
        let first = self.nodes[cluster].first as usize;
        let k = self.sorted[first..]
            .iter()
            .position(|&i| i == item)
            .expect("an item lies in its cluster's range");
        let cluster_sum = match root {
            Some(r) if cluster == 0 => {
                buf = r.members;
                r.sum
            }
            _ => self.node_importance(cluster, &importance, &mut buf),
        };
        let root_sum = match root {
            Some(r) => r.sum,
            None if cluster != 0 => self.node_importance(0, &importance, &mut scratch),
            None => cluster_sum,
        };
        if cluster != 0 && !(root_sum > 0.0) {
            return 0.0;
        }
        if cluster == 0 && !(cluster_sum > 0.0) {
            return 0.0;
        }
        // Branch probabilities cluster → root, then multiplied root → cluster as `sample`
        // does.
        let mut probs = [0.0f32; MAX_DEPTH];
        let mut depth = 0;
        let mut node = cluster;
        loop {
            let parent = self.nodes[node].parent;
            if parent == NONE {
                break;
            }
            let c = self.nodes[parent as usize].child as usize;
            let (i0, i1) = if node == c {
                (
                    cluster_or(node, cluster, cluster_sum, || {
                        self.node_importance(c, &importance, &mut scratch)
                    }),
                    self.node_importance(c + 1, &importance, &mut scratch),
                )
            } else {
                (
                    self.node_importance(c, &importance, &mut scratch),
                    cluster_or(node, cluster, cluster_sum, || {
                        self.node_importance(c + 1, &importance, &mut scratch)
                    }),
                )
            };
            let p0 = self.branch_probability(c, i0, i1);
            probs[depth] = if node == c { p0 } else { 1.0 - p0 };
            depth += 1;
            node = parent as usize;
        }
        let mut pmf = 1.0f32;
        for &p in probs[..depth].iter().rev() {
            pmf *= p;
        }
        pmf * self.member_share(cluster, k, &buf, cluster_sum)
    }
}

/// The tree's importance at a point, halved, as [`LightBvh::root_importance`] gives it:
/// evaluated once per shading point and shared by the infinite-light share, sampling and
/// the pmf.
#[derive(Clone, Copy, Debug)]
pub struct RootImportance {
    /// The root's halved importance (the members' exact sum when it is a cluster).
    pub sum: f32,
    /// The root cluster's halved member importances (unused when the root is no cluster).
    pub members: [f32; CLUSTER],
}

/// The cluster's own sum where `node` is the cluster (already computed), else `f()`.
#[inline]
fn cluster_or(node: usize, cluster: usize, sum: f32, f: impl FnOnce() -> f32) -> f32 {
    if node == cluster { sum } else { f() }
}

/// Largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// Split `order` in two: the size of the first part and both parts' bounds. The
/// bucketed split of least surface-area-orientation cost (Conty Estevez & Kulla 2018,
/// §4.4), or half by count along the widest axis when no split separates anything or the
/// subtree could grow deeper than [`MAX_DEPTH`].
fn split(
    items: &[LightBounds],
    order: &mut [u32],
    bounds: &LightBounds,
    depth: usize,
) -> (usize, LightBounds, LightBounds) {
    let n = order.len();
    let centroid = |i: u32| items[i as usize].centre();
    let (mut clo, mut chi) =
        (glam::Vec3::splat(f32::INFINITY), glam::Vec3::splat(f32::NEG_INFINITY));
    for &i in order.iter() {
        clo = clo.min(centroid(i));
        chi = chi.max(centroid(i));
    }
    let extent = chi - clo;
    let widest = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let fold = |part: &[u32]| {
        part.iter().skip(1).fold(items[part[0] as usize], |acc, &i| acc.union(&items[i as usize]))
    };
    let levels_left = MAX_DEPTH - 1 - depth.min(MAX_DEPTH - 1);
    let balanced_needed = (usize::BITS - (n - 1).leading_zeros()) as usize >= levels_left;
    let median = |order: &mut [u32], axis: usize| {
        let mid = n / 2;
        order.select_nth_unstable_by(mid, |&a, &b| centroid(a)[axis].total_cmp(&centroid(b)[axis]));
        let (l, r) = order.split_at(mid);
        (mid, fold(l), fold(r))
    };
    if balanced_needed || !(extent.max_element() > 0.0) {
        return median(order, widest);
    }
    // Surface-area-orientation cost of a cluster (§4.4: M_A · M_Ω · φ, with the
    // regularising aspect factor K_r on the split axis).
    let diag = bounds.hi - bounds.lo;
    let box_area = |d: glam::Vec3| 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
    // Point and spot lights have boxes of area 0, which would make every cluster of one
    // punctual light free and let the split ignore their intensity and cones; 1 % of the
    // parent's area (or of its diagonal's square when flat) keeps them in the cost.
    let floor = 0.01 * box_area(diag).max(diag.length_squared()).max(1e-12);
    let cost = |b: &LightBounds, axis: usize| {
        let kr = if diag[axis] > 0.0 { diag.max_element() / diag[axis] } else { 1.0 };
        b.phi * b.orientation_measure() * (box_area(b.hi - b.lo) + floor) * kr
    };
    let bucket_of = |i: u32, axis: usize| {
        let t = (centroid(i)[axis] - clo[axis]) / extent[axis];
        ((t * BUCKETS as f32) as usize).min(BUCKETS - 1)
    };
    let mut best: Option<(f32, usize, usize, LightBounds, LightBounds)> = None;
    for axis in 0..3 {
        if !(extent[axis] > 0.0) {
            continue;
        }
        let mut buckets: [Option<LightBounds>; BUCKETS] = [None; BUCKETS];
        for &i in order.iter() {
            let b = &mut buckets[bucket_of(i, axis)];
            *b = Some(match b {
                Some(acc) => acc.union(&items[i as usize]),
                None => items[i as usize],
            });
        }
        // Prefix and suffix unions give every split's two sides.
        let mut below: [Option<LightBounds>; BUCKETS] = [None; BUCKETS];
        let mut acc: Option<LightBounds> = None;
        for k in 0..BUCKETS {
            acc = union_opt(acc, buckets[k]);
            below[k] = acc;
        }
        let mut above: Option<LightBounds> = None;
        for k in (1..BUCKETS).rev() {
            above = union_opt(above, buckets[k]);
            if let (Some(lo), Some(hi)) = (below[k - 1], above) {
                let c = cost(&lo, axis) + cost(&hi, axis);
                if best.as_ref().is_none_or(|b| c < b.0) {
                    best = Some((c, axis, k, lo, hi));
                }
            }
        }
    }
    let Some((c, axis, k, lo, hi)) = best else { return median(order, widest) };
    if !c.is_finite() {
        return median(order, widest);
    }
    // Partition in place: items of buckets < k first.
    let mut mid = 0;
    for j in 0..n {
        if bucket_of(order[j], axis) < k {
            order.swap(j, mid);
            mid += 1;
        }
    }
    if mid == 0 || mid == n { median(order, widest) } else { (mid, lo, hi) }
}

fn union_opt(a: Option<LightBounds>, b: Option<LightBounds>) -> Option<LightBounds> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.union(&b)),
        (a, None) => a,
        (None, b) => b,
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    fn random_points(n: usize, seed: u64) -> Vec<LightBounds> {
        let mut rng = crate::sampling::Pcg32::new(seed, 1);
        (0..n)
            .map(|_| {
                let p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 10.0;
                LightBounds::point(p, 0.1 + rng.next_f32() * 10.0)
            })
            .collect()
    }

    #[test]
    fn pmfs_sum_to_one_and_match_sampling() {
        let items = random_points(37, 2);
        let tree = LightBvh::build(&items);
        let mut rng = crate::sampling::Pcg32::new(9, 4);
        for _ in 0..200 {
            let p = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 12.0 - 1.0;
            let imp = |b: &LightBounds| b.importance(p, Vec3::ZERO, false);
            let sum: f32 = (0..items.len() as u32).map(|i| tree.pmf(i, imp)).sum();
            // f32 branch products over ≤ 6 levels, summed over 37 lights: 1e-4 absolute.
            assert!((sum - 1.0).abs() < 1e-4, "pmfs sum to {sum}");
            for k in 0..20 {
                let u = (k as f32 + rng.next_f32()) / 20.0;
                let (i, pmf) = tree.sample(u, imp).expect("a light");
                assert_eq!(pmf.to_bits(), tree.pmf(i, imp).to_bits(), "pmf must be exact");
            }
        }
    }

    #[test]
    fn degenerate_inputs_build_shallow_trees() {
        // Many lights at one point: balanced splits keep the depth at ⌈log2 n⌉.
        let items = vec![LightBounds::point(Vec3::ONE, 1.0); 1000];
        let tree = LightBvh::build(&items);
        assert_eq!(tree.depth(), 10);
        // A line of lights with geometric intensities (a worst case for cost splits).
        let items: Vec<_> =
            (0..4000).map(|i| LightBounds::point(Vec3::X * i as f32, 1.001f32.powi(i))).collect();
        let tree = LightBvh::build(&items);
        assert!(tree.depth() < MAX_DEPTH);
        // Zero-intensity items are left out.
        let mut items = random_points(5, 3);
        items[2].phi = 0.0;
        let tree = LightBvh::build(&items);
        assert_eq!(tree.pmf(2, |b| b.importance(Vec3::ZERO, Vec3::ZERO, false)), 0.0);
        assert_eq!(LightBvh::build(&[]).sample(0.5, |_| 1.0), None);
    }
}
