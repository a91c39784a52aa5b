//! The committed header (include/vtol.h) is the one cbindgen generates from the crate now:
//! a changed signature without a regenerated header fails here.

use std::path::PathBuf;

#[test]
fn the_committed_header_is_the_generated_one() {
    let crate_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut generated);
    let generated = String::from_utf8(generated).expect("the header is UTF-8");
    let path = crate_dir.join("include/vtol.h");
    if std::env::var_os("VTOL_WRITE_HEADER").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/vtol.h differs from what cbindgen generates now; regenerate it with \
         VTOL_WRITE_HEADER=1 cargo test --workspace --release --test header"
    );
}
