//! Every committed fuzz corpus input and every crash input (`fuzz/regressions/<target>/`),
//! replayed through the fuzz targets' bodies on stable: a crash found once stays fixed.

use std::path::Path;

fn inputs(dir: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(dir);
    let mut out: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let p = e.unwrap().path();
            (p.display().to_string(), std::fs::read(&p).unwrap())
        })
        .collect();
    out.sort();
    out
}

#[test]
fn table_target_regressions_and_corpus() {
    let mut n = 0;
    for dir in ["fuzz/regressions/table", "fuzz/corpus/table"] {
        for (name, data) in inputs(dir) {
            println!("{name}");
            translucent_fuzz_harness::table(&data);
            n += 1;
        }
    }
    assert!(n >= 2);
}
