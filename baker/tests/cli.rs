//! The command line: clear errors and a non-zero exit for bad input, complete files otherwise.

use std::process::Command;

fn baker(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_baker"))
        .args(args)
        .output()
        .expect("baker runs")
}

#[test]
fn bad_arguments_fail_clearly() {
    let dir = std::env::temp_dir().join(format!("baker-cli-bad-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (
            &[
                "simulate", "--albedo", "1.5", "--g", "0", "--eta", "1", "--out", out,
            ],
            "albedo must be in [0, 1]",
        ),
        (
            &[
                "simulate", "--albedo", "0.5", "--g", "1", "--eta", "1", "--out", out,
            ],
            "g must be in (-1, 1)",
        ),
        (
            &[
                "simulate", "--albedo", "0.5", "--g", "0", "--eta", "-1", "--out", out,
            ],
            "eta must be positive",
        ),
        (
            &[
                "simulate",
                "--albedo",
                "0.5",
                "--g",
                "0",
                "--eta",
                "1",
                "--theta-i",
                "90",
                "--out",
                out,
            ],
            "theta-i",
        ),
        (
            &[
                "simulate", "--albedo", "x", "--g", "0", "--eta", "1", "--out", out,
            ],
            "invalid value",
        ),
        (
            &[
                "simulate", "--albedo", "0.5", "--g", "0", "--eta", "1", "--r", "0,1", "--out", out,
            ],
            "every r must be",
        ),
    ];
    for (args, message) in cases {
        let o = baker(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(
            err.contains(message),
            "{args:?}: stderr {err:?} lacks {message:?}"
        );
    }
    assert!(!dir.exists(), "a rejected run writes nothing");
}

#[test]
fn a_run_writes_complete_files_and_no_temporaries() {
    let dir = std::env::temp_dir().join(format!("baker-cli-ok-{}", std::process::id()));
    let o = baker(&[
        "simulate",
        "--albedo",
        "0.9",
        "--g",
        "0.3",
        "--eta",
        "1.3",
        "--theta-i",
        "0,60",
        "--photons",
        "200",
        "--r",
        "0.5,1",
        "--theta-s",
        "0,180",
        "--orders",
        "4",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "azimuth.csv",
            "bssrdf.bin",
            "direction.csv",
            "orders.csv",
            "profile.csv",
            "summary.csv"
        ]
    );
    let profile = std::fs::read_to_string(dir.join("profile.csv")).unwrap();
    assert!(
        profile.starts_with(
            "theta_i,r_lo,r_hi,single,double,multiple,single_se,double_se,multiple_se\n"
        )
    );
    // 2 angles × (48 bins + the one beyond 1000 mfp).
    assert_eq!(profile.lines().count(), 1 + 2 * 49);
    let azimuth = std::fs::read_to_string(dir.join("azimuth.csv")).unwrap();
    assert_eq!(azimuth.lines().count(), 1 + 2 * 30);
    let direction = std::fs::read_to_string(dir.join("direction.csv")).unwrap();
    assert!(direction.starts_with(
        "theta_i,r_lo,r_hi,theta_o_lo,theta_o_hi,psi_lo,psi_hi,single,double,multiple,"
    ));
    // 2 angles × 5 radius bands × 3 θo bands × 4 ψ sectors.
    assert_eq!(direction.lines().count(), 1 + 2 * 60);
    let csv = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    assert!(csv.starts_with("theta_i_deg,order,estimator,reflectance,stderr\n"));
    // 2 angles × (2 estimators × 4 rows + truncated).
    assert_eq!(csv.lines().count(), 1 + 2 * 9);
    let f = baker::sim::file::SimFile::read(&dir.join("bssrdf.bin")).expect("parses");
    assert_eq!(f.classes, ["1", "2", "3", "4+"]);
    assert_eq!(f.photons % 16, 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn atomic_write_replaces_whole_files_and_cleans_up_on_failure() {
    use baker::sim::file::write_atomic;
    let dir = std::env::temp_dir().join(format!("baker-atomic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("summary.csv");
    write_atomic(&target, b"first").unwrap();
    write_atomic(&target, b"second, longer").unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"second, longer");
    // A rename onto a non-empty directory fails: the error is returned and no temporary is left.
    let blocked = dir.join("blocked");
    std::fs::create_dir_all(blocked.join("inside")).unwrap();
    assert!(write_atomic(&blocked, b"x").is_err());
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["blocked", "summary.csv"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn check_accepts_the_committed_tables_and_names_a_corrupted_one() {
    let tables = concat!(env!("CARGO_MANIFEST_DIR"), "/../tables");
    let ok = baker(&["check", tables]);
    let stdout = String::from_utf8_lossy(&ok.stdout);
    assert!(
        ok.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(stdout.contains("density.tbl") && stdout.contains("bake-density"));

    let dir = std::env::temp_dir().join(format!("baker-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut bytes = std::fs::read(format!("{tables}/density.tbl")).unwrap();
    let n = bytes.len();
    bytes[n / 2] ^= 0x10;
    let bad = dir.join("flipped.tbl");
    std::fs::write(&bad, &bytes).unwrap();
    let short = dir.join("short.tbl");
    std::fs::write(&short, &bytes[..100]).unwrap();
    for (path, message) in [(&bad, "checksum mismatch"), (&short, "shorter than")] {
        let out = baker(&["check", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2));
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            stdout.contains("BAD") && stdout.contains(message),
            "{stdout}"
        );
    }
    let none = baker(&["check", dir.join("missing.tbl").to_str().unwrap()]);
    assert_eq!(none.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn listing(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

/// Starts `args`, kills it (SIGKILL) after `after`, and says whether it was still running.
fn interrupt(args: &[&str], after: std::time::Duration) -> bool {
    let mut child = Command::new(env!("CARGO_BIN_EXE_baker"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("baker starts");
    std::thread::sleep(after);
    let running = child.try_wait().unwrap().is_none();
    child.kill().unwrap();
    child.wait().unwrap();
    running
}

#[test]
fn an_interrupted_bake_or_simulation_leaves_the_previous_file_and_a_rerun_is_identical() {
    let dir = std::env::temp_dir().join(format!("baker-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let table = dir.join("density.tbl");
    std::fs::write(&table, b"previous").unwrap();
    let t = table.to_str().unwrap();
    // Eight g slices of the default spatial grid: about 3 s of work on one thread.
    let bake = [
        "bake-density",
        "--g",
        "8:tanh:-0.9:0.95",
        "--quiet",
        "--threads",
        "1",
        "--out",
        t,
    ];
    let killed = interrupt(&bake, std::time::Duration::from_millis(300));
    assert!(killed, "the bake finished before it could be interrupted");
    assert_eq!(
        std::fs::read(&table).unwrap(),
        b"previous",
        "no partial table"
    );
    assert_eq!(listing(&dir), ["density.tbl"], "no temporary left");
    let first = baker(&bake);
    assert!(first.status.success());
    let bytes = std::fs::read(&table).unwrap();
    assert!(translucent::DensityTable::try_from_bytes(&bytes).is_ok());
    assert!(baker(&bake).status.success());
    assert_eq!(
        std::fs::read(&table).unwrap(),
        bytes,
        "a rerun writes the same bytes"
    );

    let sim_dir = dir.join("sim");
    let s = sim_dir.to_str().unwrap();
    let sim = [
        "simulate",
        "--albedo",
        "0.5",
        "--g",
        "0.3",
        "--eta",
        "1.3",
        "--photons",
        "20000000",
        "--r",
        "0.5,1",
        "--theta-s",
        "0,180",
        "--quiet",
        "--out",
        s,
    ];
    assert!(interrupt(&sim, std::time::Duration::from_millis(300)));
    assert!(
        !sim_dir.exists() || listing(&sim_dir).is_empty(),
        "no partial output"
    );
    let small = {
        let mut v = sim.to_vec();
        v[8] = "2000";
        v
    };
    assert!(baker(&small).status.success());
    let a = std::fs::read(sim_dir.join("bssrdf.bin")).unwrap();
    let sa = std::fs::read(sim_dir.join("summary.csv")).unwrap();
    assert!(baker(&small).status.success());
    assert_eq!(std::fs::read(sim_dir.join("bssrdf.bin")).unwrap(), a);
    assert_eq!(std::fs::read(sim_dir.join("summary.csv")).unwrap(), sa);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_command_rejects_bad_input_with_a_message_and_a_non_zero_exit() {
    let dir = std::env::temp_dir().join(format!("baker-cli-bad2-{}", std::process::id()));
    let out = dir.join("x.tbl");
    let out = out.to_str().unwrap();
    let cases: [(&[&str], &str); 18] = [
        (&["no-such-command"], "unrecognized subcommand"),
        (
            &["report", "--class", "nonsense", "--out", out],
            "no case of class",
        ),
        (
            &["report", "--theta-i", "95", "--out", out],
            "angles must lie in [0, 90)",
        ),
        (
            &["report", "--photons", "0", "--out", out],
            "--photons must be positive",
        ),
        (
            &["bake-density", "--g", "4:cubic:0:1", "--out", out],
            "expected count:mapping:lo:hi",
        ),
        (
            &["bake-density", "--rho", "16:linear:1:20", "--out", out],
            "rho",
        ),
        (
            &["bake-density", "--intervals", "1", "--out", out],
            "--intervals must be at least 2",
        ),
        (
            &["bake-density", "--intervals", "-3", "--out", out],
            "unexpected argument",
        ),
        (
            &["check", "/nonexistent/table.tbl"],
            "/nonexistent/table.tbl",
        ),
        (&["report", "--out"], "a value is required"),
        (
            &["bake-coefficients", "--photons", "many", "--out", out],
            "invalid value",
        ),
        (
            &[
                "simulate",
                "--albedo",
                "0.5",
                "--g",
                "0",
                "--eta",
                "1",
                "--photons",
                "0",
                "--out",
                out,
            ],
            "photons",
        ),
        (&["bake-scene", "--out", out], "--scene <SCENE>"),
        (
            &["bake-scene", "--scene", "/nonexistent.scene", "--out", out],
            "/nonexistent.scene",
        ),
        (
            &[
                "bake-scene",
                "--material",
                "jade 2.1/inch 0.99 0.5 1.6",
                "--out",
                out,
            ],
            "--material #1: sigma_t: expected a unit m, cm, mm or um",
        ),
        (
            &[
                "bake-scene",
                "--units",
                "feet",
                "--material",
                "a 1/m 0.5 0 1",
                "--out",
                out,
            ],
            "--units: expected m, cm, mm or um",
        ),
        (
            &[
                "bake-scene",
                "--material",
                "a 1/m 0.5 0 1",
                "--photons",
                "10",
                "--out",
                out,
            ],
            "--photons must be at least 1000",
        ),
        (
            &["scene-report", "--blob", "/nonexistent.blob"],
            "/nonexistent.blob",
        ),
    ];
    for (args, message) in cases {
        let o = baker(args);
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(
            text.contains(message),
            "{args:?}: output {text:?} lacks {message:?}"
        );
    }
    assert!(!dir.exists(), "a rejected run writes nothing");
}

#[test]
fn eval_prints_one_row_in_the_simulator_conventions() {
    let base = [
        "eval",
        "--albedo",
        "0.6",
        "--g",
        "0.5",
        "--eta",
        "1.3",
        "--theta-i",
        "0",
        "--r",
        "1",
        "--theta-s",
        "135",
        "--theta-o",
        "30",
        "--phi-o",
        "160",
    ];
    let parse = |args: &[&str]| -> [f64; 2] {
        let out = baker(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert_eq!(lines[0], "double,multiple");
        let v: Vec<f64> = lines[1].split(',').map(|x| x.parse().unwrap()).collect();
        [v[0], v[1]]
    };
    let kernel = parse(&base);
    let exact = parse(&[&base[..], &["--exact"]].concat());
    // Same multiple column; the double columns are the model and the reference, both positive
    // and finite (their agreement is measured by `baker double-accuracy`, not asserted here).
    assert_eq!(kernel[1], exact[1]);
    for v in [kernel[0], exact[0], kernel[1]] {
        assert!(v.is_finite() && v > 0.0, "{v}");
    }
    let mut grazing = base;
    grazing[14] = "95";
    let bad = baker(&grazing);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("theta-o"));
}
