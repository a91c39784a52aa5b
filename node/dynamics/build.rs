//! Says when an x86-64 build lacks AVX2: the workspace's `.cargo/config.toml` turns it on,
//! but cargo reads that file from the working directory, so a `cargo` started outside the
//! repository builds the four-lane kernels (`wide::f64x4`) as two SSE2 halves, about 20 %
//! slower (BENCHMARKS.md), and compiles everything again with other flags.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let features = std::env::var("CARGO_CFG_TARGET_FEATURE").unwrap_or_default();
    if arch == "x86_64" && !features.split(',').any(|f| f == "avx2") && std::env::var_os("RUSTFLAGS").is_none() {
        println!(
            "cargo:warning=vtol-dynamics is built without AVX2: run cargo from the repository root, \
             whose .cargo/config.toml enables it (or set RUSTFLAGS= to build for an older CPU on purpose)"
        );
    }
}
