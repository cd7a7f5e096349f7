//! `retarder fmu`: packs a scenario as an FMI 2.0 Co-Simulation FMU (docs/fmu.md).
//!
//! The FMU is a zip: `modelDescription.xml` (from `retarder_fmu::description`),
//! `binaries/linux64/retarder_fmu.so` (the workspace's `retarder-fmu` library, built with
//! this program) and `resources/scenario.json` (the resolved scenario, so the FMU needs no
//! other file). It is written to a temporary file beside the target and renamed into place,
//! and an existing file is only replaced if it is an FMU this program wrote.

use crate::{EXIT_INPUT, EXIT_RUN};
use retarder_fmu::MODEL_IDENTIFIER;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The FMU library's file name on this platform.
fn library_name() -> String {
    format!("{}retarder_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX)
}

/// The FMI platform folder of this machine.
fn platform() -> Option<&'static str> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Some("linux64"),
        ("linux", "x86") => Some("linux32"),
        ("windows", "x86_64") => Some("win64"),
        ("macos", _) => Some("darwin64"),
        _ => None,
    }
}

/// The library: `RETARDER_FMU_LIBRARY`, or beside this program (where cargo builds it).
fn find_library() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("RETARDER_FMU_LIBRARY") {
        let p = PathBuf::from(p);
        return if p.is_file() { Ok(p) } else { Err(format!("RETARDER_FMU_LIBRARY={} is not a file", p.display())) };
    }
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this program: {e}"))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let name = library_name();
    // Cargo puts the library in the program's folder or its deps/ folder, depending on what
    // was built last: the newest is this build's.
    let newest = [dir.join(&name), dir.join("deps").join(&name)]
        .into_iter()
        .filter_map(|p| Some((std::fs::metadata(&p).ok()?.modified().ok()?, p)))
        .max_by_key(|(t, _)| *t);
    if let Some((_, p)) = newest {
        return Ok(p);
    }
    Err(format!(
        "the FMU library {name} is not beside this program ({}); build it with `cargo build --release -p retarder-fmu` or set RETARDER_FMU_LIBRARY",
        dir.display()
    ))
}

/// Whether `path` is an FMU this program wrote (its model description says so).
fn ours(path: &Path) -> bool {
    let Ok(f) = std::fs::File::open(path) else { return false };
    let Ok(mut z) = zip::ZipArchive::new(f) else { return false };
    let Ok(mut md) = z.by_name("modelDescription.xml") else { return false };
    let mut s = String::new();
    std::io::Read::read_to_string(&mut md, &mut s).is_ok() && s.contains("generationTool=\"retarder ")
}

/// UTC now as `YYYY-MM-DDThh:mm:ssZ`.
fn now_utc() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

fn pack(out: &Path, description: &str, scenario: &str, library: &Path, platform: &str) -> anyhow::Result<()> {
    use anyhow::Context;
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = out.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    let write = || -> anyhow::Result<()> {
        let f = std::fs::File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        let mut z = zip::ZipWriter::new(f);
        let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        z.start_file("modelDescription.xml", opts)?;
        z.write_all(description.as_bytes())?;
        z.start_file("resources/scenario.json", opts)?;
        z.write_all(scenario.as_bytes())?;
        let lib = std::fs::read(library).with_context(|| format!("cannot read {}", library.display()))?;
        z.start_file(format!("binaries/{platform}/{MODEL_IDENTIFIER}{}", std::env::consts::DLL_SUFFIX), opts)?;
        z.write_all(&lib)?;
        z.finish()?.sync_all()?;
        std::fs::rename(&tmp, out).with_context(|| format!("cannot move the FMU to {}", out.display()))?;
        Ok(())
    };
    let r = write();
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

/// Runs the command.
pub fn run(file: &Path, out: Option<PathBuf>, sets: &[String], quiet: bool) -> Result<(), u8> {
    let loaded = crate::simulate::load(file, sets)?;
    let sc = &loaded.scenario;
    let out = out.unwrap_or_else(|| PathBuf::from(format!("{}.fmu", sc.name)));
    if out.extension().is_none_or(|e| e != "fmu") {
        eprintln!("error: --out {}: an FMU's file name ends in .fmu", out.display());
        return Err(EXIT_INPUT);
    }
    let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !parent.is_dir() {
        eprintln!("error: --out {} cannot be written: {} is not a folder", out.display(), parent.display());
        return Err(EXIT_INPUT);
    }
    if out.exists() && !ours(&out) {
        eprintln!("error: --out {} exists and is not an FMU written by retarder; choose another name", out.display());
        return Err(EXIT_INPUT);
    }
    let Some(platform) = platform() else {
        eprintln!("error: FMI has no platform folder for {} {}", std::env::consts::OS, std::env::consts::ARCH);
        return Err(EXIT_RUN);
    };
    let scenario = serde_json::to_string_pretty(&retarder_core::params::to_value(sc)).unwrap_or_default() + "\n";
    let (description, guid) = retarder_fmu::description::model_description(sc, &scenario, &now_utc()).map_err(|e| {
        eprintln!("error: {}: {e}", file.display());
        EXIT_INPUT
    })?;
    let library = find_library().map_err(|e| {
        eprintln!("error: {e}");
        EXIT_RUN
    })?;
    pack(&out, &description, &scenario, &library, platform).map_err(|e| {
        eprintln!("error: {e:#}");
        EXIT_RUN
    })?;
    if !quiet {
        let vars = retarder_fmu::variables::table(sc).map(|v| v.len()).unwrap_or(0);
        outln!(
            "{}: FMI 2.0 co-simulation FMU of the {} level, {vars} variables, GUID {guid}",
            out.display(),
            sc.level.name()
        );
    }
    Ok(())
}
