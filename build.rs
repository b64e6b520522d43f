//! Build script: generates the Jakob & Hanika 2019 RGB → spectrum coefficient table for
//! linear sRGB (D65) with our own optimiser (`src/spectral/rgb2spec_opt.rs`) and writes it to
//! `$OUT_DIR/rgb2spec_srgb.bin`, which `src/spectral/rgb.rs` embeds with `include_bytes!`.
//! Profiles set `build-override.opt-level = 3` so this stays fast in debug builds too.

#[allow(dead_code)]
#[path = "src/spectral/tables.rs"]
mod tables;

#[allow(dead_code)]
#[path = "src/spectral/rgb2spec_opt.rs"]
mod rgb2spec_opt;

use std::path::PathBuf;
use std::time::Instant;

fn main() {
    for f in [
        "build.rs",
        "src/spectral/tables.rs",
        "src/spectral/rgb2spec_opt.rs",
        "assets/spectral/cie1931_2deg_cmf_360_830_1nm.csv",
        "assets/spectral/cie_illuminant_d65_300_780_5nm.csv",
        "assets/spectral/cie_daylight_basis_S0_S1_S2_300_830_5nm.csv",
    ] {
        println!("cargo:rerun-if-changed={f}");
    }
    let Some(out_dir) = std::env::var_os("OUT_DIR").map(PathBuf::from) else {
        eprintln!("OUT_DIR is not set; cargo always sets it for build scripts");
        std::process::exit(1);
    };
    let start = Instant::now();
    let table = rgb2spec_opt::generate_table(rgb2spec_opt::TABLE_RES);
    let elapsed = start.elapsed().as_secs_f64();
    let bytes = rgb2spec_opt::encode_table(&table);
    let report = format!(
        "rgb2spec sRGB table: res {} ({} entries), max dE76 {:.3e}, generated in {:.2} s\n",
        table.res,
        table.coeffs.len(),
        table.max_delta_e,
        elapsed
    );
    for (name, data) in
        [("rgb2spec_srgb.bin", bytes.as_slice()), ("rgb2spec_srgb.txt", report.as_bytes())]
    {
        if let Err(e) = std::fs::write(out_dir.join(name), data) {
            eprintln!("cannot write {}: {e}", out_dir.join(name).display());
            std::process::exit(1);
        }
    }
}
