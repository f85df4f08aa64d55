//! Every committed fuzz corpus input and every crash input (`fuzz/regressions/<target>/`),
//! replayed through the fuzz targets' bodies on stable: a crash found once stays fixed.

use std::path::Path;

/// Runs `body` on every file of `fuzz/regressions/<target>` and `fuzz/corpus/<target>`;
/// returns how many.
fn replay(target: &str, body: fn(&[u8])) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut n = 0;
    for dir in [
        format!("fuzz/regressions/{target}"),
        format!("fuzz/corpus/{target}"),
    ] {
        let Ok(entries) = std::fs::read_dir(root.join(&dir)) else {
            continue;
        };
        let mut files: Vec<_> = entries.map(|e| e.unwrap().path()).collect();
        files.sort();
        for f in files {
            println!("{}", f.display());
            body(&std::fs::read(&f).unwrap());
            n += 1;
        }
    }
    n
}

#[test]
fn table_target_regressions_and_corpus() {
    assert!(replay("table", translucent_fuzz_harness::table) >= 2);
}

#[test]
fn extrapolate_target_regressions_and_corpus() {
    assert!(replay("extrapolate", translucent_fuzz_harness::extrapolation) >= 2);
}

#[test]
fn bssrdf_target_regressions_and_corpus() {
    assert!(replay("bssrdf", translucent_fuzz_harness::bssrdf) >= 3);
}

#[test]
fn scene_target_regressions_and_corpus() {
    assert!(replay("scene", translucent_fuzz_harness::scene) >= 2);
}

#[test]
fn primitives_target_regressions_and_corpus() {
    assert!(replay("primitives", translucent_fuzz_harness::primitives) >= 2);
}
