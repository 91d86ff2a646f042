//! `include/frictionlab.h` is what cbindgen generates from the source today. `FL_REGENERATE=1 cargo
//! test -p frictionlab-ffi --test header` rewrites it.
use std::path::PathBuf;

#[test]
fn the_committed_header_is_current() {
    let crate_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = crate_dir.join("include/frictionlab.h");
    if std::env::var_os("FL_REGENERATE").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/frictionlab.h is out of date: run FL_REGENERATE=1 cargo test -p frictionlab-ffi --test header"
    );
}
