//! Packages the FMU: builds the `hydraulic-damper` cdylib (release) for one or more platforms,
//! renders modelDescription.xml and documentation/index.html from the variable table (the
//! models and their documentation texts are handed to `modelDescription` in `models.rs`), and zips
//! `target/fmu/HydraulicDamper.fmu`:
//!
//! ```text
//! modelDescription.xml
//! binaries/linux64/HydraulicDamper.so        (the host build by default; glibc 2.17 with --release-platforms)
//! binaries/win64/HydraulicDamper.dll         (with x86_64-windows)
//! binaries/darwin64/HydraulicDamper.dylib    (universal x86_64 + arm64, with both darwin platforms)
//! documentation/index.html
//! ```
//!
//! Usage: `cargo run -p build-fmu --release [-- --features LIST --out PATH --platforms A,B
//! --release-platforms --binaries-dir DIR]`. Without `--platforms` only the host is built (the
//! fast default). The platform table is in `platforms.rs`; the cross builds need the tools that
//! `scripts/release.sh` installs. Every binary built is also copied to
//! `<binaries-dir>/<FMI 3.0 platform>/HydraulicDamper.<ext>` (default `target/platforms`), so
//! binaries that have no FMI 2.0 folder (aarch64 Linux) are kept for the FMI 3.0 FMU and tests.
//!
//! It also writes, with the same binaries, the FMI 3.0 FMU `<out stem>-fmi3.fmu`
//! (`binaries/<FMI 3.0 platform>/HydraulicDamper.<ext>` for every platform built).
//!
//! Without `--features` it then builds the second model, the quarter-car body (crate
//! `quarter-car-body`, `vehicle-fmu/`), for the same platforms into
//! `<out dir>/QuarterCarBody.fmu` (FMI 2.0 CS + ME), and zips the SSP package
//! `target/ssp/QuarterCar.ssp` (with `--out`: `<out dir>/QuarterCar.ssp`): `SystemStructure.ssd` (from `ssp/QuarterCar.ssd`), and under
//! `resources/` both FMUs, the parameter sets `ssp/*.ssv` and the damper presets `presets/*.ssv`;
//! the same way the full-car body (crate `full-car-body`, `fullcar-fmu/`) into
//! `<out dir>/FullCarBody.fmu` and the package `target/ssp/FullCar.ssp` (from `ssp/FullCar.ssd`:
//! the body and four damper instances).

mod models;
mod platforms;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use full_car_body::variables::MODEL_IDENTIFIER as FULLCAR_IDENTIFIER;
use hydraulic_damper::variables::MODEL_IDENTIFIER;
use platforms::{Platform, Toolchain};
use quarter_car_body::variables::MODEL_IDENTIFIER as VEHICLE_IDENTIFIER;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("build-fmu lives in the workspace")
        .to_path_buf()
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|p| if p.is_absolute() { p } else { root.join(p) })
        .unwrap_or_else(|| root.join("target"))
}

fn host_platform() -> Result<&'static Platform, String> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => platforms::find("x86_64-linux"),
        (os, arch) => Err(format!(
            "build-fmu builds on Linux x86_64 only (this is {os}/{arch})"
        )),
    }
}

/// Zips an FMU from (name, bytes) entries.
fn write_fmu(out: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), String> {
    if let Some(dir) = out.parent() {
        fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let file =
        fs::File::create(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opt = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), opt)
            .map_err(|e| format!("zip {name}: {e}"))?;
        zip.write_all(bytes)
            .map_err(|e| format!("zip {name}: {e}"))?;
    }
    zip.finish().map_err(|e| format!("zip: {e}"))?;
    Ok(())
}

struct Options {
    features: Option<String>,
    out: Option<PathBuf>,
    platforms: Vec<&'static Platform>,
    binaries_dir: Option<PathBuf>,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        features: None,
        out: None,
        platforms: Vec::new(),
        binaries_dir: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--features" => o.features = Some(args.next().ok_or("--features needs a value")?),
            "--out" => o.out = Some(PathBuf::from(args.next().ok_or("--out needs a path")?)),
            "--binaries-dir" => {
                o.binaries_dir = Some(PathBuf::from(
                    args.next().ok_or("--binaries-dir needs a path")?,
                ))
            }
            "--platforms" => {
                for name in args.next().ok_or("--platforms needs a list")?.split(',') {
                    o.platforms.push(platforms::find(name.trim())?);
                }
            }
            "--release-platforms" => {
                for name in platforms::RELEASE {
                    o.platforms.push(platforms::find(name)?);
                }
            }
            "-h" | "--help" => {
                let names: Vec<_> = platforms::PLATFORMS.iter().map(|p| p.name).collect();
                println!(
                    "build-fmu [--features LIST] [--out PATH] [--platforms A,B,..] [--release-platforms] \
                     [--binaries-dir DIR]: builds target/fmu/{MODEL_IDENTIFIER}.fmu\n\
                     platforms: {}\nrelease platforms: {}",
                    names.join(", "),
                    platforms::RELEASE.join(", ")
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    if o.platforms.is_empty() {
        o.platforms.push(host_platform()?);
    }
    Ok(o)
}

/// The clang resource include directory (stddef.h) for bindgen of fmi-sys in cross builds:
/// $HD_CLANG_INCLUDE or the newest /usr/lib/llvm-*/lib/clang/*/include.
fn clang_include() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("HD_CLANG_INCLUDE") {
        return Ok(PathBuf::from(p));
    }
    let mut found = Vec::new();
    for llvm in fs::read_dir("/usr/lib")
        .map_err(|e| e.to_string())?
        .flatten()
    {
        if !llvm.file_name().to_string_lossy().starts_with("llvm-") {
            continue;
        }
        if let Ok(versions) = fs::read_dir(llvm.path().join("lib/clang")) {
            for v in versions.flatten() {
                let inc = v.path().join("include");
                if inc.join("stddef.h").is_file() {
                    found.push(inc);
                }
            }
        }
    }
    found.sort();
    found.pop().ok_or_else(|| {
        "no clang include directory (install libclang-dev or set HD_CLANG_INCLUDE)".into()
    })
}

/// zig's lib directory (`zig env`), for the macOS libc headers bindgen needs.
fn zig_lib_dir() -> Result<PathBuf, String> {
    let zig = std::env::var("HD_ZIG").unwrap_or_else(|_| "python-zig".into());
    let out = Command::new(&zig)
        .arg("env")
        .output()
        .map_err(|e| format!("cannot run {zig} env ({e}); scripts/release.sh installs zig"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    // `zig env` prints JSON (older) or ZON (newer): find the value after lib_dir.
    let rest = text
        .split_once("lib_dir")
        .map(|(_, r)| r)
        .ok_or_else(|| format!("no lib_dir in `{zig} env`: {text}"))?;
    let start = rest.find('"').ok_or("lib_dir has no value")? + 1;
    let len = rest[start..].find('"').ok_or("lib_dir has no end")?;
    // Newer zig prints it relative to the working directory.
    let dir = PathBuf::from(&rest[start..start + len]);
    fs::canonicalize(&dir).map_err(|e| format!("zig lib_dir {}: {e}", dir.display()))
}

/// bindgen's clang arguments for fmi-sys's headers (they need stddef.h and stdlib.h) in a cross
/// build: clang's own include directory, plus zig's libc headers for macOS and aarch64 Linux.
/// Set as the hyphenated BINDGEN_EXTRA_CLANG_ARGS_<target>, which bindgen prefers over the
/// variable cargo-zigbuild sets (whose include paths miss stddef.h here).
fn bindgen_includes(p: &Platform) -> Result<String, String> {
    let mut dirs = vec![clang_include()?];
    let libc = |sub: &str| -> Result<PathBuf, String> {
        Ok(zig_lib_dir()?.join("libc/include").join(sub))
    };
    if p.rust_target.ends_with("apple-darwin") {
        dirs.push(libc("any-darwin-any")?);
    } else if p.rust_target.ends_with("linux-gnu") {
        // zig names its glibc header folders x86-linux-gnu (x86 and x86_64), aarch64-linux-gnu.
        let arch = match p.rust_target.split('-').next() {
            Some("x86_64") => "x86",
            Some(a) => a,
            None => return Err(format!("bad target {}", p.rust_target)),
        };
        for sub in [
            format!("{arch}-linux-gnu"),
            "generic-glibc".into(),
            format!("{arch}-linux-any"),
            "any-linux-any".into(),
        ] {
            dirs.push(libc(&sub)?);
        }
    }
    Ok(dirs
        .iter()
        .map(|d| format!("-isystem {}", d.display()))
        .collect::<Vec<_>>()
        .join(" "))
}

fn env_key(target: &str) -> String {
    target.to_uppercase().replace(['-', '.'], "_")
}

/// A cdylib crate of the workspace: its package name and its library's file stem.
#[derive(Clone, Copy)]
struct Crate {
    package: &'static str,
    lib: &'static str,
}

const DAMPER: Crate = Crate {
    package: "hydraulic-damper",
    lib: "hydraulic_damper",
};
const VEHICLE: Crate = Crate {
    package: "quarter-car-body",
    lib: "quarter_car_body",
};
const FULLCAR: Crate = Crate {
    package: "full-car-body",
    lib: "full_car_body",
};

/// A body FMU of the workspace on the generic layer (FMI 2.0 only): its crate, model
/// identifier, modelDescription.xml and documentation page.
struct Body {
    krate: Crate,
    identifier: &'static str,
    xml: fn() -> Result<String, String>,
    html: fn() -> String,
}

const QUARTER_CAR: Body = Body {
    krate: VEHICLE,
    identifier: VEHICLE_IDENTIFIER,
    xml: models::render_vehicle_xml,
    html: models::render_vehicle_html,
};
const FULL_CAR: Body = Body {
    krate: FULLCAR,
    identifier: FULLCAR_IDENTIFIER,
    xml: models::render_fullcar_xml,
    html: models::render_fullcar_html,
};

/// Builds the cdylib for `p` and returns the path of the file cargo wrote.
fn build(
    p: &Platform,
    root: &Path,
    target: &Path,
    features: Option<&str>,
) -> Result<PathBuf, String> {
    build_crate(DAMPER, p, root, target, features)
}

/// Builds the cdylib of `krate` for `p` (alone: `-p <package>`, so that the damper's `export`
/// feature is not unified into the vehicle's build) and returns the path of the file.
fn build_crate(
    krate: Crate,
    p: &Platform,
    root: &Path,
    target: &Path,
    features: Option<&str>,
) -> Result<PathBuf, String> {
    let host_cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd;
    let lib_target;
    let out_dir;
    match p.toolchain {
        Toolchain::Host => {
            // A separate target directory when features differ, so the plain build is never replaced.
            lib_target = if features.is_some() {
                target.join("fmu-features")
            } else {
                target.to_path_buf()
            };
            cmd = Command::new(&host_cargo);
            cmd.args(["build", "--release", "--lib", "-p", krate.package]);
            out_dir = lib_target.join("release");
        }
        Toolchain::ZigGlibc { glibc } => {
            // Feature builds share the target directory (the binary is copied out at once), so
            // the probe build reuses the std and dependencies of the release build.
            lib_target = target.join("cross-zig");
            cmd = Command::new("cargo-zigbuild");
            cmd.env("CARGO", &host_cargo)
                .env(
                    format!("BINDGEN_EXTRA_CLANG_ARGS_{}", p.rust_target),
                    bindgen_includes(p)?,
                )
                .args([
                    "build",
                    "--release",
                    "--lib",
                    "-p",
                    krate.package,
                    "--target",
                ])
                .arg(format!("{}.{glibc}", p.rust_target));
            out_dir = lib_target.join(p.rust_target).join("release");
        }
        Toolchain::BuildStd { linker, zig_suffix } => {
            lib_target = target.join("cross-std");
            // Debian's rustc-web/cargo-web/rust-web-src: called by path so the rustup proxies
            // (whose toolchain has no std for these targets) stay out.
            let cargo = std::env::var("HD_STD_CARGO").unwrap_or_else(|_| "/usr/bin/cargo".into());
            let rustc = std::env::var("HD_STD_RUSTC").unwrap_or_else(|_| "/usr/bin/rustc".into());
            let inc = bindgen_includes(p)?;
            match linker {
                Some(l) => {
                    cmd = Command::new(&cargo);
                    cmd.arg("build")
                        .env(format!("CARGO_TARGET_{}_LINKER", env_key(p.rust_target)), l);
                }
                None => {
                    cmd = Command::new("cargo-zigbuild");
                    cmd.arg("build").env("CARGO", &cargo);
                }
            }
            cmd.env("RUSTC", &rustc)
                .env("RUSTC_BOOTSTRAP", "1")
                .env_remove("RUSTUP_TOOLCHAIN")
                .env_remove("RUSTDOC")
                // The hyphenated form has bindgen's highest priority (over cargo-zigbuild's).
                .env(format!("BINDGEN_EXTRA_CLANG_ARGS_{}", p.rust_target), inc)
                .args(["--release", "--lib", "-p", krate.package, "--target"])
                .arg(format!("{}{zig_suffix}", p.rust_target))
                .args(["-Z", "build-std=std,panic_unwind"]);
            out_dir = lib_target.join(p.rust_target).join("release");
        }
    }
    if let Some(v) = p.macos_min {
        cmd.env("MACOSX_DEPLOYMENT_TARGET", v);
    }
    if !p.rustflags.is_empty() {
        cmd.env(
            format!("CARGO_TARGET_{}_RUSTFLAGS", env_key(p.rust_target)),
            p.rustflags,
        );
    }
    cmd.current_dir(root)
        .env("CARGO_TARGET_DIR", &lib_target)
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    if let Some(f) = features {
        cmd.args(["--features", f]);
    }
    eprintln!(
        "build-fmu: building {} for {} ({})",
        krate.package, p.name, p.rust_target
    );
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run {:?}: {e}", cmd.get_program()))?;
    if !status.success() {
        return Err(format!(
            "cargo build of the cdylib for {} failed: {status}",
            p.name
        ));
    }
    Ok(out_dir.join(p.cargo_file.replace(DAMPER.lib, krate.lib)))
}

/// `llvm-lipo -create`: one universal Mach-O of the thin dylibs.
fn lipo(inputs: &[PathBuf], out: &Path) -> Result<(), String> {
    let lipo = match std::env::var("HD_LIPO") {
        Ok(l) => l,
        Err(_) => ["llvm-lipo", "llvm-lipo-19", "llvm-lipo-16", "llvm-lipo-14"]
            .iter()
            .find(|n| Command::new(n).arg("-version").output().is_ok())
            .ok_or("llvm-lipo not found (Debian package llvm-14; or set HD_LIPO)")?
            .to_string(),
    };
    let status = Command::new(&lipo)
        .arg("-create")
        .args(inputs)
        .arg("-output")
        .arg(out)
        .status()
        .map_err(|e| format!("cannot run {lipo}: {e}"))?;
    if !status.success() {
        return Err(format!("{lipo} -create failed: {status}"));
    }
    Ok(())
}

fn run() -> Result<PathBuf, String> {
    let opts = parse_args()?;
    let root = workspace_root();
    let target = target_dir(&root);
    let bin_dir = opts
        .binaries_dir
        .clone()
        .unwrap_or_else(|| match &opts.features {
            Some(_) => target.join("platforms-features"),
            None => target.join("platforms"),
        });

    // Build each platform; keep every binary under <bin_dir>/<FMI 3.0 folder>/.
    let mut fmi2: Vec<(&'static str, &'static str, Vec<PathBuf>)> = Vec::new();
    let mut kept3: Vec<(&'static str, &'static str, PathBuf)> = Vec::new();
    for p in &opts.platforms {
        let lib = build(p, &root, &target, opts.features.as_deref())?;
        let dir = bin_dir.join(p.fmi3);
        fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let kept = dir.join(format!("{MODEL_IDENTIFIER}{}", p.suffix));
        fs::copy(&lib, &kept).map_err(|e| format!("cannot copy {}: {e}", lib.display()))?;
        kept3.push((p.fmi3, p.suffix, kept.clone()));
        match p.fmi2 {
            Some(folder) => match fmi2.iter_mut().find(|(f, _, _)| *f == folder) {
                Some((_, _, files)) if folder == "darwin64" => files.push(kept),
                Some(_) => return Err(format!("two platforms for binaries/{folder}")),
                None => fmi2.push((folder, p.suffix, vec![kept])),
            },
            None => eprintln!(
                "build-fmu: {} has no FMI 2.0 folder; kept as {} (for the FMI 3.0 FMU)",
                p.name,
                kept.display()
            ),
        }
    }

    let mut entries: Vec<(String, Vec<u8>)> = Vec::new();
    let xml = models::render_xml().map_err(|e| format!("rendering modelDescription.xml: {e}"))?;
    entries.push(("modelDescription.xml".into(), xml.into_bytes()));
    for (folder, suffix, files) in &fmi2 {
        let bytes = if files.len() > 1 {
            let universal = bin_dir.join(format!("{folder}-universal{suffix}"));
            lipo(files, &universal)?;
            fs::read(&universal)
        } else {
            fs::read(&files[0])
        }
        .map_err(|e| format!("cannot read the {folder} binary: {e}"))?;
        entries.push((
            format!("binaries/{folder}/{MODEL_IDENTIFIER}{suffix}"),
            bytes,
        ));
    }
    entries.push((
        "documentation/index.html".into(),
        models::render_html().into_bytes(),
    ));

    let out = opts
        .out
        .unwrap_or_else(|| target.join("fmu").join(format!("{MODEL_IDENTIFIER}.fmu")));
    write_fmu(&out, &entries)?;
    // The FMI 3.0 FMU: the same binaries (they export both the fmi2* and the fmi3* functions),
    // under the FMI 3.0 platform folders, next to the FMI 2.0 FMU as <stem>-fmi3.fmu.
    let xml3 = models::render_xml3()
        .map_err(|e| format!("rendering the FMI 3.0 modelDescription.xml: {e}"))?;
    let mut entries3: Vec<(String, Vec<u8>)> =
        vec![("modelDescription.xml".into(), xml3.into_bytes())];
    for (folder3, suffix, file) in &kept3 {
        let bytes = fs::read(file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        entries3.push((
            format!("binaries/{folder3}/{MODEL_IDENTIFIER}{suffix}"),
            bytes,
        ));
    }
    entries3.push((
        "documentation/index.html".into(),
        models::render_html().into_bytes(),
    ));
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| MODEL_IDENTIFIER.to_string());
    let out3 = out.with_file_name(format!("{stem}-fmi3.fmu"));
    write_fmu(&out3, &entries3)?;
    println!("wrote {}", out3.display());
    if opts.features.is_none() {
        let default_out = out == target.join("fmu").join(format!("{MODEL_IDENTIFIER}.fmu"));
        for (body, package) in [(&QUARTER_CAR, "QuarterCar"), (&FULL_CAR, "FullCar")] {
            let vehicle = out.with_file_name(format!("{}.fmu", body.identifier));
            build_vehicle(body, &opts.platforms, &root, &target, &bin_dir, &vehicle)?;
            println!("wrote {}", vehicle.display());
            // target/ssp/ by default; beside the FMUs when --out names another place.
            let ssp = if default_out {
                target.join("ssp").join(format!("{package}.ssp"))
            } else {
                out.with_file_name(format!("{package}.ssp"))
            };
            write_ssp(&root, package, &out, body.identifier, &vehicle, &ssp)?;
            println!("wrote {}", ssp.display());
        }
    }
    Ok(out)
}

/// A body FMU (FMI 2.0: the quarter car, the full car) for the same platforms as the damper.
fn build_vehicle(
    body: &Body,
    platforms: &[&'static Platform],
    root: &Path,
    target: &Path,
    bin_dir: &Path,
    out: &Path,
) -> Result<(), String> {
    let mut fmi2: Vec<(&'static str, &'static str, Vec<PathBuf>)> = Vec::new();
    for p in platforms {
        let Some(folder) = p.fmi2 else {
            eprintln!(
                "build-fmu: {} has no FMI 2.0 folder; no {} binary for it",
                p.name, body.identifier
            );
            continue;
        };
        let lib = build_crate(body.krate, p, root, target, None)?;
        let bytes = fs::read(&lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
        // Guard against another model's exports linked into the vehicle's library (the vehicle
        // depends only on the layer; a dependency on the damper with its feature `export` would
        // bring the damper's fmi3* symbols and a second set of fmi2* symbols).
        if bytes.windows(15).any(|w| w == b"fmi3Instantiate") {
            return Err(format!(
                "{} exports the damper's symbols (fmi3Instantiate): the damper's feature `export` was unified into the vehicle's build",
                lib.display()
            ));
        }
        let dir = bin_dir.join(p.fmi3);
        fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let kept = dir.join(format!("{}{}", body.identifier, p.suffix));
        fs::write(&kept, &bytes).map_err(|e| format!("cannot write {}: {e}", kept.display()))?;
        match fmi2.iter_mut().find(|(f, _, _)| *f == folder) {
            Some((_, _, files)) if folder == "darwin64" => files.push(kept),
            Some(_) => return Err(format!("two platforms for binaries/{folder}")),
            None => fmi2.push((folder, p.suffix, vec![kept])),
        }
    }
    let xml = (body.xml)()
        .map_err(|e| format!("rendering {}'s modelDescription.xml: {e}", body.identifier))?;
    let mut entries: Vec<(String, Vec<u8>)> =
        vec![("modelDescription.xml".into(), xml.into_bytes())];
    for (folder, suffix, files) in &fmi2 {
        let bytes = if files.len() > 1 {
            let universal = bin_dir.join(format!("{folder}-universal-{}{suffix}", body.identifier));
            lipo(files, &universal)?;
            fs::read(&universal)
        } else {
            fs::read(&files[0])
        }
        .map_err(|e| format!("cannot read the {folder} binary: {e}"))?;
        entries.push((
            format!("binaries/{folder}/{}{suffix}", body.identifier),
            bytes,
        ));
    }
    entries.push((
        "documentation/index.html".into(),
        (body.html)().into_bytes(),
    ));
    write_fmu(out, &entries)
}

/// The SSP package `<package>.ssp`: ssp/<package>.ssd as SystemStructure.ssd, the damper and
/// the body FMU, the package's parameter sets (ssp/<package in snake case>_*.ssv) and every
/// preset (presets/*.ssv) under resources/.
fn write_ssp(
    root: &Path,
    package: &str,
    damper: &Path,
    body: &str,
    vehicle: &Path,
    out: &Path,
) -> Result<(), String> {
    let read = |p: &Path| fs::read(p).map_err(|e| format!("cannot read {}: {e}", p.display()));
    let mut entries: Vec<(String, Vec<u8>)> = vec![(
        "SystemStructure.ssd".into(),
        read(&root.join("ssp").join(format!("{package}.ssd")))?,
    )];
    entries.push((format!("resources/{MODEL_IDENTIFIER}.fmu"), read(damper)?));
    entries.push((format!("resources/{body}.fmu"), read(vehicle)?));
    // The package's own parameter sets (ssp/quarter_car_*.ssv, ssp/full_car_*.ssv) and every preset.
    let own = format!("{}_", snake_case(package));
    for dir in ["ssp", "presets"] {
        let mut names: Vec<PathBuf> = fs::read_dir(root.join(dir))
            .map_err(|e| format!("cannot list {dir}/: {e}"))?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "ssv"))
            .filter(|p| {
                dir == "presets"
                    || p.file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with(&own))
            })
            .collect();
        names.sort();
        for p in names {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            entries.push((format!("resources/{}", name.unwrap_or_default()), read(&p)?));
        }
    }
    write_fmu(out, &entries)
}

/// "QuarterCar" -> "quarter_car".
fn snake_case(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('_');
        }
        out.push(c.to_ascii_lowercase());
    }
    out
}

fn main() {
    match run() {
        Ok(out) => println!("wrote {}", out.display()),
        Err(e) => {
            eprintln!("build-fmu: {e}");
            std::process::exit(1);
        }
    }
}
