//! The build-time choice of the embedded scene (feature `embed-scene`, path in
//! TRANSLUCENT_SCENE_BLOB): a consumer outside this workspace (`size/probe`) built with one blob
//! and then another embeds exactly that blob, and its materials prepared from the embedded
//! bytes evaluate identically to the same blob loaded at run time; without the variable the
//! build fails with a message naming it. Three debug builds of the small probe (~1 min cold).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap()
}

fn probe(blob: Option<&Path>, arg: &Path) -> Output {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut c = Command::new(cargo);
    c.args([
        "run",
        "--locked",
        "-q",
        "-p",
        "size-probe",
        "--manifest-path",
    ])
    .arg(root().join("size/Cargo.toml"))
    .arg("--")
    .arg(arg)
    .env_remove("TRANSLUCENT_SCENE_BLOB");
    if let Some(b) = blob {
        c.env("TRANSLUCENT_SCENE_BLOB", b);
    }
    c.output().expect("cargo runs")
}

#[test]
fn the_blob_named_at_build_time_is_the_one_embedded() {
    let paper = root().join("tables/scenes/paper.blob");
    let one = root().join("tables/scenes/one.blob");
    for (blob, names) in [
        (&paper, &["fig1", "fig7-blue", "fig8"][..]),
        (&one, &["fig1"][..]),
    ] {
        let o = probe(Some(blob), blob);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{out}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), names.len() + 1, "{out}");
        for (line, name) in lines.iter().zip(names) {
            assert!(line.starts_with(&format!("{name} same ")), "{out}");
        }
        assert_eq!(
            lines[names.len()],
            "unknown: no material named \"not-in-the-scene\" in the scene"
        );
    }
    let o = probe(None, &one);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("feature `embed-scene` needs TRANSLUCENT_SCENE_BLOB"),
        "{err}"
    );
}
