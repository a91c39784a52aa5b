//! Attainable control set (paper section 8, Figures 21-23) of the lift rotors in hover.

use vtol_dynamics::analysis::attainable::{attainable, axis_index, default_effectors, normalised, polygon_contains, AttainableSet};
use vtol_dynamics::description::{self, Override};
use vtol_dynamics::dynamics::Environment;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::trim::{trim, FlightCondition, TrimOptions};

fn set(file: &str, cant: Option<f64>) -> AttainableSet {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft").join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let o: Vec<Override> = cant.map(|c| Override { path: "lift_rotors.cant_deg".into(), value: c }).into_iter().collect();
    let ac = Aircraft::build(&description::parse(&text, file, &o).unwrap(), ActuatorMode::External).unwrap();
    let env = Environment::default();
    let t = trim(&ac, &FlightCondition::level(0.0), &env, &TrimOptions::default()).unwrap();
    attainable(&ac, &t, &env, &default_effectors(&ac)).unwrap()
}

/// Deterministic directions in R⁶ (a fixed LCG), plus the 12 axis directions.
fn directions() -> Vec<[f64; 6]> {
    let mut s: u64 = 12345;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut out: Vec<[f64; 6]> = (0..200).map(|_| std::array::from_fn(|_| next())).collect();
    for k in 0..6 {
        for s in [1.0, -1.0] {
            let mut d = [0.0; 6];
            d[k] = s;
            out.push(d);
        }
    }
    out
}

fn check_zonotope(a: &AttainableSet) {
    let n = a.effectors.len();
    assert_eq!(a.vertices.len(), 1 << n);
    let lin: Vec<[f64; 6]> = (0..1usize << n).map(|k| a.linear_vertex(k)).collect();
    let scale = a.generators.iter().flatten().fold(1e-12f64, |m, v| m.max(v.abs()));
    for d in directions() {
        let h = a.support(&d);
        let best = lin.iter().map(|v| v.iter().zip(&d).map(|(x, y)| x * y).sum::<f64>()).fold(f64::NEG_INFINITY, f64::max);
        // Every linearised vertex inside, and the support attained by one (the zonotope is
        // exactly the hull of the box vertices' images).
        assert!(best <= h + 1e-9 * scale, "vertex outside: {best} > {h}");
        assert!(best >= h - 1e-9 * scale * n as f64, "support not attained: {best} < {h}");
    }
    for (i, j) in [(1, 5), (2, 5), (3, 4), (0, 2)] {
        let poly = a.zonogon(i, j);
        assert!(poly.len() <= 2 * n);
        for v in &lin {
            assert!(polygon_contains(&poly, (v[i], v[j]), 1e-9 * scale), "axes {i},{j}: ({}, {}) outside {poly:?}", v[i], v[j]);
        }
        // A point clearly outside is rejected.
        let (lo, hi) = a.zonotope_bounds();
        assert!(!polygon_contains(&poly, (hi[i] + 0.1 * scale + 1.0, 0.5 * (lo[j] + hi[j])), 1e-9 * scale));
    }
}

/// Paper section 8, Figures 21-23: no lateral acceleration without cant; with dihedral cant
/// (negative: the thrusts lean inboard) the lateral and yaw maxima grow monotonically with
/// |cant|. The file's spins make the canted thrusts' yaw moment add to the reaction torques
/// for dihedral cant (header of aircraft/quad_lift_cruise.toml). Lateral authority is even in
/// the cant (mirror image), so it grows on both signs. Yaw authority cannot: the tilt's yaw
/// moment x·T·sin(cant) is odd in the cant, the reaction torque even, so what adds for one
/// sign subtracts for the other: with outboard cant the yaw authority first falls, then
/// grows again beyond +5°; asserted too.
#[test]
fn quad_lift_cruise_cant_gives_lateral_and_yaw_authority() {
    let (v, r) = (axis_index("lateral").unwrap(), axis_index("yaw").unwrap());
    let base = set("quad_lift_cruise.toml", Some(0.0));
    check_zonotope(&base);
    assert_eq!(base.vertices.len(), 16);
    // Figure 22: no lateral acceleration without cant (hover, wings level).
    assert!(base.authority[v] < 1e-9, "lateral authority at cant 0: {}", base.authority[v]);
    assert!(base.zonotope_bounds().1[v] - base.zonotope_bounds().0[v] < 1e-9);
    assert!(base.authority[r] > 0.0);
    let norm0 = normalised(&base, &base);
    assert!(norm0[v].is_none() && norm0[r] == Some(1.0));
    let cants = [1.0, 2.0, 3.0, 5.0, 7.5, 10.0];
    let (mut last_v, mut last_r) = (base.authority[v], base.authority[r]);
    let mut lateral = Vec::new();
    for c in cants {
        let a = set("quad_lift_cruise.toml", Some(-c));
        check_zonotope(&a);
        let n = normalised(&a, &base);
        eprintln!("cant {:+5.1}: lateral {:.4} m/s², yaw {:.4} rad/s² (x{:.3})", -c, a.authority[v], a.authority[r], n[r].unwrap());
        // Strict growth, by more than 1 % per step: the smallest step (1° at 1°..3°) adds
        // ~17 % of lateral and ~10 % of yaw authority; round-off is ~1e-12.
        assert!(a.authority[v] > last_v * 1.01 && a.authority[v] > 0.05, "dihedral {c}: lateral {} after {last_v}", a.authority[v]);
        assert!(a.authority[r] > last_r * 1.01, "dihedral {c}: yaw {} after {last_r}", a.authority[r]);
        assert!(n[r].unwrap() > 1.0);
        last_v = a.authority[v];
        last_r = a.authority[r];
        lateral.push(a.authority[v]);
    }
    // Figure 21's -10° case: several times the uncanted yaw authority.
    assert!(last_r > 2.0 * base.authority[r], "dihedral 10: yaw {last_r} vs {}", base.authority[r]);
    let mut yaw_out = Vec::new();
    for (k, c) in cants.iter().enumerate() {
        let a = set("quad_lift_cruise.toml", Some(*c));
        eprintln!("cant {:+5.1}: lateral {:.4} m/s², yaw {:.4} rad/s²", c, a.authority[v], a.authority[r]);
        // Mirror image of the dihedral case: the same lateral authority to round-off.
        assert!((a.authority[v] - lateral[k]).abs() <= 1e-9 * lateral[k], "cant ±{c}: lateral {} vs {}", a.authority[v], lateral[k]);
        yaw_out.push(a.authority[r]);
    }
    // Outboard: the yaw authority falls at once (by > 5 % at +1°: 0.62 against 0.68 rad/s²)
    // and stays low through +5°: the differential-thrust yaw moment per unit thrust,
    // Q/T − x·sin(cant), vanishes at +2.7° (arm x = 0.62 m, Q/T ≈ 0.030 m for the BEMT rotors
    // at full speed); what is left, ~0.62 rad/s², is the roll moment's yaw acceleration
    // through Ixz, so the dip is shallow. Beyond, the tilt term dominates and the authority
    // grows past the uncanted one.
    let low = 0.95 * base.authority[r];
    assert!(yaw_out[..4].iter().all(|y| *y < low), "outboard yaw {yaw_out:?} vs uncanted {}", base.authority[r]);
    assert!(yaw_out[3] < yaw_out[4] && yaw_out[4] < yaw_out[5] && yaw_out[5] > base.authority[r], "outboard yaw {yaw_out:?}");
}

/// All 2^12 vertices of the 12-rotor aircraft and its zonotope. How long it takes is measured
/// by `benches/analysis.rs` (BENCHMARKS.md), not asserted here.
#[test]
fn twelve_rotor_vertex_set_is_complete() {
    let a = set("lift_cruise.toml", None);
    assert_eq!(a.effectors.len(), 12);
    assert_eq!(a.vertices.len(), 4096);
    check_zonotope(&a);
}

#[test]
fn bad_input_is_an_error() {
    assert!(axis_index("sideways").is_err());
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../aircraft/quad_lift_cruise.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let ac = Aircraft::build(&description::parse(&text, "q", &[]).unwrap(), ActuatorMode::External).unwrap();
    let env = Environment::default();
    let t = trim(&ac, &FlightCondition::level(0.0), &env, &TrimOptions::default()).unwrap();
    assert!(attainable(&ac, &t, &env, &[]).is_err());
    assert!(attainable(&ac, &t, &env, &[999]).is_err());
    assert!(attainable(&ac, &t, &env, &[0; 21]).is_err());
}

/// The nonlinear set on the model: no vertex has a negative total rotor thrust (at the level
/// hover trim the vertical acceleration never exceeds g, the all-rotors-off vertex), while the
/// linearised zonotope extends past g (rotor thrust gone negative). Its hull contains every
/// projected vertex. On the quad Lift+Cruise at −5° cant the reported yaw ratio of the
/// linearised authority to the model's is the zonotope's excess exactly, and above 1: the
/// linearisation overstates yaw.
#[test]
fn nonlinear_set_has_no_negative_thrust_and_reports_the_linear_excess() {
    let g = Environment::default().gravity;
    let (w, p, r) = (axis_index("vertical").unwrap(), axis_index("roll").unwrap(), axis_index("yaw").unwrap());
    for (file, cant) in
        [("quad_lift_cruise.toml", Some(-5.0)), ("quad_lift_cruise.toml", Some(0.0)), ("lift_cruise.toml", None), ("quadrotor.toml", None)]
    {
        let a = set(file, cant);
        let worst = a.vertices.iter().map(|v| v[w]).fold(f64::NEG_INFINITY, f64::max);
        assert!(worst <= g * (1.0 + 1e-9), "{file} {cant:?}: vertical acceleration {worst} > g (negative thrust)");
        let (_, zhi) = a.zonotope_bounds();
        assert!(zhi[w] > g, "{file} {cant:?}: the zonotope reaches {} (the linearisation's negative thrust)", zhi[w]);
        let hull = a.hull(p, r);
        assert!(a.vertices.iter().all(|v| polygon_contains(&hull, (v[p], v[r]), 1e-9)), "{file}: hull holds every vertex");
    }
    let a = set("quad_lift_cruise.toml", Some(-5.0));
    let report = a.axes_report(&a);
    let yaw = &report[r];
    assert_eq!((yaw.axis, yaw.unit), ("dr", "rad/s²"));
    let (zlo, zhi) = a.zonotope_bounds();
    let linear = (zhi[r] - a.a0[r]).abs().max((zlo[r] - a.a0[r]).abs());
    assert!((yaw.linear_authority - linear).abs() <= 1e-12 * linear);
    let ratio = yaw.linear_over_nonlinear.unwrap();
    assert!((ratio - linear / a.authority[r]).abs() < 1e-12 && ratio > 1.0, "yaw linear/nonlinear {ratio}");
    eprintln!("quad lift+cruise −5°: yaw {:.4} rad/s² nonlinear, {:.4} linearised (×{ratio:.3})", a.authority[r], linear);
    let table = vtol_dynamics::text::reports::attainable_table(&report);
    assert!(table.contains("rad/s²") && table.contains("m/s²") && table.contains("linear/nonlinear"), "{table}");
}

/// 3-D sets: the facets of the nonlinear zonohedron on (vertical, roll, yaw) hold every
/// vertex and each touches at least three of them (a plane through a face, to 1e-9 of the
/// scale); the linearised set's vertices leave it (the linearisation claims thrust the
/// rotors cannot give: negative thrust, above g downward).
#[test]
fn three_dimensional_facets_bound_the_nonlinear_vertices() {
    let axes = [axis_index("vertical").unwrap(), axis_index("roll").unwrap(), axis_index("yaw").unwrap()];
    for (file, cant) in [("quad_lift_cruise.toml", Some(-5.0)), ("lift_cruise.toml", None)] {
        let a = set(file, cant);
        let facets = a.facets(axes).unwrap();
        assert!(facets.len() >= 6, "{file}: {} facets", facets.len());
        let p = |v: &[f64; 6]| axes.map(|k| v[k]);
        let scale = a.vertices.iter().flat_map(&p).fold(0.0f64, |m, x| m.max(x.abs()));
        let d = |f: &vtol_dynamics::analysis::attainable::Facet, v: [f64; 3]| {
            f.normal.iter().zip(v).map(|(n, x)| n * x).sum::<f64>() - f.offset
        };
        for f in &facets {
            assert!(a.vertices.iter().all(|v| d(f, p(v)) <= 1e-9 * scale), "{file}: a vertex outside {f:?}");
            let touching = a.vertices.iter().filter(|v| d(f, p(v)).abs() <= 1e-9 * scale).count();
            assert!(touching >= 3, "{file}: facet {f:?} touches {touching} vertices");
        }
        let n = a.effectors.len();
        let outside = (0..1usize << n).any(|k| facets.iter().any(|f| d(f, p(&a.linear_vertex(k))) > 1e-6 * scale));
        assert!(outside, "{file}: the linearised set lies within the nonlinear one");
    }
}

/// The faces of a 3-D set (what `vtol attainable --plot3d` draws): each lies in its own facet
/// plane and inside every other (to 1e-9 of the scale), has at least three corners, and
/// every corner is a vertex of the set (a sum of its segments). On (lateral, vertical, yaw)
/// and (vertical, roll, yaw), with cant (a lateral authority) and without.
#[test]
fn three_dimensional_faces_lie_on_the_facets() {
    let d =
        |f: &vtol_dynamics::analysis::attainable::Facet, v: &[f64; 3]| f.normal.iter().zip(v).map(|(n, x)| n * x).sum::<f64>() - f.offset;
    for (file, cant, names) in [
        ("quad_lift_cruise.toml", Some(-10.0), ["lateral", "vertical", "yaw"]),
        ("quad_lift_cruise.toml", Some(-5.0), ["vertical", "roll", "yaw"]),
        ("lift_cruise.toml", None, ["vertical", "roll", "yaw"]),
    ] {
        let axes = names.map(|n| axis_index(n).unwrap());
        let a = set(file, cant);
        let (facets, faces) = (a.facets(axes).unwrap(), a.faces(axes).unwrap());
        assert_eq!(facets.len(), faces.len());
        let p = |v: &[f64; 6]| axes.map(|k| v[k]);
        let scale = a.vertices.iter().flat_map(&p).fold(0.0f64, |m, x| m.max(x.abs()));
        for (k, face) in faces.iter().enumerate() {
            assert!(face.len() >= 3, "{file} {names:?}: face {k} has {} corners", face.len());
            for c in face {
                assert!(d(&facets[k], c).abs() <= 1e-9 * scale, "{file} {names:?}: face {k} off its plane");
                assert!(facets.iter().all(|f| d(f, c) <= 1e-9 * scale), "{file} {names:?}: face {k} outside the set");
                let is_vertex = a.vertices.iter().any(|v| p(v).iter().zip(c).all(|(x, y)| (x - y).abs() <= 1e-9 * scale));
                assert!(is_vertex, "{file} {names:?}: corner {c:?} of face {k} is not a vertex of the set");
            }
        }
    }
}
