//! The description turned into what the element loop reads: elements placed over the
//! disc, packed eight to a SIMD block, and the sums of the inflow's linear start.

use std::f64::consts::PI;

use super::kernel::{Block, ElementArrays, Lane, LinearStart, PreparedBemt, LANES};
use super::schema::{BemtModel, BladeSection};
use crate::rotor::common::{Disc, Spin};

impl BemtModel {
    pub(crate) fn prepare(&self, blades: u32, spin: Spin, disc: Disc) -> PreparedBemt {
        let r_tip = disc.radius_m;
        let secs = &self.sections;
        let hub = self.hub_r_over_radius.unwrap_or(secs[0].r_over_radius);
        let n_r = self.radial_elements;
        let n_a = self.azimuthal_elements;
        let n = n_r * n_a;
        let padded = n.div_ceil(LANES) * LANES;
        let blades = f64::from(blades);
        let weight = blades / n_a as f64;
        let width = (1.0 - hub) / n_r as f64;
        let mut e = ElementArrays::default();
        let mut lanes = Vec::with_capacity(padded);
        for i in 0..n_r {
            let x = hub + (i as f64 + 0.5) * width;
            let (c, tw) = interpolate(secs, x);
            for j in 0..n_a {
                let psi = 2.0 * PI * j as f64 / n_a as f64;
                e.r.push(x * r_tip);
                e.annulus.push(4.0 * PI * x * r_tip * width * r_tip / n_a as f64);
                lanes.push(Lane {
                    r: x * r_tip,
                    chord_dr: c * r_tip * width * r_tip * weight,
                    twist: tw.to_radians(),
                    psi,
                    x,
                    chord: c * r_tip,
                    azimuth: j,
                });
            }
        }
        for _ in n..padded {
            e.r.push(0.5 * r_tip);
            e.annulus.push(0.0);
            lanes.push(Lane::padding(r_tip));
        }
        let half_blades = 0.5 * blades;
        let blocks = lanes.chunks_exact(LANES).map(|l| Block::new(l, half_blades, hub)).collect();
        // The coarse grid of the inflow's first Newton step: every k-th azimuth, weighted k×,
        // 4 azimuths (the lowest count that integrates the harmonics ≤ 3 of the loads over
        // the azimuth exactly; those of linear aerodynamics in edgewise flow are ≤ 2).
        let coarse_blocks = if n_a > 4 && n_a.is_multiple_of(4) {
            let step = n_a / 4;
            let mut coarse: Vec<Lane> = lanes[..n]
                .iter()
                .filter(|l| l.azimuth.is_multiple_of(step))
                .map(|l| Lane { chord_dr: l.chord_dr * step as f64, ..*l })
                .collect();
            while !coarse.len().is_multiple_of(LANES) {
                coarse.push(Lane::padding(r_tip));
            }
            coarse.chunks_exact(LANES).map(|l| Block::new(l, half_blades, hub)).collect()
        } else {
            Vec::new()
        };
        let solidity_area = lanes.iter().map(|l| l.chord_dr).sum::<f64>(); // Σ b c dr = σ π R²
        PreparedBemt {
            airfoil: self.airfoil.prepare(),
            lift_slope: self.airfoil.lift_slope_per_rad,
            e,
            blocks,
            coarse_blocks,
            azimuths: n_a,
            spin: spin.sign(),
            tip_loss: self.tip_loss,
            inflow: self.inflow,
            passes: self.inflow_passes,
            vrs: self.vrs.clone(),
            young_vrs: self.young_vrs.clone(),
            re_exponent: self.reynolds_drag_exponent,
            re_lift_exponent: self.reynolds_lift_exponent,
            inv_re_ref: 1.0 / self.reynolds_reference,
            blade_area: solidity_area,
            start: {
                let a0 = self.airfoil.angle_of_attack_no_lift_deg.to_radians();
                let mut st = LinearStart { chord_75: interpolate(secs, 0.75).0 * r_tip, ..Default::default() };
                for l in &lanes {
                    let (w, beta) = (l.chord_dr, l.twist - a0);
                    st.w += w;
                    st.w_r += w * l.r;
                    st.w_r2 += w * l.r * l.r;
                    st.w_beta += w * beta;
                    st.w_beta_r2 += w * beta * l.r * l.r;
                }
                st
            },
        }
    }
}

/// Chord and twist at r/R = x, linear between sections (held beyond the ends).
pub(super) fn interpolate(secs: &[BladeSection], x: f64) -> (f64, f64) {
    let k = secs.partition_point(|s| s.r_over_radius < x).clamp(1, secs.len() - 1);
    let (a, b) = (secs[k - 1], secs[k]);
    let t = ((x - a.r_over_radius) / (b.r_over_radius - a.r_over_radius)).clamp(0.0, 1.0);
    (a.chord_over_radius + t * (b.chord_over_radius - a.chord_over_radius), a.twist_deg + t * (b.twist_deg - a.twist_deg))
}
