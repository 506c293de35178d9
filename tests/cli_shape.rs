//! `axode shape` end to end: the JSON keys the issue names, agreement with an independent
//! constant-curvature formula, obstacles, and bad input.

use std::process::Command;

const ROBOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/robots/bajo2012.toml");

fn shape(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_axode"))
        .arg("shape")
        .args(["--robot", ROBOT])
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_shape_json_has_the_named_keys_and_matches_the_circle() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("shape.json");
    let (ok, stdout, stderr) = shape(&[
        "--psi-deg=60,30,90,0,90,0",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("segment 1"), "{stdout}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let seg = &doc["segments"][0];
    assert_eq!(seg["segment"], 1);
    let p: Vec<f64> = seg["end_disk"]["position_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let q: Vec<f64> = seg["end_disk"]["quaternion_wxyz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(q.len(), 4);
    assert!(
        seg["model_end_disk"]["position_m"].is_array()
            && seg["model_end_disk"]["quaternion_wxyz"].is_array()
    );
    assert_eq!(seg["gap_angles_rad"].as_array().unwrap().len(), 7);
    // Independent closed form: Θ = 30°, δ = 30°, L = 50 mm; the tip at Rz(−δ)(L/Θ)[1−cosΘ, 0, sinΘ].
    let (th, d, l) = (30f64.to_radians(), 30f64.to_radians(), 0.05);
    let r = l / th;
    let local = [r * (1.0 - th.cos()), 0.0, r * th.sin()];
    let want = [d.cos() * local[0], -d.sin() * local[0], local[2]];
    let err =
        ((p[0] - want[0]).powi(2) + (p[1] - want[1]).powi(2) + (p[2] - want[2]).powi(2)).sqrt();
    assert!(err < 0.5e-3, "end disk {p:?} vs {want:?}");
    // Its orientation: the bending rotation about Rz(−δ)ŷ by Θ, i.e. w = cos(Θ/2).
    assert!(
        (q[0].abs() - (th / 2.0).cos()).abs() < 0.5f64.to_radians(),
        "{q:?}"
    );
}

#[test]
fn an_obstacle_is_reported_as_a_contact() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("shape.json");
    let (ok, stdout, stderr) = shape(&[
        "--psi-deg=45,0,90,0,90,0",
        "--obstacle",
        r#"kind = "rod", name = "rod, left", a_mm = [12, -30, 34], b_mm = [12, 30, 34], radius_mm = 3"#,
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("contact: segment 1 disk 5 touches rod, left"),
        "{stdout}"
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["contacts"][0]["disk"], 5);
}

#[test]
fn bad_commands_are_refused_with_a_reason() {
    let (ok, _, stderr) = shape(&["--psi-deg=45,0"]);
    assert!(!ok && stderr.contains("6 numbers"), "{stderr}");
    // The obstacle syntax is a scene's: its kinds, keys and checks, located in the table.
    let (ok, _, stderr) = shape(&["--psi-deg=45,0,90,0,90,0", "--obstacle", r#"kind = "cone""#]);
    assert!(
        !ok && stderr.contains("--obstacle 1:1:8") && stderr.contains("half-space"),
        "{stderr}"
    );
    let table = r#"kind = "sphere", center_mm = [0, 0, 40], radius_mm = -1"#;
    let (ok, _, stderr) = shape(&["--psi-deg=45,0,90,0,90,0", "--obstacle", table]);
    assert!(
        !ok && stderr.contains("obstacle[1].radius_mm") && stderr.contains("--obstacle 1:1:"),
        "{stderr}"
    );
    let table = r#"hit = { segment = 1, disk = 3, at_s = 1.0 }"#;
    let (ok, _, stderr) = shape(&["--psi-deg=45,0,90,0,90,0", "--obstacle", table]);
    assert!(!ok && stderr.contains("explicit kind"), "{stderr}");
    // An output that cannot be written is refused before the simulation runs.
    let (ok, _, stderr) = shape(&["--psi-deg=45,0,90,0,90,0", "--json", "/no/such/dir/s.json"]);
    assert!(!ok && stderr.contains("/no/such/dir/s.json"), "{stderr}");
    let (ok, _, stderr) = shape(&["--psi-deg=45,0,90,0,90,0", "--dt-s", "0"]);
    assert!(!ok && stderr.contains("dt_s"), "{stderr}");
}
