//! `vtol schema`: the JSON schema of the aircraft file format, or (`--msg DIR`) the ROS 2
//! `.msg` files of the bus messages for stock decoders and other-language clients.

use std::path::PathBuf;

use anyhow::{Context, Result};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Write the schema to this file instead of standard output.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Accepted for uniformity: the schema is JSON already.
    #[arg(long)]
    pub json: bool,
    /// Write the `.msg` files of every bus message into `DIR/msg/` (a `vtol_msgs` package
    /// layout, what `rosbags` and `mcap-ros2-support` read) instead.
    #[arg(long, value_name = "DIR", conflicts_with = "output")]
    pub msg: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<()> {
    if let Some(dir) = &args.msg {
        let paths = vtol_messages::write_msg_files(dir).with_context(|| format!("cannot write the .msg files into {}", dir.display()))?;
        for p in paths {
            println!("{}", p.display());
        }
        return Ok(());
    }
    let s = vtol_dynamics::description::json_schema_text();
    match &args.output {
        Some(path) => {
            std::fs::write(path, &s).with_context(|| format!("cannot write {}", path.display()))?;
            eprintln!("wrote the aircraft file schema to {}", path.display());
        }
        None => print!("{s}"),
    }
    Ok(())
}
