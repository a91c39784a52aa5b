//! Message authentication and authorization on the bus (docs/security.md).
//!
//! Every publisher holding [`Credentials`] sends beside each message a tag: HMAC-SHA256
//! (RFC 2104, FIPS 180-4) under its own key over the message's CDR encoding, truncated to
//! [`TAG_LEN`] bytes (RFC 2104 section 5 allows truncation to half the hash). The message
//! itself is unchanged, so recordings and the ROS 2 `.msg` files stay as they are. A
//! subscriber with credentials delivers a message only if its publisher (the header's
//! `publisher_id`) may publish on that topic ([`RejectReason::Unauthorized`]) and the tag
//! verifies under that publisher's key ([`RejectReason::Unauthenticated`]).
//!
//! Credentials are drawn per session by the launcher ([`SessionKeys`]): a random secret, one
//! key per process derived from it, and one file per process (mode 0600) with its own key,
//! the keys of the publishers it may hear and, per topic, who may publish there. A process
//! finds its file through [`CREDENTIALS_DIR_ENV`] (`<dir>/<process>.json`) or
//! [`CREDENTIALS_ENV`] (the file itself); without either, the bus is open (tests, benchmarks).
//!
//! Replay ([`REPLAY`]) republishes recorded messages with their recorded headers, so their
//! `publisher_id` names the recorded publisher, whose key the replay must not hold. Instead
//! the session's consumers accept, on the topics of [`replayed_topics`], a message of an
//! allowed publisher signed either with that publisher's key or with the session's replay
//! key; never on the node's inputs (`effector/command`, `control/sim`), so that a replay
//! cannot fly the aircraft of a live session.

use std::collections::{BTreeMap, HashMap};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use hmac::{Hmac, Mac};
use serde::{Deserialize, Serialize};
use sha2::Sha256;

use vtol_messages::topics::{publisher_id, Session};
use vtol_messages::RejectReason;

/// Bytes of a tag (HMAC-SHA256 truncated).
pub const TAG_LEN: usize = 16;
/// A message's tag; all zeros means "no tag" (where the transport has a fixed slot).
pub type Tag = [u8; TAG_LEN];
/// Bytes of a key.
pub const KEY_LEN: usize = 32;
/// Environment variable naming a credentials file.
pub const CREDENTIALS_ENV: &str = "VTOL_CREDENTIALS";
/// Environment variable naming a directory of credentials files, one per process
/// (`<process>.json`): the launcher sets it once for all its children.
pub const CREDENTIALS_DIR_ENV: &str = "VTOL_CREDENTIALS_DIR";
/// Version of the credentials file format.
pub const CREDENTIALS_FORMAT: u32 = 1;
/// Name of the credential for tools outside the session (scripts, a Python client): it may
/// send `SimControl` and nothing else.
pub const OPERATOR: &str = "operator";
/// Name of the credential of a replay process (`vtol replay`): its key stands in for the
/// recorded publishers' on the [`replayed_topics`].
pub const REPLAY: &str = "replay";

type HmacSha256 = Hmac<Sha256>;

/// Why credentials could not be read, written or used.
#[derive(Debug, thiserror::Error)]
pub enum CredentialsError {
    /// The file could not be read or written.
    #[error("credentials file {path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a credentials file of this format.
    #[error("credentials file {path}: {what}")]
    Invalid {
        /// File.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// The file belongs to another session or process than the one connecting.
    #[error("credentials file {path} is for {file_session}/{file_process}, not {session}/{process}")]
    Mismatch {
        /// File.
        path: PathBuf,
        /// Session and process in the file.
        file_session: String,
        /// Process in the file.
        file_process: String,
        /// Session connecting.
        session: String,
        /// Process connecting.
        process: String,
    },
    /// No random bytes from the operating system.
    #[error("cannot draw a random session secret from /dev/urandom: {0}")]
    Random(std::io::Error),
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(text: &str) -> Option<Vec<u8>> {
    if !text.len().is_multiple_of(2) || !text.is_ascii() {
        return None;
    }
    (0..text.len()).step_by(2).map(|i| u8::from_str_radix(&text[i..i + 2], 16).ok()).collect()
}

/// The credentials file, JSON so that any client reads it with its standard library.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CredentialsFile {
    format: u32,
    session: String,
    process: String,
    /// This process's key (hex): it signs what the process publishes.
    key: String,
    /// Keys (hex) of the publishers this process may hear, by process name.
    #[serde(default)]
    keys: BTreeMap<String, String>,
    /// Per topic suffix (`effector/command`), the processes allowed to publish there.
    #[serde(default)]
    topics: BTreeMap<String, Vec<String>>,
    /// Who may publish on a topic not listed in `topics` (tests' and benchmarks' own topics).
    #[serde(default)]
    other_topics: Vec<String>,
    /// Topic suffixes on which the key of [`REPLAY`] (in `keys`) stands in for the allowed
    /// publishers' keys.
    #[serde(default)]
    replayed: Vec<String>,
}

/// One process's credentials: its signing key and what it accepts from whom.
#[derive(Clone)]
pub struct Credentials {
    session: String,
    process: String,
    key: [u8; KEY_LEN],
    keys: HashMap<String, [u8; KEY_LEN]>,
    topics: BTreeMap<String, Vec<String>>,
    other_topics: Vec<String>,
    replayed: Vec<String>,
}

impl std::fmt::Debug for Credentials {
    /// Never prints a key.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Credentials").field("session", &self.session).field("process", &self.process).finish()
    }
}

impl Credentials {
    /// Reads a credentials file.
    pub fn load(path: &Path) -> Result<Self, CredentialsError> {
        let io = |source| CredentialsError::Io { path: path.to_path_buf(), source };
        let invalid = |what: String| CredentialsError::Invalid { path: path.to_path_buf(), what };
        let mut text = String::new();
        // Bounded: a credentials file is a few kB; a FIFO or a huge file is refused.
        std::fs::File::open(path).map_err(io)?.take(1 << 20).read_to_string(&mut text).map_err(io)?;
        let file: CredentialsFile = serde_json::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        if file.format != CREDENTIALS_FORMAT {
            return Err(invalid(format!("format {} (this build reads {CREDENTIALS_FORMAT})", file.format)));
        }
        let key = |name: &str, text: &str| -> Result<[u8; KEY_LEN], CredentialsError> {
            unhex(text)
                .and_then(|v| <[u8; KEY_LEN]>::try_from(v).ok())
                .ok_or_else(|| invalid(format!("key of {name:?} is not {KEY_LEN} bytes of hex")))
        };
        let mut keys = HashMap::new();
        for (name, k) in &file.keys {
            keys.insert(name.clone(), key(name, k)?);
        }
        Ok(Credentials {
            key: key(&file.process, &file.key)?,
            session: file.session,
            process: file.process,
            keys,
            topics: file.topics,
            other_topics: file.other_topics,
            replayed: file.replayed,
        })
    }

    /// The credentials of `process` in `session` from the environment ([`CREDENTIALS_ENV`],
    /// else [`CREDENTIALS_DIR_ENV`]), `None` when neither is set. A file for another
    /// session or process is an error, not a silent open bus.
    pub fn from_env(session: &Session, process: &str) -> Result<Option<Self>, CredentialsError> {
        let path = match (std::env::var_os(CREDENTIALS_ENV), std::env::var_os(CREDENTIALS_DIR_ENV)) {
            (Some(file), _) => PathBuf::from(file),
            (None, Some(dir)) => Path::new(&dir).join(format!("{process}.json")),
            (None, None) => return Ok(None),
        };
        let c = Self::load(&path)?;
        if c.session != session.name() || c.process != process {
            return Err(CredentialsError::Mismatch {
                path,
                file_session: c.session,
                file_process: c.process,
                session: session.name().to_string(),
                process: process.to_string(),
            });
        }
        Ok(Some(c))
    }

    /// The process these credentials are for.
    pub fn process(&self) -> &str {
        &self.process
    }

    /// The session these credentials are for.
    pub fn session(&self) -> &str {
        &self.session
    }

    /// The signer of this process's messages.
    pub fn signer(&self) -> Signer {
        Signer(keyed(&self.key))
    }

    /// The verifier of topic `suffix` (the part after `vtol/<session>/`): the allowed
    /// publishers whose keys this process holds, and the replay's key where it stands in.
    pub fn verifier(&self, suffix: &str) -> Verifier {
        let allowed = self.topics.get(suffix).unwrap_or(&self.other_topics);
        let keys = allowed.iter().filter_map(|name| self.keys.get(name).map(|k| (publisher_id(name), keyed(k)))).collect();
        let replay = self.replayed.iter().any(|t| t == suffix).then(|| self.keys.get(REPLAY).map(keyed)).flatten();
        Verifier { keys, replay }
    }
}

fn keyed(key: &[u8; KEY_LEN]) -> HmacSha256 {
    // HMAC accepts keys of any length: this cannot fail.
    <HmacSha256 as Mac>::new_from_slice(key).unwrap_or_else(|_| unreachable!("HMAC takes any key length"))
}

/// Signs messages with one key (the HMAC state after the key, cloned per message).
#[derive(Clone)]
pub struct Signer(HmacSha256);

impl Signer {
    /// The tag of `bytes` (a message's CDR encoding).
    pub fn tag(&self, bytes: &[u8]) -> Tag {
        self.tag_parts(&[bytes])
    }

    /// The tag of the concatenation of `parts` (a message's CDR encoding in pieces, as
    /// `Message::with_cdr` gives it without encoding).
    pub fn tag_parts(&self, parts: &[&[u8]]) -> Tag {
        let mut mac = self.0.clone();
        for part in parts {
            mac.update(part);
        }
        let full = mac.finalize().into_bytes();
        let mut tag = [0; TAG_LEN];
        tag.copy_from_slice(&full[..TAG_LEN]);
        tag
    }
}

/// Checks the messages of one topic: publisher allowed, tag valid.
#[derive(Clone)]
pub struct Verifier {
    keys: HashMap<u64, HmacSha256>,
    /// The replay's key, where it stands in for the publishers' ([`replayed_topics`]).
    replay: Option<HmacSha256>,
}

impl Verifier {
    /// Checks that `publisher_id` may publish here and that `tag` is its tag of `bytes`.
    pub fn check(&self, publisher_id: u64, bytes: &[u8], tag: Option<&[u8]>) -> Result<(), RejectReason> {
        self.check_parts(publisher_id, &[bytes], tag)
    }

    /// [`Verifier::check`] of the concatenation of `parts`.
    pub fn check_parts(&self, publisher_id: u64, parts: &[&[u8]], tag: Option<&[u8]>) -> Result<(), RejectReason> {
        let Some(mac) = self.keys.get(&publisher_id) else {
            return Err(RejectReason::Unauthorized);
        };
        let Some(tag) = tag.filter(|t| t.len() == TAG_LEN) else {
            return Err(RejectReason::Unauthenticated);
        };
        // Constant-time comparison (the `hmac` crate's `verify_truncated_left`).
        let verifies = |mac: &HmacSha256| {
            let mut mac = mac.clone();
            for part in parts {
                mac.update(part);
            }
            mac.verify_truncated_left(tag).is_ok()
        };
        if verifies(mac) || self.replay.as_ref().is_some_and(verifies) {
            Ok(())
        } else {
            Err(RejectReason::Unauthenticated)
        }
    }
}

/// Who may publish on each standard topic of a session: the data flow of DESIGN.md.
/// `processes` are the session's processes; `pilot` and `monitor` (the launcher) and the
/// [`OPERATOR`] may send `SimControl`; every process its own `Health`.
pub fn session_plan(processes: &[&str]) -> BTreeMap<String, Vec<String>> {
    use vtol_messages::topics as t;
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut plan = BTreeMap::new();
    // The cockpit page pilots in the pilot bridge's place (`[pilot] input = "cockpit"`).
    plan.insert(t::PILOT_INPUT.into(), names(&["pilot", "cockpit"]));
    plan.insert(t::CONTROL_DEMAND.into(), names(&["fcs"]));
    plan.insert(t::EFFECTOR_DEMAND.into(), names(&["allocation"]));
    plan.insert(t::EFFECTOR_COMMAND.into(), names(&["actuators"]));
    plan.insert(t::EFFECTOR_STATUS.into(), names(&["actuators", "node"]));
    for topic in [t::AIRCRAFT_STATE, t::TRIM_POINT, t::LOADS] {
        plan.insert(topic.into(), names(&["node"]));
    }
    plan.insert(t::HEALTH.into(), processes.iter().map(|s| s.to_string()).collect());
    plan.insert(t::SIM_CONTROL.into(), names(&["pilot", "monitor", OPERATOR]));
    plan.insert(t::SIM_CONTROL_ACK.into(), names(&["node", "actuators", "fcs"]));
    plan
}

/// The topics a replay republishes for a session's consumers with its own key
/// ([`REPLAY`]): every standard topic but the node's inputs, the effector commands and the
/// SimControl requests, whose replay into a live session would drive its aircraft.
pub fn replayed_topics() -> Vec<String> {
    use vtol_messages::topics as t;
    t::ALL.iter().map(|(suffix, _)| *suffix).filter(|s| ![t::EFFECTOR_COMMAND, t::SIM_CONTROL].contains(s)).map(String::from).collect()
}

/// A session's credentials as the launcher draws them: a random secret and one key per
/// process, `HMAC(secret, "vtol process key/" + name)`.
pub struct SessionKeys {
    session: String,
    secret: [u8; KEY_LEN],
}

impl SessionKeys {
    /// Fresh keys for `session`, from the operating system's random source.
    pub fn generate(session: &Session) -> Result<Self, CredentialsError> {
        let mut secret = [0; KEY_LEN];
        std::fs::File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut secret)).map_err(CredentialsError::Random)?;
        Ok(SessionKeys { session: session.name().to_string(), secret })
    }

    /// The key of `process`.
    pub fn key(&self, process: &str) -> [u8; KEY_LEN] {
        let mut mac = keyed(&self.secret);
        mac.update(b"vtol process key/");
        mac.update(process.as_bytes());
        mac.finalize().into_bytes().into()
    }

    /// Writes `<dir>/<name>.json` (mode 0600) for every process of `processes` (the
    /// publishers of [`session_plan`] and the subscribers), and the [`OPERATOR`]'s and the
    /// [`REPLAY`]'s, whose files hold only their own key. Returns the operator's file.
    pub fn write_files(&self, dir: &Path, processes: &[&str]) -> Result<PathBuf, CredentialsError> {
        let plan = session_plan(processes);
        let mut publishers: Vec<&str> = processes.to_vec();
        publishers.extend(plan.values().flatten().map(String::as_str));
        publishers.push(REPLAY);
        publishers.sort_unstable();
        publishers.dedup();
        let keys: BTreeMap<String, String> = publishers.iter().map(|p| (p.to_string(), hex(&self.key(p)))).collect();
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| CredentialsError::Io { path, source }
        };
        // Owner only: the directory names the session's processes and holds their keys.
        {
            use std::os::unix::fs::DirBuilderExt;
            std::fs::DirBuilder::new().recursive(true).mode(0o700).create(dir).map_err(io(dir))?;
        }
        let write = |process: &str, file: CredentialsFile| -> Result<PathBuf, CredentialsError> {
            let path = dir.join(format!("{process}.json"));
            let text = serde_json::to_string_pretty(&file).unwrap_or_default();
            let _ = std::fs::remove_file(&path);
            let mut f = {
                use std::os::unix::fs::OpenOptionsExt;
                std::fs::OpenOptions::new().write(true).create_new(true).mode(0o600).open(&path).map_err(io(&path))?
            };
            f.write_all(text.as_bytes()).map_err(io(&path))?;
            Ok(path)
        };
        let file = |process: &str, keys: BTreeMap<String, String>, topics, other_topics, replayed| CredentialsFile {
            format: CREDENTIALS_FORMAT,
            session: self.session.clone(),
            process: process.to_string(),
            key: hex(&self.key(process)),
            keys,
            topics,
            other_topics,
            replayed,
        };
        let members: Vec<String> = processes.iter().map(|s| s.to_string()).collect();
        for p in processes {
            write(p, file(p, keys.clone(), plan.clone(), members.clone(), replayed_topics()))?;
        }
        write(REPLAY, file(REPLAY, BTreeMap::new(), BTreeMap::new(), Vec::new(), Vec::new()))?;
        write(OPERATOR, file(OPERATOR, BTreeMap::new(), BTreeMap::new(), Vec::new(), Vec::new()))
    }
}

/// What a launcher does before it starts a session's processes: draws the session's keys,
/// writes every process's credentials file (and the operator's) into `dir` (owner only),
/// and points this process's environment at that directory ([`CREDENTIALS_DIR_ENV`]; a
/// [`CREDENTIALS_ENV`] inherited from the shell is removed), so that the children it starts
/// and its own threads find their files. Call it before starting any thread that reads the
/// environment. Returns the operator's file, for tools outside the session.
pub fn issue_session_credentials(session: &Session, dir: &Path, processes: &[&str]) -> Result<PathBuf, CredentialsError> {
    let operator = SessionKeys::generate(session)?.write_files(dir, processes)?;
    std::env::remove_var(CREDENTIALS_ENV);
    std::env::set_var(CREDENTIALS_DIR_ENV, dir);
    Ok(operator)
}

/// The suffix of `topic` within `session` (`vtol/<session>/<suffix>`).
pub fn topic_suffix<'a>(session: &Session, topic: &'a str) -> &'a str {
    topic
        .strip_prefix(vtol_messages::topics::ROOT)
        .and_then(|t| t.strip_prefix('/'))
        .and_then(|t| t.strip_prefix(session.name()))
        .and_then(|t| t.strip_prefix('/'))
        .unwrap_or(topic)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hmac_sha256_matches_rfc_4231_case_2() {
        // RFC 4231 test case 2: key "Jefe", data "what do ya want for nothing?".
        let mac = Signer(<HmacSha256 as Mac>::new_from_slice(b"Jefe").unwrap());
        assert_eq!(hex(&mac.tag(b"what do ya want for nothing?")), "5bdcc146bf60754e6a042426089575c7");
    }

    #[test]
    fn files_round_trip_and_enforce_the_plan() {
        let session = Session::new("auth-unit").unwrap();
        let dir = std::env::temp_dir().join(format!("auth-unit-{}", std::process::id()));
        let keys = SessionKeys::generate(&session).unwrap();
        let op = keys.write_files(&dir, &["node", "actuators", "fcs"]).unwrap();
        use std::os::unix::fs::PermissionsExt;
        assert_eq!(std::fs::metadata(&op).unwrap().permissions().mode() & 0o777, 0o600);
        let node = Credentials::load(&dir.join("node.json")).unwrap();
        let actuators = Credentials::load(&dir.join("actuators.json")).unwrap();
        let fcs = Credentials::load(&dir.join("fcs.json")).unwrap();
        let operator = Credentials::load(&op).unwrap();
        let commands = node.verifier(vtol_messages::topics::EFFECTOR_COMMAND);
        let bytes = b"some cdr";
        let id = publisher_id;
        assert_eq!(commands.check(id("actuators"), bytes, Some(&actuators.signer().tag(bytes))), Ok(()));
        // The fcs signs with its own key: it cannot pass for the actuators.
        assert_eq!(commands.check(id("actuators"), bytes, Some(&fcs.signer().tag(bytes))), Err(RejectReason::Unauthenticated));
        assert_eq!(commands.check(id("fcs"), bytes, Some(&fcs.signer().tag(bytes))), Err(RejectReason::Unauthorized));
        assert_eq!(commands.check(id("actuators"), bytes, None), Err(RejectReason::Unauthenticated));
        assert_eq!(commands.check(id("actuators"), b"other", Some(&actuators.signer().tag(bytes))), Err(RejectReason::Unauthenticated));
        let sim = node.verifier(vtol_messages::topics::SIM_CONTROL);
        assert_eq!(sim.check(id(OPERATOR), bytes, Some(&operator.signer().tag(bytes))), Ok(()));
        assert_eq!(operator.keys.len(), 0, "the operator's file holds no other key");
        // The replay's key stands in for the recorded publisher on a replayed topic, not on
        // the node's inputs, and not for a publisher the topic does not allow.
        let replay = Credentials::load(&dir.join("replay.json")).unwrap();
        assert_eq!(replay.keys.len(), 0, "the replay's file holds no other key");
        let states = fcs.verifier(vtol_messages::topics::AIRCRAFT_STATE);
        assert_eq!(states.check(id("node"), bytes, Some(&replay.signer().tag(bytes))), Ok(()));
        assert_eq!(states.check(id("fcs"), bytes, Some(&replay.signer().tag(bytes))), Err(RejectReason::Unauthorized));
        assert_eq!(states.check(id("node"), bytes, Some(&operator.signer().tag(bytes))), Err(RejectReason::Unauthenticated));
        assert_eq!(commands.check(id("actuators"), bytes, Some(&replay.signer().tag(bytes))), Err(RejectReason::Unauthenticated));
        assert_eq!(sim.check(id(OPERATOR), bytes, Some(&replay.signer().tag(bytes))), Err(RejectReason::Unauthenticated));
        // Another session's keys do not verify.
        let other = SessionKeys::generate(&session).unwrap();
        assert_ne!(other.key("node"), keys.key("node"));
        std::fs::write(dir.join("bad.json"), "{\"format\": 1}").unwrap();
        let e = Credentials::load(&dir.join("bad.json")).unwrap_err().to_string();
        assert!(e.contains("bad.json") && e.contains("missing field"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
