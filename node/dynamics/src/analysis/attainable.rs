//! Attainable control set (paper section 8, Figures 21-23): the body accelerations
//! [u̇, v̇, ẇ, ṗ, q̇, ṙ] the chosen effectors can produce at a trim point.
//!
//! Two sets:
//! - **Vertices (nonlinear)**: every combination of effector minima and maxima (2ⁿ), each
//!   evaluated with [`rigid_derivative`] at the trim state (quasi-static element states, the
//!   other effectors at their trim values). The loop allocates nothing: 4096 evaluations for
//!   the 12-rotor Lift+Cruise are a few milliseconds.
//! - **Zonotope (linearised)**: with B = ∂a/∂u at the trim (central differences), the image
//!   of the box [min, max] under a₀ + B·(u − u₀) is exactly the zonotope with centre
//!   c = a₀ + B·(mid − u₀) and generators gᵢ = Bᵢ·(maxᵢ − minᵢ)/2. Its support function is
//!   h(d) = d·c + Σ|d·gᵢ|, its projection on two axes a zonogon whose vertices come from the
//!   generators sorted by angle.
//!
//! The nonlinear set is drawn as the convex hull of the vertices ([`AttainableSet::hull`]);
//! the zonogon stays for comparison: it lets rotor thrust go negative (a vertical
//! acceleration above g) and overstates the yaw authority, by the ratio
//! [`AxisReport::linear_over_nonlinear`].
//!
//! Per-axis authority is the largest |aₖ − a₀ₖ| over the vertices; [`normalised`] divides it
//! by a baseline configuration's (Figure 23), leaving out axes where the baseline has none.

use super::lifting::lifting_rotors;
use crate::dynamics::{rigid_derivative, Environment};
use crate::model::Aircraft;
use crate::state::{OMEGA, RIGID_STATES, VEL};
use crate::trim::TrimResult;

/// Axis names, in the order of every `[f64; 6]` here.
pub const AXES: [&str; 6] = ["du", "dv", "dw", "dp", "dq", "dr"];
/// Largest effector count of the vertex enumeration (2²⁰ evaluations).
pub const MAX_EFFECTORS: usize = 20;

/// Why an attainable moment set cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AttainableError {
    /// No effectors to span the set.
    #[error("attainable set: no effectors")]
    NoEffectors,
    /// More effectors than the 2ⁿ vertex enumeration allows.
    #[error("attainable set: {n} effectors, at most {MAX_EFFECTORS} (2^n vertices)")]
    TooMany {
        /// Effectors asked.
        n: usize,
    },
    /// An effector index past the end of the effector table.
    #[error("attainable set: effector index {index} out of range ({count} effectors)")]
    BadEffector {
        /// The index asked.
        index: usize,
        /// Effectors of the aircraft.
        count: usize,
    },
    /// The trim state is shorter than the rigid-body states.
    #[error("attainable set: the trim state has {got} entries, at least {RIGID_STATES} needed")]
    BadState {
        /// Entries of the state.
        got: usize,
    },
    /// The vertices are not the sum of per-effector segments (3-D facets need it).
    #[error("attainable set: the vertices are not a sum of per-effector segments (off by {error:.3e}); no facets")]
    NotSeparable {
        /// Largest deviation.
        error: f64,
    },
    /// An axis name that is not one of the six accelerations.
    #[error("attainable set: unknown axis `{0}` (axes: du, dv, dw, dp, dq, dr; or u, v, w, roll, pitch, yaw)")]
    UnknownAxis(String),
    /// A list of axes of the wrong length.
    #[error("axes `{spec}`: expected {expected} comma-separated axes")]
    AxisCount {
        /// The list as given.
        spec: String,
        /// How many were expected.
        expected: usize,
    },
    /// The accelerations at a vertex are NaN or infinite.
    #[error("attainable set: non-finite accelerations")]
    NonFinite,
}

/// Axis index from a name: `du`/`u`/`x`, `dv`/`v`/`lateral`/`y`, `dw`/`w`/`vertical`/`z`,
/// `dp`/`p`/`roll`, `dq`/`q`/`pitch`, `dr`/`r`/`yaw`.
pub fn axis_index(name: &str) -> Result<usize, AttainableError> {
    match name.trim().to_ascii_lowercase().as_str() {
        "du" | "u" | "x" | "longitudinal" => Ok(0),
        "dv" | "v" | "y" | "lateral" => Ok(1),
        "dw" | "w" | "z" | "vertical" => Ok(2),
        "dp" | "p" | "roll" => Ok(3),
        "dq" | "q" | "pitch" => Ok(4),
        "dr" | "r" | "yaw" => Ok(5),
        _ => Err(AttainableError::UnknownAxis(name.to_string())),
    }
}

/// The attainable set of body accelerations at a trim: vertices and its zonotope approximation.
#[derive(Clone, Debug, PartialEq)]
pub struct AttainableSet {
    /// Effector indices, in bit order of the vertex index (bit i set: effector i at max).
    pub effectors: Vec<usize>,
    /// Effector names, in the order of `effectors`.
    pub names: Vec<String>,
    /// Accelerations at the trim.
    pub a0: [f64; 6],
    /// 2ⁿ nonlinear vertex accelerations.
    pub vertices: Vec<[f64; 6]>,
    /// Linearised effectiveness: one column ∂a/∂uᵢ (SI per SI) per effector.
    pub b: Vec<[f64; 6]>,
    /// Effector values at the trim (SI).
    pub u0: Vec<f64>,
    /// Lower effector limits (SI).
    pub min: Vec<f64>,
    /// Upper effector limits (SI).
    pub max: Vec<f64>,
    /// Zonotope centre and generators.
    pub centre: [f64; 6],
    /// Zonotope generators, one per effector: half the linearised span of its range.
    pub generators: Vec<[f64; 6]>,
    /// Largest |aₖ − a₀ₖ| over the vertices, per axis.
    pub authority: [f64; 6],
    /// Vertex extremes per axis.
    pub vertex_min: [f64; 6],
    /// Largest vertex acceleration per axis.
    pub vertex_max: [f64; 6],
}

fn accel(dx: &[f64]) -> [f64; 6] {
    [dx[VEL], dx[VEL + 1], dx[VEL + 2], dx[OMEGA], dx[OMEGA + 1], dx[OMEGA + 2]]
}

fn dot(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Speed effectors of the lifting rotors (what the paper varies).
pub fn default_effectors(ac: &Aircraft) -> Vec<usize> {
    lifting_rotors(ac).into_iter().map(|(_, s)| s).collect()
}

/// The attainable set of `effectors` at the trim `t` of `ac`.
pub fn attainable(ac: &Aircraft, t: &TrimResult, env: &Environment, effectors: &[usize]) -> Result<AttainableSet, AttainableError> {
    let n = effectors.len();
    if n == 0 {
        return Err(AttainableError::NoEffectors);
    }
    if n > MAX_EFFECTORS {
        return Err(AttainableError::TooMany { n });
    }
    let count = ac.effectors.len();
    if let Some(&index) = effectors.iter().find(|&&i| i >= count) {
        return Err(AttainableError::BadEffector { index, count });
    }
    if t.state.len() < RIGID_STATES || t.effectors.len() != count {
        return Err(AttainableError::BadState { got: t.state.len() });
    }
    let x = &t.state[..RIGID_STATES];
    let mut u = t.effectors.clone();
    let mut dx = [0.0; RIGID_STATES];
    let eval = |u: &[f64], dx: &mut [f64; RIGID_STATES]| {
        rigid_derivative(ac, x, u, None, env, dx, None);
        accel(dx)
    };
    let a0 = eval(&u, &mut dx);
    let min: Vec<f64> = effectors.iter().map(|&i| ac.effectors[i].min).collect();
    let max: Vec<f64> = effectors.iter().map(|&i| ac.effectors[i].max).collect();
    let u0: Vec<f64> = effectors.iter().map(|&i| t.effectors[i]).collect();
    // Nonlinear vertices: Gray-code order would change one effector per step; plain binary
    // is as cheap here (each evaluation sets all n).
    let mut vertices = Vec::with_capacity(1 << n);
    for k in 0..(1usize << n) {
        for (bit, &i) in effectors.iter().enumerate() {
            u[i] = if k >> bit & 1 == 1 { max[bit] } else { min[bit] };
        }
        vertices.push(eval(&u, &mut dx));
    }
    u.copy_from_slice(&t.effectors);
    // Effectiveness by central differences, step 1e-6 of the range.
    let mut b = Vec::with_capacity(n);
    for (bit, &i) in effectors.iter().enumerate() {
        let h = 1e-6 * (max[bit] - min[bit]).abs().max(1e-3);
        u[i] = u0[bit] + h;
        let p = eval(&u, &mut dx);
        u[i] = u0[bit] - h;
        let m = eval(&u, &mut dx);
        u[i] = u0[bit];
        b.push(std::array::from_fn(|k| (p[k] - m[k]) / (2.0 * h)));
    }
    let mut centre = a0;
    let mut generators = Vec::with_capacity(n);
    for bit in 0..n {
        let mid = 0.5 * (min[bit] + max[bit]);
        let half = 0.5 * (max[bit] - min[bit]);
        for k in 0..6 {
            centre[k] += b[bit][k] * (mid - u0[bit]);
        }
        generators.push(std::array::from_fn(|k| b[bit][k] * half));
    }
    let mut authority = [0.0f64; 6];
    let mut vertex_min = [f64::INFINITY; 6];
    let mut vertex_max = [f64::NEG_INFINITY; 6];
    for v in &vertices {
        for k in 0..6 {
            authority[k] = authority[k].max((v[k] - a0[k]).abs());
            vertex_min[k] = vertex_min[k].min(v[k]);
            vertex_max[k] = vertex_max[k].max(v[k]);
        }
    }
    let finite = |a: &[f64; 6]| a.iter().all(|v| v.is_finite());
    if !finite(&a0) || !vertices.iter().all(finite) || !b.iter().all(finite) {
        return Err(AttainableError::NonFinite);
    }
    let names = effectors.iter().map(|&i| ac.effectors[i].name.clone()).collect();
    Ok(AttainableSet {
        effectors: effectors.to_vec(),
        names,
        a0,
        vertices,
        b,
        u0,
        min,
        max,
        centre,
        generators,
        authority,
        vertex_min,
        vertex_max,
    })
}

impl AttainableSet {
    /// The linearised image of box vertex `k` (same bit convention as [`Self::vertices`]).
    pub fn linear_vertex(&self, k: usize) -> [f64; 6] {
        let mut a = self.a0;
        for bit in 0..self.b.len() {
            let ui = if k >> bit & 1 == 1 { self.max[bit] } else { self.min[bit] };
            for (j, aj) in a.iter_mut().enumerate() {
                *aj += self.b[bit][j] * (ui - self.u0[bit]);
            }
        }
        a
    }

    /// The convex hull of the nonlinear vertices projected on axes `i` (x) and `j` (y),
    /// counter-clockwise: the attainable set of the model itself, thrust never negative. In
    /// hover each rotor's contribution is a segment (thrust and torque ∝ Ω²), the set is then
    /// the Minkowski sum of segments and this hull is its exact projection.
    pub fn hull(&self, i: usize, j: usize) -> Vec<(f64, f64)> {
        convex_hull(&self.vertices.iter().map(|v| (v[i], v[j])).collect::<Vec<_>>())
    }

    /// The all-minimum corner v₀ projected on `axes`, and each effector's segment sᵢ: the
    /// change of the vertex with only effector i at its maximum.
    fn segments(&self, axes: [usize; 3]) -> ([f64; 3], Vec<[f64; 3]>) {
        let p = |v: &[f64; 6]| axes.map(|k| v[k]);
        let v0 = p(&self.vertices[0]);
        let seg = (0..self.b.len())
            .map(|i| {
                let v = p(&self.vertices[1 << i]);
                [v[0] - v0[0], v[1] - v0[1], v[2] - v0[2]]
            })
            .collect();
        (v0, seg)
    }

    /// The facets of the nonlinear set projected on the axes `axes` (three of [`AXES`]), as
    /// planes n·a ≤ offset with unit normals. In hover every effector's contribution is a
    /// segment sᵢ (its vertex change from the all-minimum corner), checked on the vertices
    /// to 1e-9 of their scale; the set is then the zonohedron v₀ + Σ tᵢ sᵢ, tᵢ ∈ [0, 1],
    /// whose facet normals are the cross products sᵢ × sⱼ of non-parallel pairs (both
    /// signs, duplicates once), each with offset h(n) = n·v₀ + Σ max(0, n·sᵢ).
    pub fn facets(&self, axes: [usize; 3]) -> Result<Vec<Facet>, AttainableError> {
        let p = |v: &[f64; 6]| axes.map(|k| v[k]);
        let (v0, seg) = self.segments(axes);
        let scale = self.vertices.iter().flat_map(&p).fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()));
        let mut error = 0.0f64;
        for (k, v) in self.vertices.iter().enumerate() {
            let v = p(v);
            for c in 0..3 {
                let sum = v0[c] + (0..seg.len()).filter(|i| k >> i & 1 == 1).map(|i| seg[i][c]).sum::<f64>();
                error = error.max((v[c] - sum).abs());
            }
        }
        if error > 1e-9 * scale {
            return Err(AttainableError::NotSeparable { error });
        }
        let dot3 = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let big = seg.iter().fold(0.0f64, |m, s| m.max(dot3(s, s).sqrt()));
        let mut out: Vec<Facet> = Vec::new();
        for i in 0..seg.len() {
            for j in i + 1..seg.len() {
                let (a, b) = (seg[i], seg[j]);
                let n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
                let len = dot3(&n, &n).sqrt();
                if len <= 1e-9 * big * big {
                    continue;
                }
                for sign in [1.0, -1.0] {
                    let normal = n.map(|x| sign * x / len);
                    if out.iter().any(|f| dot3(&f.normal, &normal) > 1.0 - 1e-12) {
                        continue;
                    }
                    let offset = dot3(&normal, &v0) + seg.iter().map(|s| dot3(&normal, s).max(0.0)).sum::<f64>();
                    out.push(Facet { normal, offset });
                }
            }
        }
        Ok(out)
    }

    /// The faces of the nonlinear set on the axes `axes` (as [`AttainableSet::facets`]), each
    /// a polygon of 3-D points (closed: the last joins the first): the face of normal n is
    /// b + {Σ tₖ sₖ, tₖ ∈ [0, 1]} over the segments in its plane (|n·sₖ| ≤ 1e-9 of their
    /// scale), b = v₀ + Σ over the segments with n·sₖ > 0: a zonogon, whose vertices are the
    /// partial sums of its segments taken in the order of their angle in the plane.
    pub fn faces(&self, axes: [usize; 3]) -> Result<Vec<Face>, AttainableError> {
        let facets = self.facets(axes)?;
        let (v0, seg) = self.segments(axes);
        let dot3 = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let add = |a: [f64; 3], b: &[f64; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
        let big = seg.iter().fold(f64::MIN_POSITIVE, |m, s| m.max(dot3(s, s).sqrt()));
        let faces = facets.iter().map(|f| {
            let n = f.normal;
            let in_plane: Vec<[f64; 3]> = seg.iter().filter(|s| dot3(&n, s).abs() <= 1e-9 * big).copied().collect();
            let mut base = seg.iter().filter(|s| dot3(&n, s) > 1e-9 * big).fold(v0, add);
            // In-plane axes e1 (the first segment's direction) and e2 = n × e1; each segment
            // turned into the half-plane of angles [0, π) (its flip moves the base).
            let e1 = in_plane[0].map(|x| x / dot3(&in_plane[0], &in_plane[0]).sqrt());
            let e2 = [n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2], n[0] * e1[1] - n[1] * e1[0]];
            let mut g: Vec<(f64, [f64; 3])> = in_plane
                .iter()
                .map(|s| {
                    let angle = dot3(s, &e2).atan2(dot3(s, &e1));
                    if !(0.0..std::f64::consts::PI - 1e-12).contains(&angle) {
                        base = add(base, s);
                        let flipped = s.map(|x| -x);
                        (dot3(&flipped, &e2).atan2(dot3(&flipped, &e1)).max(0.0), flipped)
                    } else {
                        (angle, *s)
                    }
                })
                .collect();
            g.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut ring = vec![base];
            let mut at = base;
            for (_, s) in &g {
                at = add(at, s);
                ring.push(at);
            }
            for (_, s) in &g {
                at = add(at, &s.map(|x| -x));
                ring.push(at);
            }
            ring.pop();
            ring
        });
        Ok(faces.collect())
    }

    /// Support function of the zonotope: max over the set of d·a.
    pub fn support(&self, d: &[f64; 6]) -> f64 {
        dot(d, &self.centre) + self.generators.iter().map(|g| dot(d, g).abs()).sum::<f64>()
    }

    /// Per-axis extremes of the zonotope: centre ∓ Σ|gₖ|.
    pub fn zonotope_bounds(&self) -> ([f64; 6], [f64; 6]) {
        let r: [f64; 6] = std::array::from_fn(|k| self.generators.iter().map(|g| g[k].abs()).sum());
        (std::array::from_fn(|k| self.centre[k] - r[k]), std::array::from_fn(|k| self.centre[k] + r[k]))
    }

    /// Vertices (counter-clockwise) of the zonotope's projection on axes `i` (x) and `j` (y).
    /// Generators whose projection is below 1e-12 of the largest are dropped; with none left
    /// the result is the centre alone; with parallel ones, a segment traversed both ways.
    pub fn zonogon(&self, i: usize, j: usize) -> Vec<(f64, f64)> {
        let c = (self.centre[i], self.centre[j]);
        let mut g: Vec<(f64, f64)> = self.generators.iter().map(|g| (g[i], g[j])).collect();
        let big = g.iter().fold(0.0f64, |m, v| m.max(v.0.hypot(v.1)));
        g.retain(|v| v.0.hypot(v.1) > 1e-12 * big && big > 0.0);
        if g.is_empty() {
            return vec![c];
        }
        for v in &mut g {
            if v.1 < 0.0 || (v.1 == 0.0 && v.0 < 0.0) {
                *v = (-v.0, -v.1);
            }
        }
        g.sort_by(|a, b| a.1.atan2(a.0).total_cmp(&b.1.atan2(b.0)));
        let mut p = g.iter().fold(c, |p, v| (p.0 - v.0, p.1 - v.1));
        let mut out = Vec::with_capacity(2 * g.len());
        for s in [2.0, -2.0] {
            for v in &g {
                out.push(p);
                p = (p.0 + s * v.0, p.1 + s * v.1);
            }
        }
        out
    }
}

/// Convex hull (counter-clockwise, Andrew's monotone chain) of points on two axes; points
/// within 1e-12 of the hull's scale from an edge are dropped.
pub fn convex_hull(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let scale = p.iter().fold(0.0f64, |m, v| m.max(v.0.abs()).max(v.1.abs())).max(f64::MIN_POSITIVE);
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for &q in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 1e-12 * scale * scale {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// True when `p` lies in the convex polygon `poly` (counter-clockwise, as from
/// [`AttainableSet::zonogon`]) within `tol` (distance units of the axes).
pub fn polygon_contains(poly: &[(f64, f64)], p: (f64, f64), tol: f64) -> bool {
    if poly.is_empty() {
        return false;
    }
    let (mut lo, mut hi) = ((f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY));
    for v in poly {
        lo = (lo.0.min(v.0), lo.1.min(v.1));
        hi = (hi.0.max(v.0), hi.1.max(v.1));
    }
    if p.0 < lo.0 - tol || p.0 > hi.0 + tol || p.1 < lo.1 - tol || p.1 > hi.1 + tol {
        return false;
    }
    (0..poly.len()).all(|k| {
        let a = poly[k];
        let b = poly[(k + 1) % poly.len()];
        let e = (b.0 - a.0, b.1 - a.1);
        let len = e.0.hypot(e.1);
        len == 0.0 || (e.0 * (p.1 - a.1) - e.1 * (p.0 - a.0)) / len >= -tol
    })
}

/// Authority relative to a baseline, per axis; `None` where the baseline's is below
/// `1e-9` of its largest (e.g. the lateral axis of an uncanted quad in hover).
pub fn normalised(set: &AttainableSet, baseline: &AttainableSet) -> [Option<f64>; 6] {
    let big = baseline.authority.iter().fold(0.0f64, |m, v| m.max(*v));
    std::array::from_fn(|k| (baseline.authority[k] > 1e-9 * big && big > 0.0).then(|| set.authority[k] / baseline.authority[k]))
}

/// A face of a 3-D attainable set: its corners in order, closed (the last joins the first),
/// in the three axes' units ([`AttainableSet::faces`]).
pub type Face = Vec<[f64; 3]>;

/// A facet plane of a 3-D attainable set: n·a ≤ offset ([`AttainableSet::facets`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Facet {
    /// Outward unit normal, over the three axes asked (dimensionless).
    pub normal: [f64; 3],
    /// The plane's offset, in the axes' units (m/s², rad/s²) along the normal.
    pub offset: f64,
}

/// Unit of each axis of [`AXES`]: linear then angular accelerations.
pub const AXIS_UNITS: [&str; 6] = ["m/s²", "m/s²", "m/s²", "rad/s²", "rad/s²", "rad/s²"];

/// One axis of an attainable set: the trim, the extremes of the nonlinear vertices and of the
/// zonotope, the authority and its ratio to a baseline's (serializes as the `axes` entries
/// of `vtol attainable --json`). Values in [`AxisReport::unit`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct AxisReport {
    /// The axis: a body acceleration (`du`, `dv`, `dw`; `dp`, `dq`, `dr`).
    pub axis: &'static str,
    /// m/s² or rad/s².
    pub unit: &'static str,
    /// Authority: the largest |a − a_trim| over the nonlinear vertices.
    pub authority: f64,
    /// The authority over the baseline's ([`normalised`]).
    pub normalised: Option<f64>,
    /// Least value over the nonlinear vertices.
    pub vertex_min: f64,
    /// Greatest value over the nonlinear vertices.
    pub vertex_max: f64,
    /// Least value of the zonotope, the linearised attainable set.
    pub zonotope_min: f64,
    /// Greatest value of the zonotope.
    pub zonotope_max: f64,
    /// The linearised authority, largest |a − a_trim| over the zonotope.
    pub linear_authority: f64,
    /// `linear_authority / authority`: how much the linearised set overstates (> 1) or
    /// understates the model's authority on this axis (`None` where the authority is below
    /// 1e-9 of the largest axis's: round-off).
    pub linear_over_nonlinear: Option<f64>,
    /// The value at the trim.
    pub trim: f64,
}

impl AttainableSet {
    /// The six axes ([`AXES`]), the authority normalised by `baseline`'s.
    pub fn axes_report(&self, baseline: &AttainableSet) -> Vec<AxisReport> {
        let norm = normalised(self, baseline);
        let (zlo, zhi) = self.zonotope_bounds();
        let big = self.authority.iter().fold(f64::MIN_POSITIVE, |m, v| m.max(*v));
        (0..6)
            .map(|k| AxisReport {
                axis: AXES[k],
                unit: AXIS_UNITS[k],
                authority: self.authority[k],
                linear_authority: (zhi[k] - self.a0[k]).abs().max((zlo[k] - self.a0[k]).abs()),
                linear_over_nonlinear: (self.authority[k] > 1e-9 * big)
                    .then(|| (zhi[k] - self.a0[k]).abs().max((zlo[k] - self.a0[k]).abs()) / self.authority[k]),
                normalised: norm[k],
                vertex_min: self.vertex_min[k],
                vertex_max: self.vertex_max[k],
                zonotope_min: zlo[k],
                zonotope_max: zhi[k],
                trim: self.a0[k],
            })
            .collect()
    }
}
