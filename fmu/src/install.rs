//! The C API as others link it: `--install PREFIX` (header, library, pkg-config file) and
//! one release archive per platform with the same layout.

use crate::platforms::Platform;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The pkg-config file. `prefix` is a path, or `${pcfiledir}/../..` for a relocatable
/// archive; Windows programs link the import library `libdbtd.dll.a` with the same `-ldbtd`.
pub fn pkg_config(prefix: &str, windows: bool) -> String {
    let private = if windows { "" } else { "-lm -lpthread -ldl" };
    format!(
        "prefix={prefix}\n\
         libdir=${{prefix}}/lib\n\
         includedir=${{prefix}}/include\n\
         \n\
         Name: dbtd\n\
         Description: drill-bit time-delay dynamics: the stable C API of dbtd.h\n\
         Version: {}\n\
         Libs: -L${{libdir}} -ldbtd\n\
         Libs.private: {private}\n\
         Cflags: -I${{includedir}}\n",
        env!("CARGO_PKG_VERSION")
    )
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

fn read(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Installs the native library, the header and `lib/pkgconfig/dbtd.pc` under `prefix`.
pub fn install(root: &Path, library: &Path, prefix: &Path) -> Result<(), String> {
    let prefix = if prefix.is_absolute() {
        prefix.to_path_buf()
    } else {
        std::env::current_dir()
            .map_err(|e| e.to_string())?
            .join(prefix)
    };
    let lib = prefix.join("lib").join("libdbtd.so");
    write(&lib, &read(library)?)?;
    set_executable(&lib)?;
    let header = prefix.join("include").join("dbtd.h");
    write(&header, &read(&root.join("include/dbtd.h"))?)?;
    let pc = prefix.join("lib/pkgconfig/dbtd.pc");
    write(&pc, pkg_config(&prefix.to_string_lossy(), false).as_bytes())?;
    for p in [&lib, &header, &pc] {
        println!("installed {}", p.display());
    }
    Ok(())
}

fn set_executable(path: &Path) -> Result<(), String> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Writes `dbtd-VERSION-PLATFORM.zip` into `out`: `include/dbtd.h`, the library (`lib/` on
/// Linux; `bin/dbtd.dll` and `lib/libdbtd.dll.a` on Windows), `lib/pkgconfig/dbtd.pc`.
pub fn release_archive(
    root: &Path,
    platform: &Platform,
    library: &Path,
    out: &Path,
) -> Result<PathBuf, String> {
    use zip::write::SimpleFileOptions;
    let windows = platform.ext == "dll";
    let name = format!("dbtd-{}-{}", env!("CARGO_PKG_VERSION"), platform.fmi_dir);
    let path = out.join(format!("{name}.zip"));
    let mut files: Vec<(String, Vec<u8>, u32)> = vec![
        (
            "include/dbtd.h".into(),
            read(&root.join("include/dbtd.h"))?,
            0o644,
        ),
        (
            "lib/pkgconfig/dbtd.pc".into(),
            pkg_config("${pcfiledir}/../..", windows).into_bytes(),
            0o644,
        ),
    ];
    if windows {
        files.push(("bin/dbtd.dll".into(), read(library)?, 0o755));
        if let Some(imp) = platform.import_lib {
            let imp_path = library.with_file_name(imp);
            files.push((format!("lib/{imp}"), read(&imp_path)?, 0o644));
        }
    } else {
        files.push(("lib/libdbtd.so".into(), read(library)?, 0o755));
    }
    let file = std::fs::File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut z = zip::ZipWriter::new(file);
    for (entry, bytes, mode) in &files {
        let opts = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(*mode);
        z.start_file(format!("{name}/{entry}"), opts)
            .map_err(|e| format!("{entry}: {e}"))?;
        z.write_all(bytes).map_err(|e| format!("{entry}: {e}"))?;
    }
    z.finish().map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}
