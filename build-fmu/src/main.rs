//! Packages the FMU: builds the `hydraulic-damper` cdylib (release), renders modelDescription.xml
//! and documentation/index.html from the variable table, and zips
//! `target/fmu/HydraulicDamper.fmu`:
//!
//! ```text
//! modelDescription.xml
//! binaries/linux64/HydraulicDamper.so
//! documentation/index.html
//! ```
//!
//! Usage: `cargo run -p build-fmu --release [-- --features panic-probe --out PATH]`.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use hydraulic_damper::variables::MODEL_IDENTIFIER;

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

fn platform_dir() -> Result<&'static str, String> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Ok("linux64"),
        ("linux", "x86") => Ok("linux32"),
        ("windows", "x86_64") => Ok("win64"),
        ("macos", _) => Ok("darwin64"),
        (os, arch) => Err(format!("no FMI 2.0 platform folder for {os}/{arch}")),
    }
}

fn library_file_name() -> String {
    format!(
        "{}hydraulic_damper{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    )
}

struct Options {
    features: Option<String>,
    out: Option<PathBuf>,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        features: None,
        out: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--features" => o.features = Some(args.next().ok_or("--features needs a value")?),
            "--out" => o.out = Some(PathBuf::from(args.next().ok_or("--out needs a path")?)),
            "-h" | "--help" => {
                println!("build-fmu [--features LIST] [--out PATH]: builds target/fmu/{MODEL_IDENTIFIER}.fmu");
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    Ok(o)
}

fn run() -> Result<PathBuf, String> {
    let opts = parse_args()?;
    let root = workspace_root();
    let target = target_dir(&root);
    // A separate target directory when features differ, so the plain build is never replaced.
    let lib_target = match &opts.features {
        Some(_) => target.join("fmu-features"),
        None => target.clone(),
    };
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&root)
        .args(["build", "--release", "--lib", "-p", "hydraulic-damper"])
        .env("CARGO_TARGET_DIR", &lib_target);
    if let Some(f) = &opts.features {
        cmd.args(["--features", f]);
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of the cdylib failed: {status}"));
    }
    let lib = lib_target.join("release").join(library_file_name());
    let binary = fs::read(&lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;
    let xml = model_description::render_xml()
        .map_err(|e| format!("rendering modelDescription.xml: {e}"))?;
    let html = model_description::render_html();

    let out = opts
        .out
        .unwrap_or_else(|| target.join("fmu").join(format!("{MODEL_IDENTIFIER}.fmu")));
    if let Some(dir) = out.parent() {
        fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let file =
        fs::File::create(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opt = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let so = format!(
        "binaries/{}/{MODEL_IDENTIFIER}{}",
        platform_dir()?,
        std::env::consts::DLL_SUFFIX
    );
    for (name, bytes) in [
        ("modelDescription.xml", xml.as_bytes()),
        (so.as_str(), binary.as_slice()),
        ("documentation/index.html", html.as_bytes()),
    ] {
        zip.start_file(name, opt)
            .map_err(|e| format!("zip {name}: {e}"))?;
        zip.write_all(bytes)
            .map_err(|e| format!("zip {name}: {e}"))?;
    }
    zip.finish().map_err(|e| format!("zip: {e}"))?;
    Ok(out)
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
