//! The name of every entry of the state vector, for messages and outputs: the rigid body,
//! the actuator states, the element states (dynamic inflow).

use crate::model::Aircraft;
use crate::state::{ACTUATORS, RIGID_STATES};

/// Name of state `i` of `ac` (for messages and tables): `north_m` … `r_rad_s`, then the
/// actuator states (``actuator `<effector>` ``) and the element state names.
pub fn state_name(ac: &Aircraft, i: usize) -> String {
    const RIGID: [&str; RIGID_STATES] =
        ["north_m", "east_m", "down_m", "u_m_s", "v_m_s", "w_m_s", "qw", "qx", "qy", "qz", "p_rad_s", "q_rad_s", "r_rad_s"];
    let start = ac.element_state_start();
    if i >= start && i < ac.n_states() {
        return ac.element_state_names().get(i - start).cloned().unwrap_or_else(|| format!("state_{i}"));
    }
    match RIGID.get(i) {
        Some(n) => (*n).to_string(),
        None => ac.effectors.get(i - ACTUATORS).map_or_else(|| format!("state_{i}"), |e| format!("actuator `{}`", e.name)),
    }
}
