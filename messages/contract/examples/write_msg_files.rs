//! Writes the ROS 2 `.msg` files of every bus type into `<dir>/msg/` (a `vtol_msgs` package
//! layout), for stock decoders (`rosbags`, `mcap-ros2-support`) and other-language clients.
//!
//! ```text
//! cargo run -p vtol-messages --example write_msg_files -- target/vtol_msgs
//! ```

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "vtol_msgs".to_string());
    let paths = vtol_messages::write_msg_files(std::path::Path::new(&dir)).expect("write .msg files");
    for p in paths {
        println!("{}", p.display());
    }
}
