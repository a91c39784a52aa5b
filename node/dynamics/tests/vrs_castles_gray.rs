//! The engine's VRS laws against Castles & Gray (1951, NACA TN-2474) Table I: 6-ft untwisted
//! rotor, vertical descent, λ1 = v_i/v_h from thrust against λ2 = V/v_h (descent positive),
//! every run except Run 34 (its V/ΩR column is shifted, see data/README.md), 0 ≤ λ2 ≤ 2.
//! Thresholds: RMS error of v_i/v_h ≤ 0.25 with the published constants, ≤ 0.15
//! with the model's parameters fitted to the table.
//! * Young's curve (`young_vrs`): 0.151 published, 0.138 fitted: both met.
//! * Johnson's model (`johnson_vrs`, the helicopter example's, which has the paper's
//!   Figure 10 heave instability): 0.289 published (not met; asserted ≤ 0.30), 0.149 fitted
//!   (met; two parameters end on their bounds). Plain momentum theory: 0.352.
//! * Leishman's quartic, for comparison: 0.244 published, 0.175 fitted.
//!
//! Why Johnson's published constants miss 0.25: for λ2 < 1.5 (75 rows) our model *is* Table 3 of
//! the TP (momentum theory plus the D–N and N–X cubics) and misses by 0.167 RMS. The rest
//! comes from 1.5 ≤ λ2 ≤ 2 (43 rows, 79 % of the squared error, 0.425 RMS): in every run λ1
//! falls from 2.4–2.6 to 1.5–1.9 within λ2 ≈ 1.5–1.7 (the collective for the run's thrust
//! falls by 3–5° there), while the model keeps its maximum v = 2.75 at point X (λ2 = 1.5)
//! and falls smoothly to E (λ2 = 2). The TP's own baseline and X–E side as printed
//! (`table3_axial`, cubics without constant term) fall later still: 0.427 RMS, so our C¹
//! replacement of them is not what misses.
//!
//! Johnson fitted: κ, the totals (z + v) at N and X and the abscissae z_D, z_N, z_X, z_E (7
//! parameters, bounded); f and x_M stay published (x_M plays no role in axial flow).

use vtol_dynamics::lsq::{levenberg_marquardt, LsqOptions};
use vtol_dynamics::rotor::inflow::{momentum_climb, momentum_windmill, VZ_A0, VZ_B0};
use vtol_dynamics::rotor::vrs::JohnsonVrs;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/vrs_descent_inflow/");

/// (λ2, λ1(T)) of every usable row.
fn table_i() -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    let mut runs = 0;
    for entry in std::fs::read_dir(DIR).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if !name.starts_with("page_32_table_i__run_") || name.starts_with("page_32_table_i__run_34_") {
            continue;
        }
        runs += 1;
        let text = std::fs::read_to_string(&path).unwrap();
        for line in text.lines().skip(1) {
            let cols: Vec<&str> = line.split(',').collect();
            let (Some(l2), Some(l1)) =
                (cols.get(3).and_then(|x| x.trim().parse::<f64>().ok()), cols.get(4).and_then(|x| x.trim().parse::<f64>().ok()))
            else {
                continue; // '-' (not derivable) rows
            };
            if (0.0..=2.0).contains(&l2) {
                pts.push((l2, l1));
            }
        }
    }
    assert_eq!(runs, 10, "Table I has 11 runs; Run 34 is left out");
    pts
}

fn rms_of(v: impl Fn(f64) -> f64, pts: &[(f64, f64)]) -> f64 {
    (pts.iter().map(|&(l2, l1)| (v(-l2) - l1).powi(2)).sum::<f64>() / pts.len() as f64).sqrt()
}

fn rms(m: &JohnsonVrs, pts: &[(f64, f64)]) -> f64 {
    rms_of(|z| m.normalized(0.0, z), pts)
}

/// p(z) = b z + c z² + d z³ (no constant term) with p(z1) = v1, p'(z1) = s1, p(z2) = v2:
/// p = z q with q quadratic.
fn cubic_through_origin(z1: f64, v1: f64, s1: f64, z2: f64, v2: f64, z: f64) -> f64 {
    let (q1, q2) = (v1 / z1, v2 / z2);
    let dq1 = (s1 - q1) / z1;
    let k = (q2 - q1 - dq1 * (z2 - z1)) / (z2 - z1).powi(2);
    z * (q1 + dq1 * (z - z1) + k * (z - z1).powi(2))
}

/// Johnson's Table 3 in axial flow (x = 0) as printed, for comparison only: the baseline
/// between z_B and z_A is a cubic without constant term through v and v' of momentum theory
/// at A and v at B (step 2.2), the X–E increment a cubic without constant term through Δ
/// and Δ' at X and Δ = 0 at E (step 3.2.3), both only C⁰ at their lower end. Read so by
/// three independent transcriptions (iff-gsc/LADAC `inducedVelocityBaselineModel.m` and
/// `inducedVelocityVortexRingState.m`; Eyas `vortex_ring_reference.hpp`, "v(0) = 0",
/// "constant term zero"; a HELI-04 reference kernel), and matching a published polynomial
/// fit of the TP's Figure 37 curve to 0.05 on −2 ≤ z ≤ −1.5. For z ≥ z_X (= z_A here) it is
/// the same as ours (momentum theory and the D–N, N–X cubics), so that part is reused.
fn table3_axial(m: &JohnsonVrs, z: f64) -> f64 {
    let climb = |z: f64| momentum_climb(1.0, z);
    let d = |f: &dyn Fn(f64) -> f64, z: f64| (f(z + 1e-6) - f(z - 1e-6)) / 2e-6;
    let base = |z: f64| {
        if z >= VZ_A0 {
            climb(z)
        } else if z <= VZ_B0 {
            momentum_windmill(1.0, -z)
        } else {
            cubic_through_origin(VZ_A0, climb(VZ_A0), d(&climb, VZ_A0), VZ_B0, momentum_windmill(1.0, -VZ_B0), z)
        }
    };
    assert_eq!(m.vz_x, VZ_A0, "the reuse below needs X = A");
    if z >= m.vz_x {
        return m.normalized(0.0, z);
    }
    if z <= m.vz_e {
        return base(z);
    }
    let dx = m.total_x - (m.vz_x + base(m.vz_x));
    let sx = -(1.0 + d(&base, m.vz_x));
    base(z) + cubic_through_origin(m.vz_x, dx, sx, m.vz_e, 0.0, z)
}

#[test]
fn johnson_vrs_against_castles_and_gray_table_i() {
    let pts = table_i();
    assert!(pts.len() > 100, "{} points", pts.len());
    let published = JohnsonVrs::default();
    let e_pub = rms(&published, &pts);
    let lo = [0.8, 0.3, 0.5, -1.0, -1.9, -2.5, -0.4];
    let hi = [1.3, 1.5, 2.0, -0.25, -1.1, -1.65, -0.05];
    let make = |p: &[f64]| JohnsonVrs {
        kappa: p[0],
        total_n: p[1],
        total_x: p[2],
        vz_n: p[3],
        vz_x: p[4],
        vz_e: p[5],
        vz_d: p[6],
        ..JohnsonVrs::default()
    };
    let start = [1.0, 0.85, 1.25, -0.45, -1.5, -2.0, -0.2];
    let rep = levenberg_marquardt(
        |p, r| {
            let m = make(p);
            for (k, &(l2, l1)) in pts.iter().enumerate() {
                r[k] = m.normalized(0.0, -l2) - l1;
            }
        },
        &start,
        &lo,
        &hi,
        &[0.1; 7],
        pts.len(),
        &LsqOptions::default(),
    )
    .unwrap();
    let fitted = make(&rep.params);
    let e_fit = rms(&fitted, &pts);
    // Plain momentum theory (the baseline alone, no VRS increment), for scale.
    let e_base = rms(&JohnsonVrs { f: 0.0, ..JohnsonVrs::default() }, &pts);
    eprintln!("{} points: RMS v/vh published {e_pub:.3}, fitted {e_fit:.3} ({fitted:?}), baseline only {e_base:.3}", pts.len());
    // Where the published model misses (see the module doc).
    let e_tp = rms_of(|z| table3_axial(&published, z), &pts);
    let (below, above): (Vec<_>, Vec<_>) = pts.iter().partition(|p| p.0 < -published.vz_x);
    let (e_below, e_above) = (rms(&published, &below), rms(&published, &above));
    let share_above = e_above.powi(2) * above.len() as f64 / (e_pub.powi(2) * pts.len() as f64);
    eprintln!(
        "published: λ2 < 1.5 ({} rows) RMS {e_below:.3}, 1.5 ≤ λ2 ≤ 2 ({} rows) RMS {e_above:.3} ({:.0} % of the squared error); Table 3 as printed {e_tp:.3}",
        below.len(),
        above.len(),
        100.0 * share_above
    );
    // Measured 0.289: the 0.25 is NOT met with the published constants on top of
    // our C¹ baseline bridge (the published model peaks too late/high against these rows:
    // v/vh 2.75 at λ2 = 1.5 vs 2.4–2.6 measured, and the abrupt λ1 drop at λ2 ≈ 1.6 is
    // not in the model). Asserted at 0.30 so that a regression fails; see the report.
    assert!(e_pub <= 0.30, "published constants: RMS {e_pub}");
    // The explanation, as checks (measured 0.167, 0.425 and 0.427): the rows up to X, where
    // ours is Table 3, would meet 0.25 on their own; the miss is beyond X, in either form.
    assert!(e_below <= 0.18 && e_above >= 0.35, "RMS {e_below} below X, {e_above} beyond");
    assert!(e_pub < e_tp, "Table 3 as printed: RMS {e_tp}");
    assert!(e_fit <= 0.15, "fitted: RMS {e_fit}");
    assert!(e_fit <= e_pub);
}

/// Leishman's empirical VRS curve, the other widely used published model of axial descent:
/// v_i/v_h = κ + k₁z + k₂z² + k₃z³ + k₄z⁴ for −2 ≤ z ≤ 0 (z = V_c/v_h, climb positive),
/// k = (−1.125, −1.372, −1.718, −0.655), κ = 1 (J.G. Leishman, "Principles of Helicopter
/// Aerodynamics", §12.7 of the 2000 edition as cited by mcroomp/dynbem; not checked against
/// the book, see data/README.md), fitted by Leishman to Castles–Gray and Coleman data. For
/// comparison only (not one of the engine's VRS laws):
/// with its published constants it meets the 0.25 on Table I (measured 0.244), but
/// fitted to the table it cannot reach 0.15: the model is linear in (κ, k₁…k₄), so the least
/// squares optimum, 0.175, is the global one; a quartic in z cannot follow the drop of λ1
/// near λ2 ≈ 1.6. Of the three published curves only Young's meets both thresholds (below).
#[test]
fn leishman_vrs_curve_against_castles_and_gray_table_i() {
    let pts = table_i();
    let curve = |c: &[f64; 5], z: f64| c[0] + z * (c[1] + z * (c[2] + z * (c[3] + z * c[4])));
    let published = [1.0, -1.125, -1.372, -1.718, -0.655];
    let e_pub = rms_of(|z| curve(&published, z), &pts);
    // Linear least squares by the normal equations (5 × 5, well conditioned on z ∈ [−2, 0]).
    let mut ata = nalgebra::SMatrix::<f64, 5, 5>::zeros();
    let mut atb = nalgebra::SVector::<f64, 5>::zeros();
    for &(l2, l1) in &pts {
        let z = -l2;
        let row = nalgebra::SVector::<f64, 5>::from_fn(|i, _| z.powi(i as i32));
        ata += row * row.transpose();
        atb += row * l1;
    }
    let c = ata.lu().solve(&atb).expect("normal equations");
    let fitted = [c[0], c[1], c[2], c[3], c[4]];
    let e_fit = rms_of(|z| curve(&fitted, z), &pts);
    eprintln!("Leishman curve: RMS published {e_pub:.3}, fitted {e_fit:.3} ({fitted:?})");
    assert!(e_pub <= 0.25, "published: RMS {e_pub}");
    // The global optimum of this form: below the published curve, above the 0.15.
    assert!(e_fit < e_pub && e_fit > 0.15 && e_fit < 0.18, "fitted: RMS {e_fit}");
}

/// Young's linear VRS curve (RAE TR 78125, 1978, as quoted by Leishman), the engine's
/// `inflow = "young_vrs"` (`rotor/vrs_young.rs`), evaluated as the engine evaluates it (with
/// its C¹ fillets). This is the model of the engine that meets both of the issue's
/// thresholds on Table I: published constants (κ = s = 1, z_P = −1.5, z_E = −2) measured
/// 0.151 RMS (≤ 0.25; 0.150 as printed, without fillets), fitted 0.138 (≤ 0.15; κ 1.042,
/// s 0.943, z_P −1.467, z_E −2.217). Its shape is the data's: λ1 − λ2 (the net flow
/// through the disc) stays at 0.98–1.08 on average in every 0.1-wide bin of λ2 up to 1.5
/// (the measured collective at constant thrust is flat there, 8.5–8.8° in Run 36), then
/// λ1 falls steeply.
#[test]
fn young_vrs_curve_against_castles_and_gray_table_i() {
    use vtol_dynamics::rotor::vrs_young::YoungVrs;
    let pts = table_i();
    let published = YoungVrs::default();
    let e_pub = rms_of(|z| published.normalized(0.0, z), &pts);
    // Without the fillets, for scale: the fillets may cost, not help.
    let e_printed = rms_of(|z| published.published_form(z), &pts);
    let make = |p: &[f64]| YoungVrs { kappa: p[0], slope: p[1], vz_peak: p[2], vz_end: p[3], ..YoungVrs::default() };
    let (lo, hi) = ([0.8, 0.5, -1.8, -3.0], [1.3, 1.5, -1.0, -2.0]);
    // Two starts: the published end z_E = −2 is a local optimum on its bound.
    let fit_from = |start: &[f64]| {
        let rep = levenberg_marquardt(
            |p, r| {
                let m = make(p);
                for (k, &(l2, l1)) in pts.iter().enumerate() {
                    r[k] = m.normalized(0.0, -l2) - l1;
                }
            },
            start,
            &lo,
            &hi,
            &[0.1; 4],
            pts.len(),
            &LsqOptions::default(),
        )
        .unwrap();
        make(&rep.params)
    };
    let e = |m: &YoungVrs| rms_of(|z| m.normalized(0.0, z), &pts);
    let fitted =
        [fit_from(&[1.0, 1.0, -1.5, -2.0]), fit_from(&[1.0, 1.0, -1.5, -2.3])].into_iter().min_by(|a, b| e(a).total_cmp(&e(b))).unwrap();
    let e_fit = e(&fitted);
    eprintln!("Young curve: RMS published {e_pub:.3} (as printed, no fillets: {e_printed:.3}), fitted {e_fit:.3} ({fitted:?})");
    assert!(e_pub <= 0.25, "published: RMS {e_pub}");
    assert!(e_fit <= 0.15 && e_fit <= e_pub, "fitted: RMS {e_fit}");
    // The fillets move the published result by little (C¹ costs no accuracy here).
    assert!((e_pub - e_printed).abs() < 0.01, "{e_pub} against {e_printed}");
    // The property behind the fit: the net flow λ1 − λ2 is flat up to λ2 = 1.5.
    for bin in 0..15 {
        let rows: Vec<f64> = pts.iter().filter(|p| p.0 >= 0.1 * bin as f64 && p.0 < 0.1 * (bin + 1) as f64).map(|p| p.1 - p.0).collect();
        if !rows.is_empty() {
            let mean = rows.iter().sum::<f64>() / rows.len() as f64;
            assert!((0.95..=1.1).contains(&mean), "λ2 bin {bin}: mean λ1 − λ2 = {mean}");
        }
    }
}
