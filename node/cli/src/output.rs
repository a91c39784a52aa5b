//! Where a command's files go: the directory the user names with `--output-dir`, or one under
//! `runs/` named after the command and its input, never silently the working directory.
//! A file the user names with its own flag goes exactly there.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// `--output-dir`, shared by the commands that write files by default.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct OutputDir {
    /// Directory for the files this command writes (default `runs/<command>/<input name>`).
    #[arg(long, value_name = "DIR")]
    pub output_dir: Option<PathBuf>,
}

impl OutputDir {
    /// The directory: the user's, or `runs/<command>/<stem of input>`.
    pub fn dir(&self, command: &str, input: &Path) -> PathBuf {
        self.output_dir.clone().unwrap_or_else(|| Path::new("runs").join(command).join(stem(input)))
    }

    /// `explicit` if the user named the file, else `name` in [`OutputDir::dir`]; the
    /// directory is created.
    pub fn file(&self, explicit: Option<&Path>, command: &str, input: &Path, name: &str) -> Result<PathBuf> {
        let path = match explicit {
            Some(p) => p.to_path_buf(),
            None => self.dir(command, input).join(name),
        };
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).with_context(|| format!("cannot create the directory {}", parent.display()))?;
        }
        Ok(path)
    }
}

/// Draws the PNG a flag names (`--plot`, `--bars`, ...), if it names one, and says where it went.
pub fn plot(png: &Option<PathBuf>, draw: impl FnOnce(&Path) -> Result<(), vtol_plot::PlotError>) -> Result<()> {
    if let Some(png) = png {
        draw(png)?;
        eprintln!("wrote {}", png.display());
    }
    Ok(())
}

/// The file name without its extension (`aircraft/lift_cruise.toml` → `lift_cruise`).
pub fn stem(path: &Path) -> String {
    path.file_stem().map_or_else(|| "input".into(), |s| s.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_go_under_runs_by_command_and_input_unless_named() {
        let o = OutputDir::default();
        assert_eq!(o.dir("trim", Path::new("aircraft/lift_cruise.toml")), Path::new("runs/trim/lift_cruise"));
        let o = OutputDir { output_dir: Some("/tmp/x".into()) };
        assert_eq!(o.dir("trim", Path::new("a.toml")), Path::new("/tmp/x"));
        let dir = std::env::temp_dir().join(format!("vtol-output-{}", std::process::id()));
        let o = OutputDir { output_dir: Some(dir.join("nested")) };
        let p = o.file(None, "simulate", Path::new("q.toml"), "history.csv").unwrap();
        assert_eq!(p, dir.join("nested/history.csv"));
        assert!(dir.join("nested").is_dir(), "the directory is created");
        let named = o.file(Some(Path::new("elsewhere.csv")), "simulate", Path::new("q.toml"), "history.csv").unwrap();
        assert_eq!(named, Path::new("elsewhere.csv"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
