//! The contract as a ROS 2 package `vtol_msgs`: the `.msg` file of every type, in memory
//! or written to `msg/`.

use crate::header::layout::MessageHeader;
use crate::kind::MessageKind;
use crate::schema::MsgDefinition;

/// The `.msg` files of every type (`MessageHeader.msg` and the ten messages): (file name,
/// text). Field types refer to `vtol_msgs/MessageHeader`, as in a ROS 2 package `vtol_msgs`.
pub fn msg_files() -> Vec<(String, String)> {
    let mut files = vec![("MessageHeader.msg".to_string(), <MessageHeader as MsgDefinition>::msg_text())];
    for kind in MessageKind::ALL {
        files.push((format!("{}.msg", kind.ros_name()), kind.msg_text()));
    }
    files
}

/// Writes [`msg_files`] into `dir/msg/` (created if needed), the layout of a ROS 2 package;
/// returns the paths written.
pub fn write_msg_files(dir: &std::path::Path) -> std::io::Result<Vec<std::path::PathBuf>> {
    let msg_dir = dir.join("msg");
    std::fs::create_dir_all(&msg_dir)?;
    let mut written = Vec::new();
    for (name, text) in msg_files() {
        let path = msg_dir.join(name);
        std::fs::write(&path, text)?;
        written.push(path);
    }
    Ok(written)
}
