//! The files the command-line tool reads (parameter files, run and sweep tables, their
//! records): regular files only, of a bounded size, so that a device or a pipe given by
//! mistake (`/dev/zero`, `/dev/full`) is refused rather than read without end.

use std::io::Read;
use std::path::Path;

/// Largest parameter file or record read, bytes (parameter files are a few kB).
pub const MAX_SMALL_FILE: u64 = 1 << 20;

/// Largest run or sweep table read, bytes (a 1000 s run sampled every 1 ms is about
/// 0.5 GB).
pub const MAX_TABLE: u64 = 4 << 30;

/// Why `path` cannot be read as a file the tool takes, if it cannot: it is not a regular
/// file, or it holds more than `limit` bytes. A missing file is left to the read itself.
pub fn check(path: &Path, limit: u64) -> Result<(), String> {
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(());
    };
    if !meta.is_file() {
        return Err(format!(
            "{} is not a regular file (a device or a pipe would be read without end)",
            path.display()
        ));
    }
    if meta.len() > limit {
        return Err(format!(
            "{} holds {} bytes, more than the {limit} this tool reads from such a file",
            path.display(),
            meta.len()
        ));
    }
    Ok(())
}

/// The text of the regular file `path`, at most `limit` bytes (see [`check`]).
pub fn read_text(path: &Path, limit: u64) -> Result<String, String> {
    check(path, limit)?;
    let cannot = |e: std::io::Error| format!("cannot read {}: {e}", path.display());
    let file = std::fs::File::open(path).map_err(cannot)?;
    let mut text = String::new();
    // (bounded even if the file grows while it is read)
    file.take(limit + 1)
        .read_to_string(&mut text)
        .map_err(cannot)?;
    if text.len() as u64 > limit {
        return Err(format!(
            "{} holds more than the {limit} bytes this tool reads from such a file",
            path.display()
        ));
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_are_refused_files_read_within_their_bound() {
        for dev in ["/dev/zero", "/dev/full", "/dev/null"] {
            if Path::new(dev).exists() {
                let e = read_text(Path::new(dev), 1 << 20).unwrap_err();
                assert!(e.contains("not a regular file"), "{e}");
            }
        }
        let dir = std::env::temp_dir().join(format!("dbtd-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.txt");
        std::fs::write(&f, "0123456789").unwrap();
        assert_eq!(read_text(&f, 10).unwrap(), "0123456789");
        assert!(read_text(&f, 9).unwrap_err().contains("more than the 9"));
        // A missing file is the read's own error.
        let e = read_text(&dir.join("missing.txt"), 10).unwrap_err();
        assert!(e.starts_with("cannot read"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
