//! The BEMT rotor as the aircraft file describes it (`type = "bemt"`): blade sections,
//! the analytic airfoil, element counts, the inflow law; and its validation.

use serde::{Deserialize, Serialize};

use crate::aero::airfoil::AnalyticAirfoil;
use crate::problems::Problems;
use crate::rotor::{vrs, vrs_young};

/// Elements per rotor at most (radial × azimuthal), so evaluation needs no allocation.
pub const MAX_ELEMENTS: usize = 1024;

/// One blade section.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BladeSection {
    /// Radius over tip radius.
    pub r_over_radius: f64,
    /// Chord over tip radius.
    pub chord_over_radius: f64,
    /// Blade angle (geometric twist plus built-in pitch) at zero collective, degrees.
    pub twist_deg: f64,
}

/// Which uniform-inflow law closes the momentum balance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BemtInflow {
    /// Glauert momentum theory with the engine's C¹ vortex-ring bridge ([`crate::rotor::inflow`]).
    #[default]
    Momentum,
    /// Johnson's vortex-ring-state model (NASA/TP-2005-213477), [`crate::rotor::vrs`]: heave
    /// unstable in the vortex-ring state (the paper's Figure 10).
    JohnsonVrs,
    /// Young's linear vortex-ring-state curve (RAE TR 78125, 1978), [`crate::rotor::vrs_young`]:
    /// axial flow, faded out with edgewise speed; no heave instability.
    YoungVrs,
    /// Pitt–Peters 3-state dynamic inflow: internal states of the simulation.
    PittPeters,
    /// Classical propeller BEMT: momentum balance per element (annulus sector),
    /// dT = 4πρ r dr/N · v √(V_xy² + (V_ax + v)²) with Prandtl's F on the blade loads; no
    /// uniform inflow. For propellers in near-axial flow (validation against UIUC data).
    Annulus,
}

/// Blade-element momentum theory rotor model (`type = "bemt"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BemtModel {
    /// Blade sections from root to tip, r/R strictly increasing within (0, 1].
    pub sections: Vec<BladeSection>,
    /// The blade airfoil (13 parameters).
    pub airfoil: AnalyticAirfoil,
    /// Number of radial segments.
    #[serde(default = "default_radial")]
    pub radial_elements: usize,
    /// Number of azimuthal positions (1 is enough in axial flow).
    #[serde(default = "default_azimuthal")]
    pub azimuthal_elements: usize,
    /// Hub (root cut-out) radius over R; defaults to the first section.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hub_r_over_radius: Option<f64>,
    /// Prandtl tip and hub loss (default on).
    #[serde(default = "yes")]
    pub tip_loss: bool,
    /// Inflow model.
    #[serde(default)]
    pub inflow: BemtInflow,
    /// Passes over every element per evaluation for uniform inflow, each a Newton step on
    /// the inflow after a start from linear aerodynamics and a coarse step (≥ 1; default 1;
    /// see the module doc for the accuracy).
    #[serde(default = "default_passes")]
    pub inflow_passes: usize,
    /// Johnson VRS parameters (defaults: the published ones).
    #[serde(default)]
    pub vrs: vrs::JohnsonVrs,
    /// Young VRS parameters (defaults: the published ones).
    #[serde(default)]
    pub young_vrs: vrs_young::YoungVrs,
    /// Reynolds scaling of the section drag, CD·(Re/Re_ref)^n with Re = ρUc/μ per element
    /// (the low-Reynolds correction of Drela's QPROP, whose default is n = −0.5); 0 (the
    /// default) turns it off.
    #[serde(default)]
    pub reynolds_drag_exponent: f64,
    /// Reynolds scaling of the section lift, CL·(Re/Re_ref)^m (m ≥ 0: lift falls at low
    /// Reynolds numbers); 0 (the default) turns it off. See the module doc, "Loads".
    #[serde(default)]
    pub reynolds_lift_exponent: f64,
    /// Re_ref of the drag and lift scalings.
    #[serde(default = "default_re_ref")]
    pub reynolds_reference: f64,
}

fn default_re_ref() -> f64 {
    1.0e5
}

fn default_radial() -> usize {
    10
}
fn default_azimuthal() -> usize {
    12
}
fn default_passes() -> usize {
    1
}
fn yes() -> bool {
    true
}

impl BemtModel {
    /// Records the out-of-range parameters under `key` in `p`.
    pub fn validate(&self, key: &str, p: &mut Problems) {
        if self.sections.len() < 2 {
            p.push(format!("{key}.sections"), "needs at least 2 sections (root and tip)");
        }
        let mut last = 0.0;
        for (i, s) in self.sections.iter().enumerate() {
            let k = format!("{key}.sections[{i}]");
            if p.finite(&format!("{k}.r_over_radius"), s.r_over_radius) && !(s.r_over_radius > last && s.r_over_radius <= 1.0 + 1e-9) {
                p.push(format!("{k}.r_over_radius"), format!("must increase strictly within (0, 1], got {} after {last}", s.r_over_radius));
            }
            last = s.r_over_radius;
            p.positive(&format!("{k}.chord_over_radius"), s.chord_over_radius);
            p.finite(&format!("{k}.twist_deg"), s.twist_deg);
        }
        self.airfoil.validate(&format!("{key}.airfoil"), p);
        let n = self.radial_elements * self.azimuthal_elements;
        if self.radial_elements == 0 || self.azimuthal_elements == 0 || n > MAX_ELEMENTS {
            p.push(
                format!("{key}.radial_elements"),
                format!(
                    "radial × azimuthal elements must be within 1…{MAX_ELEMENTS}, got {} × {}",
                    self.radial_elements, self.azimuthal_elements
                ),
            );
        }
        if self.inflow_passes == 0 || self.inflow_passes > 20 {
            p.push(format!("{key}.inflow_passes"), format!("must be within 1…20, got {}", self.inflow_passes));
        }
        if let (Some(h), Some(first)) = (self.hub_r_over_radius, self.sections.first()) {
            if p.finite(&format!("{key}.hub_r_over_radius"), h) && !(h >= first.r_over_radius - 1e-9 && h < 1.0) {
                p.push(
                    format!("{key}.hub_r_over_radius"),
                    format!("must be within [{}, 1) (the first section and the tip), got {h}", first.r_over_radius),
                );
            }
        }
        self.vrs.validate(&format!("{key}.vrs"), p);
        self.young_vrs.validate(&format!("{key}.young_vrs"), p);
        if p.finite(&format!("{key}.reynolds_drag_exponent"), self.reynolds_drag_exponent)
            && !(-1.0..=0.0).contains(&self.reynolds_drag_exponent)
        {
            p.push(format!("{key}.reynolds_drag_exponent"), format!("must be within [-1, 0], got {}", self.reynolds_drag_exponent));
        }
        if p.finite(&format!("{key}.reynolds_lift_exponent"), self.reynolds_lift_exponent)
            && !(0.0..=1.0).contains(&self.reynolds_lift_exponent)
        {
            p.push(format!("{key}.reynolds_lift_exponent"), format!("must be within [0, 1], got {}", self.reynolds_lift_exponent));
        }
        p.positive(&format!("{key}.reynolds_reference"), self.reynolds_reference);
    }
}
