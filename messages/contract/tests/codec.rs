//! CDR round trips (bit-exact, every type), `.msg` schema text, decode errors, validation.

use vtol_messages::cdr::{CdrReader, ENCAPSULATION_CDR_LE};
use vtol_messages::*;

/// xorshift64*: deterministic pseudo-random bits.
struct Bits(u64);
impl Bits {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}

/// A message of type M whose every byte (header aside) is random: every f64 gets arbitrary
/// bits, NaNs with payloads, infinities, subnormals and -0.0 included.
fn random_message<M: Message>(seed: u64) -> (M, Vec<u8>) {
    let len = M::default().encode_cdr().len();
    let mut bits = Bits(seed);
    let mut payload = ENCAPSULATION_CDR_LE.to_vec();
    while payload.len() < len {
        payload.extend_from_slice(&bits.next().to_le_bytes()[..(len - payload.len()).min(8)]);
    }
    let mut r = CdrReader::new(&payload).unwrap();
    let mut m = <M as Field>::decode(&mut r).unwrap();
    r.finish().unwrap();
    let h = m.header_mut();
    h.format_version = FORMAT_VERSION;
    h.type_id = M::KIND as u32;
    let payload = m.encode_cdr();
    (m, payload)
}

fn round_trip<M: Message>() {
    // The CDR body has exactly the size of the #[repr(C)] struct: same fields, same order,
    // no padding in either.
    let zero = M::default().encode_cdr();
    assert_eq!(zero.len() - 4, std::mem::size_of::<M>(), "{}", M::ROS_NAME);
    for seed in 1..=20u64 {
        let (m, bytes) = random_message::<M>(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let back = M::decode_cdr(&bytes).unwrap_or_else(|e| panic!("{}: {e}", M::ROS_NAME));
        assert!(back.bits_eq(&m), "{} seed {seed}: not bit-exact", M::ROS_NAME);
        assert_eq!(back.encode_cdr(), bytes, "{} seed {seed}", M::ROS_NAME);
        // The unencoded view that message authentication hashes is the same byte string.
        assert_eq!(m.with_cdr(|parts| parts.concat()), bytes, "{} seed {seed}: with_cdr", M::ROS_NAME);
    }
}

#[test]
fn every_type_round_trips_bit_exact() {
    round_trip::<EffectorCommand>();
    round_trip::<EffectorStatus>();
    round_trip::<PilotInput>();
    round_trip::<ControlDemand>();
    round_trip::<EffectorDemand>();
    round_trip::<AircraftState>();
    round_trip::<TrimPoint>();
    round_trip::<Loads>();
    round_trip::<Health>();
    round_trip::<SimControl>();
}

#[test]
fn nan_payloads_negative_zero_and_extremes_survive() {
    let specials = [
        f64::from_bits(0x7ff8_0000_dead_beef), // quiet NaN with payload
        f64::from_bits(0x7ff0_0000_0000_0001), // signalling NaN
        f64::from_bits(0xfff8_0000_0000_1234), // negative NaN with payload
        -0.0,
        0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MIN_POSITIVE / 4.0, // subnormal
        f64::MAX,
        f64::EPSILON,
    ];
    let mut m = AircraftState::default();
    m.header.format_version = FORMAT_VERSION;
    m.header.type_id = MessageKind::AircraftState as u32;
    m.header.time = -0.0;
    for (i, v) in m.position_ned.iter_mut().chain(m.velocity_ned.iter_mut()).chain(m.quaternion.iter_mut()).enumerate() {
        *v = specials[i % specials.len()];
    }
    let back = AircraftState::decode_cdr(&m.encode_cdr()).unwrap();
    assert!(back.bits_eq(&m));
    assert_eq!(back.position_ned[0].to_bits(), 0x7ff8_0000_dead_beef);
    assert_eq!(back.velocity_ned[0].to_bits(), (-0.0f64).to_bits());
    assert_eq!(back.header.time.to_bits(), (-0.0f64).to_bits());

    let mut c = EffectorCommand::default();
    c.header.format_version = FORMAT_VERSION;
    c.header.type_id = MessageKind::EffectorCommand as u32;
    c.effector_count = 64;
    for (i, v) in c.value.iter_mut().enumerate() {
        *v = specials[i % specials.len()];
    }
    let back = EffectorCommand::decode_cdr(&c.encode_cdr()).unwrap();
    for (a, b) in back.value.iter().zip(&c.value) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
}

#[test]
fn cdr_layout_is_plain_little_endian_xcdr1() {
    let mut m = PilotInput::default();
    m.header.format_version = FORMAT_VERSION;
    m.header.type_id = 3;
    m.header.sequence = 0x0102_0304_0506_0708;
    m.roll = 1.5;
    let b = m.encode_cdr();
    assert_eq!(&b[..4], &[0, 1, 0, 0]);
    assert_eq!(&b[4..8], &FORMAT_VERSION.to_le_bytes());
    assert_eq!(&b[8..12], &3u32.to_le_bytes());
    // sequence is the 4th u64 after two u32: body offset 8 + 3*8 = 32
    assert_eq!(&b[4 + 32..4 + 40], &0x0102_0304_0506_0708u64.to_le_bytes());
    // mode, buttons (u32) at 64, 68; roll at 72
    assert_eq!(&b[4 + 72..4 + 80], &1.5f64.to_le_bytes());
}

#[test]
fn decode_rejects_wrong_size_version_type_and_encapsulation() {
    let mut m = EffectorCommand::default();
    m.header.format_version = FORMAT_VERSION;
    m.header.type_id = MessageKind::EffectorCommand as u32;
    let good = m.encode_cdr();

    let truncated = &good[..good.len() - 8];
    let e = EffectorCommand::decode_cdr(truncated).unwrap_err();
    assert!(matches!(e, DecodeError::Truncated { .. }), "{e}");
    assert_eq!(e.reject_reason(), RejectReason::Malformed);

    let mut long = good.clone();
    long.extend_from_slice(&[0u8; 16]);
    let e = EffectorCommand::decode_cdr(&long).unwrap_err();
    assert!(matches!(e, DecodeError::TrailingBytes { extra: 16 }), "{e}");

    let mut v = good.clone();
    v[4] = 99;
    let e = EffectorCommand::decode_cdr(&v).unwrap_err();
    assert!(matches!(e, DecodeError::WrongVersion { found: 99, .. }), "{e}");
    assert_eq!(e.reject_reason(), RejectReason::WrongVersion);

    let state = {
        let mut s = AircraftState::default();
        s.header.format_version = FORMAT_VERSION;
        s.header.type_id = MessageKind::AircraftState as u32;
        s.encode_cdr()
    };
    let e = EffectorCommand::decode_cdr(&state).unwrap_err();
    assert!(matches!(e, DecodeError::WrongType { .. }), "{e}");
    assert_eq!(e.reject_reason(), RejectReason::WrongType);

    let mut be = good.clone();
    be[1] = 0; // CDR_BE
    assert!(matches!(EffectorCommand::decode_cdr(&be), Err(DecodeError::BadEncapsulation { .. })));
    assert!(matches!(EffectorCommand::decode_cdr(&[0, 1]), Err(DecodeError::NoEncapsulation { .. })));
}

#[test]
fn schema_text_for_every_type() {
    for kind in MessageKind::ALL {
        let text = kind.msg_text();
        assert!(text.contains("vtol_msgs/MessageHeader header\n"), "{kind:?}:\n{text}");
        let mcap = kind.mcap_schema_text();
        assert!(mcap.contains(&format!("{}\nMSG: vtol_msgs/MessageHeader\n", schema::MCAP_DEPENDENCY_SEPARATOR)));
        assert!(mcap.contains("uint64 publisher_epoch"));
        assert_eq!(mcap.matches("MSG: ").count(), 1, "{kind:?}");
        // Every non-comment line is "type name" with a ROS 2 field name, or a constant
        // "type NAME=value" of a primitive type with an upper-case name.
        for line in text.lines().filter(|l| !l.is_empty() && !l.starts_with('#')) {
            let (ty, name) = line.split_once(' ').unwrap();
            match name.split_once('=') {
                Some((constant, value)) => {
                    assert!(!ty.contains('[') && ty.starts_with("uint"), "{line}");
                    assert!(constant.chars().all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_'), "{line}");
                    assert!(value.parse::<u64>().is_ok(), "{line}");
                }
                None => {
                    assert!(!ty.is_empty() && name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'), "{line}")
                }
            }
        }
    }
    let s = AircraftState::msg_text();
    assert!(s.contains("# Attitude quaternion body to NED, scalar first [w, x, y, z].\nfloat64[4] quaternion\n"), "{s}");
    assert!(EffectorStatus::msg_text().contains("uint8[64] health\n"));
    assert!(EffectorCommand::msg_text().contains("float64[64] value\n"));
    assert_eq!(AircraftState::ros_full_name(), "vtol_msgs/msg/AircraftState");
}

/// The constants of a `.msg` text: (type, name, value), in order.
fn constants(text: &str) -> Vec<(String, String, u64)> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let (ty, rest) = l.split_once(' ')?;
            let (name, value) = rest.split_once('=')?;
            Some((ty.to_string(), name.to_string(), value.parse().unwrap()))
        })
        .collect()
}

/// The `.msg` files carry the code of every variant of every enumeration a field holds
/// (ROS 2 constants, `TYPE NAME=VALUE`), generated from the Rust enums: a client reads
/// `SET_WIND=8` instead of copying it from the source. Names are unique within a file (a
/// ROS 2 requirement), typed as their field's element type.
#[test]
fn msg_files_carry_every_enum_code_as_a_constant() {
    let has = |text: &str, ty: &str, name: &str, code: u64| constants(text).contains(&(ty.to_string(), name.to_string(), code));
    let header = <MessageHeader as MsgDefinition>::msg_text();
    for kind in MessageKind::ALL {
        let name = format!("KIND_{}", schema::screaming_snake(kind.ros_name()));
        assert!(has(&header, "uint32", &name, *kind as u64), "{name} in\n{header}");
    }
    assert!(header.contains("uint32 type_id\nuint32 KIND_EFFECTOR_COMMAND=1\n"), "{header}");
    let sim = SimControl::msg_text();
    for c in SimCommand::ALL {
        assert!(has(&sim, "uint32", &schema::screaming_snake(&format!("{c:?}")), c.code() as u64), "{c:?}");
    }
    assert!(has(&sim, "uint32", "SET_WIND", 8) && has(&sim, "uint32", "PACING_LOCKSTEP", 1) && has(&sim, "uint32", "STUCK", 2), "{sim}");
    let health = Health::msg_text();
    for s in ProcessState::ALL {
        assert!(has(&health, "uint32", &format!("STATE_{}", schema::screaming_snake(&format!("{s:?}"))), s.code() as u64), "{s:?}");
    }
    for f in FailsafeMode::ALL {
        assert!(has(&health, "uint32", &format!("FAILSAFE_{}", schema::screaming_snake(&format!("{f:?}"))), f.code() as u64), "{f:?}");
    }
    for r in RejectReason::ALL {
        assert!(has(&health, "uint64", &format!("REJECT_{}", r.name().to_uppercase()), r as u64), "{r:?}");
    }
    assert!(has(&health, "uint32", "KIND_AIRCRAFT_STATE", 6) && has(&health, "uint32", "STATE_WAITING", 6), "{health}");
    assert!(has(&EffectorStatus::msg_text(), "uint8", "FAILED", 1));
    assert!(has(&TrimPoint::msg_text(), "uint32", "REASON_GIVEN_STATE", 2));
    // Unique names per file, the dependency (the header) included: one MCAP schema each.
    for kind in MessageKind::ALL {
        let own = constants(&kind.msg_text());
        let names: std::collections::BTreeSet<_> = own.iter().map(|c| &c.1).collect();
        assert_eq!(names.len(), own.len(), "{kind:?}: a constant name twice");
        assert_eq!(constants(&kind.mcap_schema_text()).len(), own.len() + constants(&header).len(), "{kind:?}");
    }
    // And in the files written for a ROS 2 package.
    let files = msg_files();
    let sim_file = &files.iter().find(|(n, _)| n == "SimControl.msg").unwrap().1;
    assert!(sim_file.contains("uint32 command\n") && has(sim_file, "uint32", "INJECT_FAILURE", 6));
}

#[test]
fn msg_files_are_written() {
    let dir = std::env::temp_dir().join(format!("vtol-msg-files-{}", std::process::id()));
    let paths = write_msg_files(&dir).unwrap();
    assert_eq!(paths.len(), 11);
    let text = std::fs::read_to_string(dir.join("msg/Loads.msg")).unwrap();
    assert!(text.contains("float64[32] rotor_thrust"));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn valid<M: Message>() -> M {
    let mut m = M::default();
    let mut s = Stamper::new(1, 2, 3, 4);
    s.stamp(&mut m, 0, 0.0);
    m
}

#[test]
fn validation_rejects_by_reason() {
    let c: EffectorCommand = valid();
    assert_eq!(c.validate(), Ok(()));
    let mut bad = c;
    bad.value[3] = f64::NAN;
    assert_eq!(bad.validate(), Err(RejectReason::NonFinite));
    let mut bad = c;
    bad.value[63] = f64::INFINITY; // beyond the count still counts
    assert_eq!(bad.validate(), Err(RejectReason::NonFinite));
    let mut bad = c;
    bad.effector_count = 65;
    assert_eq!(bad.validate(), Err(RejectReason::CountAboveCapacity));
    let mut bad = c;
    bad.header.format_version = 7;
    assert_eq!(bad.validate(), Err(RejectReason::WrongVersion));
    let mut bad = c;
    bad.header.type_id = MessageKind::Loads as u32;
    assert_eq!(bad.validate(), Err(RejectReason::WrongType));

    let mut lim = c;
    lim.effector_count = 2;
    lim.value[0] = 100.0;
    lim.value[1] = 0.5;
    assert_eq!(lim.check_limits(&[0.0, -1.0], &[200.0, 1.0]), Ok(()));
    assert_eq!(lim.check_limits(&[0.0, -1.0], &[50.0, 1.0]), Err(RejectReason::OutOfLimits));
    assert_eq!(lim.check_limits(&[0.0], &[200.0]), Err(RejectReason::CountAboveCapacity));

    let mut s: EffectorStatus = valid();
    assert_eq!(s.validate(), Ok(()));
    s.health[5] = 3;
    assert_eq!(s.validate(), Err(RejectReason::InvalidCode));

    let mut st: AircraftState = valid();
    assert_eq!(st.validate(), Err(RejectReason::InvalidValue)); // zero quaternion
    st.quaternion = [1.0, 0.0, 0.0, 0.0];
    assert_eq!(st.validate(), Ok(()));

    let mut p: PilotInput = valid();
    assert_eq!(p.validate(), Ok(()));
    p.roll = 1.5;
    assert_eq!(p.validate(), Err(RejectReason::OutOfLimits));

    let mut sc: SimControl = valid();
    assert_eq!(sc.validate(), Err(RejectReason::InvalidCode)); // command 0
    sc.command = SimCommand::InjectFailure as u32;
    sc.failure = EffectorHealth::Stuck as u32;
    sc.effector_index = 3;
    assert_eq!(sc.validate(), Ok(()));
    sc.effector_index = 64;
    assert_eq!(sc.validate(), Err(RejectReason::CountAboveCapacity));

    let mut h: Health = valid();
    assert_eq!(h.validate(), Ok(()));
    h.count_rejection(RejectReason::OldSequence);
    assert_eq!(h.rejections(RejectReason::OldSequence), 1);
    h.input_count = 17;
    assert_eq!(h.validate(), Err(RejectReason::CountAboveCapacity));

    for (i, r) in RejectReason::ALL.iter().enumerate() {
        assert_eq!(*r as usize, i);
        assert_eq!(RejectReason::from_code(i as u32), Some(*r));
    }
}

#[test]
fn origin_and_sequence_checks() {
    let session = Session::new("origin").unwrap();
    let mut stamper = Stamper::new(session.id(), topics::publisher_id("fcs"), 10, 0xabc);
    let mut m = EffectorCommand::default();
    stamper.stamp(&mut m, 5, 0.005);
    assert_eq!(m.header.sequence, 0);
    assert_eq!(m.header.check_origin(MessageKind::EffectorCommand, session.id(), 0xabc), Ok(()));
    assert_eq!(m.header.check_origin(MessageKind::EffectorCommand, 1, 0xabc), Err(RejectReason::ForeignSession));
    assert_eq!(m.header.check_origin(MessageKind::EffectorCommand, session.id(), 0xabd), Err(RejectReason::ForeignAircraft));
    let mut p = PilotInput::default();
    p.header.session_id = session.id();
    assert_eq!(p.header.check_origin(MessageKind::PilotInput, session.id(), 0xabc), Ok(()));
    m.header.aircraft_hash = 0;
    assert_eq!(m.header.check_origin(MessageKind::EffectorCommand, session.id(), 0xabc), Err(RejectReason::ForeignAircraft));

    let mut gate = SequenceGate::new();
    let h = |epoch, seq| MessageHeader { publisher_id: 7, publisher_epoch: epoch, sequence: seq, ..MessageHeader::default() };
    assert_eq!(gate.accept(&h(10, 0)), Ok(()));
    assert_eq!(gate.accept(&h(10, 1)), Ok(()));
    assert_eq!(gate.accept(&h(10, 1)), Err(RejectReason::DuplicateSequence));
    assert_eq!(gate.accept(&h(10, 0)), Err(RejectReason::OldSequence));
    assert_eq!(gate.accept(&h(10, 5)), Ok(()));
    assert_eq!(gate.gaps(), 3);
    assert_eq!(gate.accept(&h(11, 0)), Ok(())); // restarted publisher
    assert_eq!(gate.accept(&h(10, 6)), Err(RejectReason::StaleEpoch));
    assert_eq!(fnv1a64(""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64("a"), 0xaf63_dc4c_8601_ec8c);
}

#[test]
fn topic_names() {
    let s = Session::new("s-1").unwrap();
    assert_eq!(topics::aircraft_state(&s).name(), "vtol/s-1/aircraft/state");
    assert_eq!(topics::effector_command(&s).name(), "vtol/s-1/effector/command");
    assert!(Session::new("a/b").is_err());
    assert!(Session::new("").is_err());
    assert!(Topic::<Health>::custom(&s, "bench/ping").is_ok());
    assert!(Topic::<Health>::custom(&s, "bad*").is_err());
    assert_eq!(topics::ALL.len(), 11);
}

#[test]
fn sequence_gate_memory_is_bounded_under_a_flood_of_publisher_ids() {
    let mut gate = SequenceGate::new();
    let h = |id, seq| MessageHeader { publisher_id: id, publisher_epoch: 1, sequence: seq, ..MessageHeader::default() };
    assert_eq!(gate.accept(&h(1, 0)), Ok(()));
    // 10,000 forged ids: all accepted as new publishers, but only the capacity is kept.
    for id in 1_000..11_000 {
        assert_eq!(gate.accept(&h(id, 0)), Ok(()));
        assert_eq!(gate.accept(&h(1, id)), Ok(()), "the live publisher keeps being heard");
    }
    assert!(gate.len() <= SEQUENCE_GATE_CAPACITY, "{} publishers kept", gate.len());
    // The live publisher, heard most recently, was never forgotten: its old sequence is
    // still rejected.
    assert_eq!(gate.accept(&h(1, 5)), Err(RejectReason::OldSequence));
}

#[test]
fn a_forged_sequence_of_2_pow_64_minus_1_does_not_lock_the_publisher_out() {
    let mut gate = SequenceGate::new();
    let h = |seq| MessageHeader { publisher_id: 7, publisher_epoch: 10, sequence: seq, ..MessageHeader::default() };
    let t0 = std::time::Instant::now();
    let now_ns = 1_000_000_000_000_000_000;
    assert_eq!(gate.accept_at(&h(0), t0, now_ns), Ok(()));
    // The forgery arrives 1 ms after the real message: refused, not recorded.
    let t1 = t0 + std::time::Duration::from_millis(1);
    assert_eq!(gate.accept_at(&h(u64::MAX), t1, now_ns), Err(RejectReason::OutOfLimits));
    for seq in 1..100 {
        assert_eq!(gate.accept_at(&h(seq), t1, now_ns), Ok(()), "the real publisher's sequence {seq}");
    }
    // A real gap that fits the time elapsed (10 s of lost messages at 1 kHz) is accepted.
    assert_eq!(gate.accept_at(&h(10_099), t1 + std::time::Duration::from_secs(10), now_ns), Ok(()));
    assert_eq!(gate.gaps(), 10_000 - 1);
}

#[test]
fn a_forged_epoch_of_2_pow_64_minus_1_does_not_lock_the_publisher_out() {
    let mut gate = SequenceGate::new();
    let now_ns = 1_000_000_000_000_000_000;
    let h = |epoch, seq| MessageHeader { publisher_id: 7, publisher_epoch: epoch, sequence: seq, ..MessageHeader::default() };
    let t = std::time::Instant::now();
    assert_eq!(gate.accept_at(&h(now_ns - 5, 0), t, now_ns), Ok(()));
    assert_eq!(gate.accept_at(&h(u64::MAX, 0), t, now_ns), Err(RejectReason::OutOfLimits));
    assert_eq!(gate.accept_at(&h(now_ns - 5, 1), t, now_ns), Ok(()), "the same epoch goes on");
    // A restart of the real publisher (a newer epoch, within the clock offset tolerated).
    assert_eq!(gate.accept_at(&h(now_ns + 1_000, 0), t, now_ns), Ok(()));
    assert_eq!(gate.accept_at(&h(now_ns - 5, 2), t, now_ns), Err(RejectReason::StaleEpoch));
    // Also refused as a first message: a forgery before the publisher is heard locks out nothing.
    let mut fresh = SequenceGate::new();
    assert_eq!(fresh.accept_at(&h(now_ns + MAX_EPOCH_AHEAD_NS + 1, 0), t, now_ns), Err(RejectReason::OutOfLimits));
    assert_eq!(fresh.accept_at(&h(now_ns, 0), t, now_ns), Ok(()));
}
