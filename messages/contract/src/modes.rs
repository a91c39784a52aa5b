//! The session's modes by name, one definition each for the wire, files and flags:
//! [`Pacing`] (DESIGN.md "Pacing"), [`TransportKind`] (DESIGN.md "Transports") and
//! [`Failsafe`], the node's policy when valid commands stop arriving. Files use serde, flags
//! clap's `ValueEnum`; `FromStr` (the same names) serves anything else that holds a name.

use crate::types::{FailsafeMode, Pacing};

/// The transport of a bus: the one definition, for session and node files (serde:
/// `iceoryx2`, `zenoh`, `in_process`) and flags (clap: `inprocess`); both spellings, and
/// `in-process`, are accepted everywhere ([`crate::modes`], which also reads and prints them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum TransportKind {
    /// iceoryx2: local, zero-copy shared memory.
    Iceoryx2,
    /// zenoh over TCP (across processes and machines).
    Zenoh,
    /// Every process a thread of one process (crossbeam channels).
    #[serde(alias = "inprocess", alias = "in-process")]
    #[value(name = "inprocess", alias = "in_process", alias = "in-process")]
    InProcess,
}

impl std::fmt::Display for TransportKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TransportKind::Iceoryx2 => "iceoryx2",
            TransportKind::Zenoh => "zenoh",
            TransportKind::InProcess => "in_process",
        })
    }
}

/// What the node commands when valid commands stop arriving (the active one travels in
/// `Health.failsafe` as a [`FailsafeMode`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
#[value(rename_all = "lowercase")]
pub enum Failsafe {
    /// Keep the last valid command.
    Hold,
    /// Every effector to its idle value (rotor speeds and thrust to their minimum, other
    /// effectors to their trim reference).
    Idle,
    /// The trim point's effector values.
    #[default]
    Trim,
}

impl Failsafe {
    /// The name in files and flags.
    pub fn name(self) -> &'static str {
        match self {
            Failsafe::Hold => "hold",
            Failsafe::Idle => "idle",
            Failsafe::Trim => "trim",
        }
    }

    /// The command this failsafe applies, given the last valid command (`held`), the idle
    /// values and the trim point's: the node's gate's choice, and the re-simulation's.
    pub fn values<'a>(self, held: &'a [f64], idle: &'a [f64], trim: &'a [f64]) -> &'a [f64] {
        match self {
            Failsafe::Hold => held,
            Failsafe::Idle => idle,
            Failsafe::Trim => trim,
        }
    }

    /// Its code in `Health.failsafe` while it applies.
    pub fn mode(self) -> FailsafeMode {
        match self {
            Failsafe::Hold => FailsafeMode::Hold,
            Failsafe::Idle => FailsafeMode::Idle,
            Failsafe::Trim => FailsafeMode::Trim,
        }
    }
}

impl Pacing {
    /// The name in files and flags.
    pub fn name(self) -> &'static str {
        match self {
            Pacing::Realtime => "realtime",
            Pacing::Lockstep => "lockstep",
            Pacing::Free => "free",
        }
    }
}

impl TransportKind {
    /// The name of its flags (`--transport inprocess`).
    pub fn name(self) -> &'static str {
        match self {
            TransportKind::Iceoryx2 => "iceoryx2",
            TransportKind::Zenoh => "zenoh",
            TransportKind::InProcess => "inprocess",
        }
    }
}

/// `FromStr` by the `ValueEnum` names and aliases, with an error that lists them.
macro_rules! from_value_enum {
    ($t:ty, $what:literal) => {
        impl std::str::FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                <$t as clap::ValueEnum>::from_str(s, false).map_err(|_| {
                    let names: Vec<String> = <$t as clap::ValueEnum>::value_variants()
                        .iter()
                        .filter_map(|v| clap::ValueEnum::to_possible_value(v).map(|p| p.get_name().to_string()))
                        .collect();
                    format!("unknown {} `{s}` ({})", $what, names.join(", "))
                })
            }
        }
    };
}

from_value_enum!(Pacing, "pacing");
from_value_enum!(TransportKind, "transport");
from_value_enum!(Failsafe, "failsafe");

impl std::fmt::Display for Pacing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::fmt::Display for Failsafe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Deserialize)]
    struct File {
        pacing: Pacing,
        transport: TransportKind,
        failsafe: Failsafe,
    }

    #[test]
    fn files_flags_and_names_agree() {
        let f: File = serde_json::from_str(r#"{"pacing":"lockstep","transport":"in_process","failsafe":"idle"}"#).unwrap();
        assert_eq!((f.pacing, f.transport, f.failsafe), (Pacing::Lockstep, TransportKind::InProcess, Failsafe::Idle));
        for t in [TransportKind::Iceoryx2, TransportKind::Zenoh, TransportKind::InProcess] {
            assert_eq!(t.name().parse::<TransportKind>(), Ok(t));
        }
        for s in ["inprocess", "in_process", "in-process"] {
            assert_eq!(s.parse::<TransportKind>(), Ok(TransportKind::InProcess), "{s}");
            let json = format!("\"{s}\"");
            assert_eq!(serde_json::from_str::<TransportKind>(&json).unwrap(), TransportKind::InProcess, "{s}");
        }
        for p in Pacing::ALL {
            assert_eq!(p.name().parse::<Pacing>(), Ok(*p));
            assert_eq!(serde_json::to_string(p).unwrap(), format!("\"{}\"", p.name()));
        }
        assert_eq!(Failsafe::Hold.mode(), FailsafeMode::Hold);
        assert_eq!("trim".parse::<Failsafe>(), Ok(Failsafe::Trim));
    }

    #[test]
    fn an_unknown_name_lists_the_known_ones() {
        assert_eq!("warp".parse::<Pacing>().unwrap_err(), "unknown pacing `warp` (realtime, lockstep, free)");
        assert_eq!("udp".parse::<TransportKind>().unwrap_err(), "unknown transport `udp` (iceoryx2, zenoh, inprocess)");
        assert_eq!("panic".parse::<Failsafe>().unwrap_err(), "unknown failsafe `panic` (hold, idle, trim)");
    }
}
