//! Transport configuration as files give it (JSON/TOML through serde).

use vtol_bus::{Iceoryx2Config, InProcessConfig, TransportConfig, TransportKind};

#[test]
fn transport_config_deserializes() {
    let c: TransportConfig =
        serde_json::from_str(r#"{"kind":"zenoh","listen":["tcp/127.0.0.1:7501"],"connect":["tcp/127.0.0.1:7500"]}"#).unwrap();
    assert_eq!(c.kind(), TransportKind::Zenoh);
    let c: TransportConfig = serde_json::from_str(r#"{"kind":"iceoryx2"}"#).unwrap();
    assert_eq!(c, TransportConfig::Iceoryx2(Iceoryx2Config::default()));
    let c: TransportConfig = serde_json::from_str(r#"{"kind":"in_process","queue_depth":8}"#).unwrap();
    assert_eq!(c, TransportConfig::InProcess(InProcessConfig { queue_depth: 8 }));
    assert!(serde_json::from_str::<TransportConfig>(r#"{"kind":"zenoh","lisen":[]}"#).is_err());
}
