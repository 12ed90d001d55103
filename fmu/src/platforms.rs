//! The platforms the FMUs carry a binary for, and the cross builds that make them.
//!
//! The native build (`cargo build --release --lib`) gives `binaries/linux64` on this
//! machine's glibc. `--all-platforms` builds each entry of [`PLATFORMS`] with
//! `cargo build --release --lib --target TRIPLE`: Linux (x86-64 and AArch64) linked by zig
//! against glibc 2.17 symbol versions ([`Linker::Zig`], zig from PyPI's `ziglang`), Windows
//! by Debian's MinGW-w64 linker (the Rust target's default).

use std::path::{Path, PathBuf};
use std::process::Command;

/// How a platform's shared library is linked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Linker {
    /// The target's default linker (for windows-gnu: `x86_64-w64-mingw32-gcc`).
    Default,
    /// `zig cc -target TARGET` through `fmu/cross/zig-cc`.
    Zig(&'static str),
}

/// One platform of the archives.
#[derive(Clone, Copy, Debug)]
pub struct Platform {
    /// The folder under `binaries/` that importers look for.
    pub fmi_dir: &'static str,
    /// The Rust target triple.
    pub triple: &'static str,
    /// The shared library cargo writes, in `target/TRIPLE/release/`.
    pub cargo_file: &'static str,
    /// The extension of the binary inside the archive (`so`, `dll`).
    pub ext: &'static str,
    /// Linker used.
    pub linker: Linker,
    /// The link-time import library, if the platform has one (beside the library).
    pub import_lib: Option<&'static str>,
    /// A target directory of its own under `target/`, for a build whose linker setting
    /// would also reach the host's build scripts and proc-macros (a target triple equal to
    /// the host's): kept apart, the native build's artifacts stay valid.
    pub own_target_dir: Option<&'static str>,
}

impl Platform {
    /// The directory cargo writes this platform's library to.
    pub fn lib_dir(&self, target_dir: &Path) -> PathBuf {
        let base = match self.own_target_dir {
            Some(d) => target_dir.join(d),
            None => target_dir.to_path_buf(),
        };
        base.join(self.triple).join("release")
    }
}

/// Every platform `--all-platforms` builds, the native one's folder first.
pub const PLATFORMS: [Platform; 3] = [
    Platform {
        fmi_dir: "linux64",
        triple: "x86_64-unknown-linux-gnu",
        cargo_file: "libdbtd.so",
        ext: "so",
        linker: Linker::Zig("x86_64-linux-gnu.2.17"),
        import_lib: None,
        own_target_dir: Some("glibc-2.17"),
    },
    Platform {
        fmi_dir: "win64",
        triple: "x86_64-pc-windows-gnu",
        cargo_file: "dbtd.dll",
        ext: "dll",
        linker: Linker::Default,
        import_lib: Some("libdbtd.dll.a"),
        own_target_dir: None,
    },
    Platform {
        fmi_dir: "aarch64-linux",
        triple: "aarch64-unknown-linux-gnu",
        cargo_file: "libdbtd.so",
        ext: "so",
        linker: Linker::Zig("aarch64-linux-gnu.2.17"),
        import_lib: None,
        own_target_dir: None,
    },
];

/// The zig executable: `$DBTD_ZIG`, else the `ziglang` package of the project's venv, else
/// `zig` on the PATH.
fn find_zig(root: &Path) -> Result<PathBuf, String> {
    if let Some(z) = std::env::var_os("DBTD_ZIG").filter(|z| !z.is_empty()) {
        return Ok(PathBuf::from(z));
    }
    let python = root.join(".venv/bin/python");
    if python.is_file() {
        let out = Command::new(&python)
            .args([
                "-c",
                "import ziglang, os; print(os.path.join(os.path.dirname(ziglang.__file__), 'zig'))",
            ])
            .output()
            .map_err(|e| format!("{}: {e}", python.display()))?;
        let path = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
        if out.status.success() && path.is_file() {
            return Ok(path);
        }
    }
    let found = Command::new("zig").arg("version").output();
    if found.is_ok_and(|o| o.status.success()) {
        return Ok(PathBuf::from("zig"));
    }
    Err("no zig: install it with `.venv/bin/python -m pip install ziglang` (scripts/cross-check.sh \
         does), or set DBTD_ZIG"
        .into())
}

/// `cargo build` of the library the FMUs carry, without the command-line tool's
/// dependencies (`--no-default-features`), in the workspace at `root`.
pub fn lean_library_build(root: &Path) -> Command {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.args([
        "build",
        "--release",
        "--lib",
        "-p",
        "dbtd",
        "--no-default-features",
    ])
    .current_dir(root);
    cmd
}

/// Builds the library for `p`; returns the path of the shared library.
pub fn build(root: &Path, target_dir: &Path, p: &Platform) -> Result<PathBuf, String> {
    let mut cmd = lean_library_build(root);
    cmd.args(["--target", p.triple]);
    if let Some(d) = p.own_target_dir {
        cmd.env("CARGO_TARGET_DIR", target_dir.join(d));
    }
    if let Linker::Zig(zig_target) = p.linker {
        let var = format!(
            "CARGO_TARGET_{}_LINKER",
            p.triple.to_uppercase().replace('-', "_")
        );
        cmd.env(var, root.join("fmu/cross/zig-cc"))
            .env("DBTD_ZIG", find_zig(root)?)
            .env("DBTD_ZIG_TARGET", zig_target);
    }
    println!("building {} ({})", p.fmi_dir, p.triple);
    let status = cmd
        .status()
        .map_err(|e| format!("running cargo build --target {}: {e}", p.triple))?;
    if !status.success() {
        return Err(format!(
            "cargo build --release --lib --target {} failed ({status}); \
             `bash scripts/cross-check.sh --setup` installs the cross toolchains",
            p.triple
        ));
    }
    Ok(p.lib_dir(target_dir).join(p.cargo_file))
}
