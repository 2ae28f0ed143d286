//! The reference the search is tested against: the full visibility graph over every offset
//! vertex, convex or not, every pair checked against every wall and every cap, Dijkstra. No
//! index, no window, no tangency pruning: quadratic in vertices times walls, for small maps.

use mavguide_core::Vec2;
use mavguide_world::World;

use crate::corners::concave_offsets;
use crate::obstruction::Obstruction;

/// The brute-force reference over one map and clearance: the vertex-to-vertex visibility
/// matrix is computed once, so many queries on one small map stay affordable.
#[derive(Clone, Debug)]
pub struct BruteForce<'w> {
    world: &'w World,
    obs: Obstruction,
    vertices: Vec<Vec2>,
    /// `visible[i * n + j]`: the edge between vertices `i` and `j` keeps out of the inflated map.
    visible: Vec<bool>,
}

impl<'w> BruteForce<'w> {
    /// Every offset vertex of `world` for `clearance_m` (the caps' outer vertices at every
    /// convex corner, and the offset-line meeting point at every other corner), the ones in
    /// the inflated map dropped by a scan, and all pairs tested by a scan.
    pub fn new(world: &'w World, clearance_m: f64) -> Self {
        let clearance_m = if clearance_m.is_finite() && clearance_m > 0.0 {
            clearance_m
        } else {
            0.0
        };
        let obs = Obstruction::new(world, clearance_m);
        let r = obs.vertex_radius_m;
        let mut vertices: Vec<Vec2> = obs.caps().iter().flat_map(|c| c.vertices(r)).collect();
        vertices.extend(concave_offsets(world.obstacles(), r));
        vertices.retain(|&p| !obs.segment_blocked_scan(p, p));
        let n = vertices.len();
        let mut visible = vec![false; n * n];
        for i in 0..n {
            for j in i + 1..n {
                let v = !obs.segment_blocked_scan(vertices[i], vertices[j]);
                visible[i * n + j] = v;
                visible[j * n + i] = v;
            }
        }
        Self {
            world,
            obs,
            vertices,
            visible,
        }
    }

    /// The length of the shortest path from `from` to `to`, `None` when there is none, by
    /// Dijkstra over the whole graph.
    pub fn shortest(&self, from: Vec2, to: Vec2) -> Option<f64> {
        let free = |p: Vec2| {
            p.is_finite()
                && self.world.contains(p).is_none()
                && !self.obs.segment_blocked_scan(p, p)
        };
        if !free(from) || !free(to) {
            return None;
        }
        if !self.obs.segment_blocked_scan(from, to) {
            return Some(from.distance(to));
        }
        let n = self.vertices.len();
        // Nodes 0..n are the vertices, n is `to`; distances from `from`.
        let mut dist: Vec<f64> = self
            .vertices
            .iter()
            .map(|&v| {
                if self.obs.segment_blocked_scan(from, v) {
                    f64::INFINITY
                } else {
                    from.distance(v)
                }
            })
            .collect();
        let to_edge: Vec<bool> = self
            .vertices
            .iter()
            .map(|&v| !self.obs.segment_blocked_scan(v, to))
            .collect();
        dist.push(f64::INFINITY);
        let mut done = vec![false; n + 1];
        loop {
            let next = (0..=n)
                .filter(|&i| !done[i] && dist[i].is_finite())
                .min_by(|&a, &b| dist[a].total_cmp(&dist[b]));
            let u = next?;
            if u == n {
                return Some(dist[n]);
            }
            done[u] = true;
            for w in 0..n {
                if !done[w] && self.visible[u * n + w] {
                    let d = dist[u] + self.vertices[u].distance(self.vertices[w]);
                    if d < dist[w] {
                        dist[w] = d;
                    }
                }
            }
            if to_edge[u] {
                let d = dist[u] + self.vertices[u].distance(to);
                if d < dist[n] {
                    dist[n] = d;
                }
            }
        }
    }
}

/// [`BruteForce::shortest`] on a fresh reference: the length of the shortest path keeping the
/// clearance, or `None`. Quadratic in the number of vertices times walls: for small maps.
pub fn brute_force_shortest(world: &World, clearance_m: f64, from: Vec2, to: Vec2) -> Option<f64> {
    BruteForce::new(world, clearance_m).shortest(from, to)
}
