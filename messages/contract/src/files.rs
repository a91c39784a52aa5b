//! Reading the text files a user names (aircraft, session, pilot script, node configuration):
//! only regular files, and only up to a size no description needs. A FIFO, a device or
//! `/dev/zero` given by mistake would otherwise block the reader for ever or fill memory.

use std::io::Read;
use std::path::Path;

/// Largest text file read: the biggest aircraft description here is under 100 kB.
pub const MAX_TEXT_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// The text of `path`, refusing non-regular files and files above [`MAX_TEXT_FILE_BYTES`]
/// (as `InvalidInput` I/O errors, so every reader reports them as it reports a missing file).
pub fn read_text(path: &Path) -> std::io::Result<String> {
    let invalid = |why: String| std::io::Error::new(std::io::ErrorKind::InvalidInput, why);
    use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
    // The type is checked on the opened file, not on the path, so that the file read is the
    // file checked. O_NONBLOCK: opening a FIFO for reading otherwise waits for a writer.
    let file = std::fs::OpenOptions::new().read(true).custom_flags(O_NONBLOCK).open(path)?;
    let ft = file.metadata()?.file_type();
    if !ft.is_file() {
        let kind = if ft.is_dir() {
            "directory"
        } else if ft.is_fifo() {
            "FIFO"
        } else if ft.is_socket() {
            "socket"
        } else if ft.is_char_device() || ft.is_block_device() {
            "device"
        } else {
            "special file"
        };
        return Err(invalid(format!("not a regular file (a {kind}): give the path of a TOML file")));
    }
    let mut bytes = Vec::new();
    // One byte more than allowed tells a file at the limit from a larger one (which may
    // still be growing: the metadata size is not trusted).
    file.take(MAX_TEXT_FILE_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_TEXT_FILE_BYTES {
        return Err(invalid(format!("larger than {MAX_TEXT_FILE_BYTES} bytes: not a description")));
    }
    String::from_utf8(bytes).map_err(|_| invalid("not UTF-8 text".into()))
}

/// `O_NONBLOCK` of Linux (x86-64 and AArch64); reads of a regular file ignore it.
const O_NONBLOCK: i32 = 0o4000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_files_are_read_and_others_refused_without_blocking() {
        let dir = std::env::temp_dir().join(format!("valid-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.toml");
        std::fs::write(&f, "x = 1\n").unwrap();
        assert_eq!(read_text(&f).unwrap(), "x = 1\n");
        let fifo = dir.join("fifo.toml");
        let _ = std::fs::remove_file(&fifo);
        let status = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(status.success());
        let e = read_text(&fifo).unwrap_err().to_string();
        assert!(e.contains("not a regular file (a FIFO)"), "{e}");
        assert!(read_text(&dir).unwrap_err().to_string().contains("directory"));
        assert!(read_text(Path::new("/dev/zero")).unwrap_err().to_string().contains("device"));
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert!(read_text(&f).unwrap_err().to_string().contains("not UTF-8"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
