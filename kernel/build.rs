//! Feature `embed-scene`: copies the scene blob named by `TRANSLUCENT_SCENE_BLOB` (an absolute
//! path) into the build's output folder, where `scene::embedded_scene` includes it. Without
//! the feature this does nothing.

use std::path::Path;

fn main() {
    println!("cargo::rerun-if-env-changed=TRANSLUCENT_SCENE_BLOB");
    println!("cargo::rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_EMBED_SCENE").is_none() {
        return;
    }
    let Some(path) = std::env::var_os("TRANSLUCENT_SCENE_BLOB") else {
        panic!(
            "feature `embed-scene` needs TRANSLUCENT_SCENE_BLOB=/absolute/path/to/scene.blob \
             (a blob from `cargo run --release -p baker -- bake-scene`)"
        );
    };
    let path = Path::new(&path);
    if !path.is_absolute() {
        panic!(
            "TRANSLUCENT_SCENE_BLOB must be an absolute path, got {}",
            path.display()
        );
    }
    println!("cargo::rerun-if-changed={}", path.display());
    let out =
        Path::new(&std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("scene.blob");
    if let Err(e) = std::fs::copy(path, &out) {
        panic!("TRANSLUCENT_SCENE_BLOB={}: {e}", path.display());
    }
}
