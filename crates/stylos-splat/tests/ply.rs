//! PLY read/write: lossless round trips, other tools' layouts, malformed files, and a check of our
//! files with Python's `plyfile` where it is installed.
use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng, rngs::StdRng};
use stylos_splat::ply::{
    NonFinitePolicy, PlyError, ReadOptions, encode_ply, read_ply, read_ply_bytes, read_ply_with,
    write_ply,
};
use stylos_splat::scene::{GaussianScene, sh_coeffs};

/// A fresh folder for one test, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn join(&self, name: impl AsRef<Path>) -> PathBuf {
        self.0.join(name)
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn dir(name: &str) -> TempDir {
    let d = std::env::temp_dir().join(format!("stylos-splat-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    TempDir(d)
}

fn random_scene(n: usize, sh_degree: u32, seed: u64) -> GaussianScene {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut v3 =
        |lo: f32, hi: f32| -> [f32; 3] { std::array::from_fn(|_| rng.random_range(lo..hi)) };
    let means = (0..n).map(|_| v3(-10.0, 10.0)).collect();
    let scales = (0..n).map(|_| v3(1e-4, 2.0)).collect();
    let sh = (0..n * sh_coeffs(sh_degree))
        .map(|_| v3(-1.0, 1.0))
        .collect();
    let mut rng = StdRng::seed_from_u64(seed + 1);
    let rotations = (0..n)
        .map(|_| {
            let q: [f32; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let norm = q.iter().map(|c| c * c).sum::<f32>().sqrt();
            q.map(|c| c / norm)
        })
        .collect();
    let opacities = (0..n).map(|_| rng.random_range(0.001..0.999)).collect();
    GaussianScene::new(means, scales, rotations, opacities, sh_degree, sh).unwrap()
}

fn assert_near(got: &[f32], want: &[f32], atol: f32, rtol: f32, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= atol + rtol * w.abs(),
            "{what}[{i}]: {g} vs {w}"
        );
    }
}

fn assert_same_scene(got: &GaussianScene, want: &GaussianScene) {
    assert_eq!(got.len(), want.len());
    assert_eq!(got.sh_degree, want.sh_degree);
    assert_eq!(got.means, want.means, "means are stored as float: exact");
    assert_eq!(got.sh, want.sh, "SH is stored as float: exact");
    assert_near(
        got.scales.as_flattened(),
        want.scales.as_flattened(),
        0.0,
        2e-6,
        "scales",
    );
    assert_near(&got.opacities, &want.opacities, 2e-7, 2e-6, "opacities");
    assert_near(
        got.rotations.as_flattened(),
        want.rotations.as_flattened(),
        2e-7,
        0.0,
        "rotations",
    );
}

#[test]
fn round_trip_is_lossless_for_every_sh_degree() {
    let d = dir("round_trip");
    for degree in 0..=3 {
        for n in [0, 1, 37] {
            let scene = random_scene(n, degree, 10 * n as u64 + degree as u64);
            let path = d.join(format!("deg{degree}_n{n}.ply"));
            write_ply(&path, &scene).unwrap();
            let back = read_ply(&path).unwrap();
            assert_same_scene(&back, &scene);
            let bytes = std::fs::read(&path).unwrap();
            assert_eq!(
                bytes,
                encode_ply(&scene).unwrap(),
                "write_ply and encode_ply agree"
            );
            let from_bytes = read_ply_bytes(&bytes, "memory", &ReadOptions::default()).unwrap();
            assert_eq!(from_bytes, back);
        }
    }
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        12,
        "no temporary files left"
    );
}

#[test]
fn writer_layout_is_the_standard_one() {
    let bytes = encode_ply(&random_scene(2, 1, 3)).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    let header = &text[..text.find("end_header\n").unwrap()];
    let props: Vec<&str> = header
        .lines()
        .filter_map(|l| l.strip_prefix("property float "))
        .collect();
    let mut want = vec![
        "x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2",
    ];
    let rest: Vec<String> = (0..9).map(|j| format!("f_rest_{j}")).collect();
    want.extend(rest.iter().map(|s| s.as_str()));
    want.extend([
        "opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3",
    ]);
    assert_eq!(props, want);
    assert!(header.starts_with("ply\nformat binary_little_endian 1.0\nelement vertex 2\n"));
    assert_eq!(
        bytes.len() - header.len() - "end_header\n".len(),
        2 * want.len() * 4
    );
}

#[test]
fn edge_values_are_clamped_and_stay_finite() {
    let d = dir("edges");
    let scene = GaussianScene::new(
        vec![[0.0; 3]; 3],
        vec![[0.0, 1.0, 1e-30], [1.0; 3], [1.0; 3]],
        vec![[0.0; 4], [2.0, 0.0, 0.0, 0.0], [0.0, 0.0, 3.0, 4.0]],
        vec![0.0, 1.0, 0.5],
        0,
        vec![[0.0; 3]; 3],
    )
    .unwrap();
    let path = d.join("edges.ply");
    write_ply(&path, &scene).unwrap();
    let back = read_ply(&path).unwrap();
    assert_near(
        &back.opacities,
        &[1e-6, 1.0 - 1e-6, 0.5],
        1e-9,
        1e-5,
        "opacities",
    );
    assert_near(&back.scales[0], &[1e-12, 1.0, 1e-12], 0.0, 1e-5, "scales");
    assert_eq!(
        back.rotations[0],
        [1.0, 0.0, 0.0, 0.0],
        "zero quaternion is written as identity"
    );
    assert_eq!(back.rotations[1], [1.0, 0.0, 0.0, 0.0]);
    assert_near(
        &back.rotations[2],
        &[0.0, 0.0, 0.6, 0.8],
        1e-7,
        0.0,
        "normalised",
    );
}

#[test]
fn write_is_atomic_and_failures_leave_nothing_behind() {
    let d = dir("atomic");
    let path = d.join("scene.ply");
    let first = random_scene(4, 0, 1);
    write_ply(&path, &first).unwrap();
    write_ply(&path, &random_scene(5, 2, 2)).unwrap();
    assert_eq!(read_ply(&path).unwrap().len(), 5, "replaced");
    let mut bad = random_scene(3, 0, 4);
    bad.means[1][0] = f32::NAN;
    let err = write_ply(&path, &bad).unwrap_err().to_string();
    assert!(
        err.starts_with(&path.display().to_string()) && err.contains("not finite"),
        "{err}"
    );
    assert_eq!(
        read_ply(&path).unwrap().len(),
        5,
        "a failed write keeps the old file"
    );
    let missing = d.join("no_such_dir").join("x.ply");
    let err = write_ply(&missing, &first).unwrap_err();
    assert!(
        matches!(err, PlyError::Write { .. }) && err.to_string().contains("x.ply"),
        "{err}"
    );
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        names,
        vec![std::ffi::OsString::from("scene.ply")],
        "no temporary files left"
    );
}

/// The 14 required properties, deg 0, in the standard order.
const BASE: [&str; 14] = [
    "x", "y", "z", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2",
    "rot_0", "rot_1", "rot_2", "rot_3",
];
const BASE_ROW: [f32; 14] = [
    1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 0.0, -1.0, -2.0, 0.0, 2.0, 0.0, 0.0, 0.0,
];

fn header(format: &str, count: &str, props: &[&str], extra: &str) -> String {
    let mut h = format!("ply\nformat {format} 1.0\ncomment test\n{extra}element vertex {count}\n");
    for p in props {
        h.push_str(&format!("property float {p}\n"));
    }
    h + "end_header\n"
}

fn binary_file(count: &str, props: &[&str], rows: &[&[f32]]) -> Vec<u8> {
    let mut bytes = header("binary_little_endian", count, props, "").into_bytes();
    for row in rows {
        bytes.extend(row.iter().flat_map(|v| v.to_le_bytes()));
    }
    bytes
}

/// Writes `bytes` as `name`, reads it, and checks for a one-line error that names the file and
/// contains `fragment`.
fn expect_error(d: &Path, name: &str, bytes: &[u8], fragment: &str) -> PlyError {
    let path = d.join(name);
    std::fs::write(&path, bytes).unwrap();
    let err = read_ply(&path).expect_err(name);
    let msg = err.to_string();
    assert!(!msg.contains('\n'), "{name}: not one line: {msg}");
    assert!(
        msg.starts_with(&path.display().to_string()),
        "{name}: no file name: {msg}"
    );
    assert!(
        msg.contains(fragment),
        "{name}: expected `{fragment}` in: {msg}"
    );
    err
}

#[test]
fn malformed_files_give_one_line_errors_naming_the_file() {
    let d = dir("malformed");
    let good = binary_file("1", &BASE, &[&BASE_ROW]);
    assert!(read_ply_bytes(&good, "good", &ReadOptions::default()).is_ok());

    let e = expect_error(
        &d,
        "not_ply.ply",
        b"hello world\nformat ascii 1.0\n",
        "not a PLY file",
    );
    assert!(matches!(e, PlyError::NotPly { .. }));
    expect_error(&d, "empty.ply", b"", "not a PLY file");
    let e = expect_error(
        &d,
        "trunc_header.ply",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 1\n",
        "truncated PLY header",
    );
    assert!(matches!(e, PlyError::TruncatedHeader { .. }));
    let e = expect_error(
        &d,
        "middle_endian.ply",
        header("binary_middle_endian", "0", &BASE, "").as_bytes(),
        "unsupported PLY format `binary_middle_endian 1.0`",
    );
    assert!(matches!(e, PlyError::UnsupportedFormat { .. }));
    let v2 = header("ascii", "0", &BASE, "").replace("ascii 1.0", "ascii 2.0");
    expect_error(
        &d,
        "version2.ply",
        v2.as_bytes(),
        "unsupported PLY format `ascii 2.0`",
    );

    let no_opacity: Vec<&str> = BASE
        .iter()
        .copied()
        .filter(|p| *p != "opacity" && *p != "rot_3")
        .collect();
    let e = expect_error(
        &d,
        "missing.ply",
        &binary_file("0", &no_opacity, &[]),
        "missing required vertex properties: opacity, rot_3",
    );
    assert!(matches!(e, PlyError::MissingProperties { .. }));
    expect_error(&d, "no_vertex.ply", b"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n", "no `vertex` element");

    let e = expect_error(
        &d,
        "absurd_count.ply",
        &binary_file("1000000000000000", &BASE, &[&BASE_ROW]),
        "claims 1000000000000000 rows",
    );
    assert!(matches!(e, PlyError::CountTooLarge { .. }));
    expect_error(
        &d,
        "absurd_ascii_count.ply",
        (header("ascii", "99999999999", &BASE, "") + "1 2 3\n").as_bytes(),
        "claims 99999999999 rows",
    );
    expect_error(
        &d,
        "bad_count.ply",
        &binary_file("-3", &BASE, &[]),
        "bad element count `-3`",
    );

    let mut truncated = binary_file("2", &BASE, &[&BASE_ROW, &BASE_ROW]);
    truncated.truncate(truncated.len() - 5);
    let e = expect_error(
        &d,
        "truncated.ply",
        &truncated,
        "claims 2 rows, so the data needs at least 112 bytes, but only 107 bytes follow the header (truncated file or wrong count)",
    );
    assert!(matches!(e, PlyError::CountTooLarge { .. }), "{e}");
    let e = expect_error(
        &d,
        "trailing.ply",
        &binary_file("1", &BASE, &[&BASE_ROW, &BASE_ROW]),
        "56 bytes after the last element",
    );
    assert!(matches!(e, PlyError::TrailingData { .. }));

    let ascii = header("ascii", "2", &BASE, "")
        + "1 2 3 0.1 0.2 0.3 0 -1 -1 -1 1 0 0 0\n1 2 3 0.1 abc 0.3 0 -1 -1 -1 1 0 0 0\n";
    let e = expect_error(
        &d,
        "bad_number.ply",
        ascii.as_bytes(),
        "line 21: bad number `abc` for `f_dc_1`",
    );
    assert!(matches!(e, PlyError::BadAscii { line: 21, .. }));
    let short = header("ascii", "1", &BASE, "") + "1.00000000 2.00000000 3.00000000 0.1 0.2\n";
    expect_error(
        &d,
        "short_line.ply",
        short.as_bytes(),
        "expected 14 values for a vertex, found 5",
    );
    let long = header("ascii", "1", &BASE, "") + "1 2 3 0.1 0.2 0.3 0 -1 -1 -1 1 0 0 0 7\n";
    expect_error(
        &d,
        "long_line.ply",
        long.as_bytes(),
        "more than the 14 values",
    );
    let short_ascii = header("ascii", "2", &BASE, "")
        + "1 2 3 0.1 0.2 0.3 0 -1 -1 -1 1 0 0 0\n"
        + &"\n".repeat(40);
    expect_error(
        &d,
        "ascii_truncated.ply",
        short_ascii.as_bytes(),
        "has 2 rows but the file ends in row 1",
    );

    let mut nan_row = BASE_ROW;
    nan_row[8] = f32::NAN;
    let e = expect_error(
        &d,
        "nan.ply",
        &binary_file("2", &BASE, &[&BASE_ROW, &nan_row]),
        "vertex 1: `scale_1` = NaN is not a finite number",
    );
    assert!(matches!(e, PlyError::BadValue { vertex: 1, .. }));
    let mut inf_row = BASE_ROW;
    inf_row[0] = f32::NEG_INFINITY;
    expect_error(
        &d,
        "inf.ply",
        &binary_file("1", &BASE, &[&inf_row]),
        "`x` = -inf is not a finite number",
    );
    let mut huge_scale = BASE_ROW;
    huge_scale[9] = 200.0;
    expect_error(
        &d,
        "scale_overflow.ply",
        &binary_file("1", &BASE, &[&huge_scale]),
        "`scale_2` = 200 is too large a log scale",
    );

    let mut non_utf8 = b"ply\nformat binary_little_endian 1.0\ncomment caf\xe9\n".to_vec();
    non_utf8.extend_from_slice(&good[b"ply\nformat binary_little_endian 1.0\n".len()..]);
    let e = expect_error(
        &d,
        "non_utf8.ply",
        &non_utf8,
        "header line 3 is not UTF-8 text",
    );
    assert!(matches!(e, PlyError::NonUtf8Header { line: 3, .. }));

    let list = header("binary_little_endian", "0", &BASE, "")
        .replace("end_header", "property list uchar int idx\nend_header");
    let e = expect_error(
        &d,
        "list_in_vertex.ply",
        list.as_bytes(),
        "vertex property `idx` is a list",
    );
    assert!(matches!(e, PlyError::ListInVertex { .. }));

    let mut rest10: Vec<String> = BASE.iter().map(|s| s.to_string()).collect();
    rest10.extend((0..10).map(|j| format!("f_rest_{j}")));
    let rest10: Vec<&str> = rest10.iter().map(|s| s.as_str()).collect();
    expect_error(
        &d,
        "rest10.ply",
        &binary_file("0", &rest10, &[]),
        "10 f_rest properties; expected 0, 9, 24 or 45",
    );
    let mut gap: Vec<String> = BASE.iter().map(|s| s.to_string()).collect();
    gap.extend((0..9).map(|j| format!("f_rest_{}", if j == 4 { 40 } else { j })));
    let gap: Vec<&str> = gap.iter().map(|s| s.as_str()).collect();
    expect_error(
        &d,
        "rest_gap.ply",
        &binary_file("0", &gap, &[]),
        "f_rest_4 is missing",
    );

    let unknown_type =
        header("ascii", "0", &BASE, "").replace("property float x\n", "property quad x\n");
    expect_error(
        &d,
        "unknown_type.ply",
        unknown_type.as_bytes(),
        "header line 5: unknown property type `quad`",
    );
    expect_error(
        &d,
        "prop_first.ply",
        b"ply\nformat ascii 1.0\nproperty float x\nend_header\n",
        "header line 3: property before any element",
    );
    let dup = header("ascii", "0", &BASE, "").replace("property float y\n", "property float x\n");
    expect_error(&d, "dup_prop.ply", dup.as_bytes(), "second property `x`");
    expect_error(
        &d,
        "no_format.ply",
        b"ply\nelement vertex 0\nend_header\n",
        "no `format` line",
    );
    expect_error(
        &d,
        "unknown_keyword.ply",
        b"ply\nformat ascii 1.0\nvertices 3\nend_header\n",
        "unknown keyword `vertices`",
    );

    // A list element after the vertices whose rows run past the end of the file.
    let face = header("binary_little_endian", "1", &BASE, "").replace(
        "end_header",
        "element face 2\nproperty list uchar int vertex_indices\nend_header",
    );
    let mut face = face.into_bytes();
    face.extend(BASE_ROW.iter().flat_map(|v| v.to_le_bytes()));
    face.extend([3u8, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 0]);
    expect_error(
        &d,
        "face_truncated.ply",
        &face,
        "element `face` has 2 rows but the file ends in row 1",
    );
    let neg = header("binary_little_endian", "0", &BASE, "").replace(
        "end_header",
        "element face 1\nproperty list char int idx\nend_header",
    );
    let mut neg = neg.into_bytes();
    neg.push(0xff);
    expect_error(&d, "negative_list.ply", &neg, "negative list length -1");
}

#[test]
fn nan_rows_can_be_dropped_instead() {
    let mut nan_row = BASE_ROW;
    nan_row[4] = f32::NAN;
    let bytes = binary_file("3", &BASE, &[&BASE_ROW, &nan_row, &BASE_ROW]);
    let drop = ReadOptions {
        non_finite: NonFinitePolicy::Drop,
    };
    let scene = read_ply_bytes(&bytes, "nan", &drop).unwrap();
    assert_eq!(scene.len(), 2);
    assert!(scene.validate().is_ok());
    let d = dir("nan_drop");
    std::fs::write(d.join("nan.ply"), &bytes).unwrap();
    assert_eq!(read_ply_with(d.join("nan.ply"), &drop).unwrap().len(), 2);
}

/// Expected activated values of BASE_ROW.
fn check_base(scene: &GaussianScene, i: usize) {
    assert_eq!(scene.means[i], [1.0, 2.0, 3.0]);
    assert_eq!(scene.sh_of(i)[0], [0.1, 0.2, 0.3]);
    assert_eq!(scene.opacities[i], 0.5);
    assert_near(
        &scene.scales[i],
        &[(-1f32).exp(), (-2f32).exp(), 1.0],
        0.0,
        1e-6,
        "scales",
    );
    assert_eq!(scene.rotations[i], [1.0, 0.0, 0.0, 0.0]);
}

#[test]
fn reads_ascii_big_endian_and_mixed_types_in_header_order() {
    // Shuffled order, an ignored uchar and normals, doubles, and an element before the vertices.
    let props = [
        ("uchar", "red"),
        ("double", "rot_0"),
        ("float", "z"),
        ("float", "nx"),
        ("double", "x"),
        ("float", "y"),
        ("float", "f_dc_2"),
        ("float", "f_dc_0"),
        ("float", "f_dc_1"),
        ("short", "opacity"),
        ("float", "scale_0"),
        ("float", "scale_1"),
        ("int", "scale_2"),
        ("float", "rot_1"),
        ("float", "rot_2"),
        ("float", "rot_3"),
    ];
    let row: [f64; 16] = [
        255.0, 2.0, 3.0, 0.5, 1.0, 2.0, 0.3, 0.1, 0.2, 0.0, -1.0, -2.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let mut head = "ply\nformat FORMAT 1.0\nelement camera 2\nproperty list uint float m\nproperty int id\nelement vertex 2\n".to_string();
    for (t, n) in props {
        head.push_str(&format!("property {t} {n}\n"));
    }
    head.push_str(
        "element face 1\nproperty list uchar int vertex_indices\nproperty float w\nend_header\n",
    );
    for big in [false, true] {
        let mut b = head
            .replace(
                "FORMAT",
                if big {
                    "binary_big_endian"
                } else {
                    "binary_little_endian"
                },
            )
            .into_bytes();
        let put = |b: &mut Vec<u8>, bytes: Vec<u8>| {
            b.extend(if big {
                bytes.into_iter().rev().collect()
            } else {
                bytes
            })
        };
        // Camera rows: a list of 3 floats and an id, then an empty list and an id.
        put(&mut b, 3u32.to_le_bytes().to_vec());
        for v in [1.0f32, 2.0, 3.0] {
            put(&mut b, v.to_le_bytes().to_vec());
        }
        put(&mut b, 7i32.to_le_bytes().to_vec());
        put(&mut b, 0u32.to_le_bytes().to_vec());
        put(&mut b, 8i32.to_le_bytes().to_vec());
        for _ in 0..2 {
            for ((t, _), v) in props.iter().zip(row) {
                let bytes = match *t {
                    "uchar" => vec![v as u8],
                    "double" => v.to_le_bytes().to_vec(),
                    "short" => (v as i16).to_le_bytes().to_vec(),
                    "int" => (v as i32).to_le_bytes().to_vec(),
                    _ => (v as f32).to_le_bytes().to_vec(),
                };
                put(&mut b, bytes);
            }
        }
        b.push(2);
        for v in [0i32, 1] {
            put(&mut b, v.to_le_bytes().to_vec());
        }
        put(&mut b, 1.5f32.to_le_bytes().to_vec());
        let scene =
            read_ply_bytes(&b, "mixed", &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scene.len(), 2);
        assert_eq!(scene.sh_degree, 0);
        check_base(&scene, 0);
        check_base(&scene, 1);
    }
    // ASCII, with CRLF line ends, blank lines and an element after the vertices.
    let mut ascii = head.replace("FORMAT", "ascii").replace(
        "element camera 2\nproperty list uint float m\nproperty int id\n",
        "",
    );
    let line: Vec<String> = row.iter().map(|v| v.to_string()).collect();
    ascii.push_str(&format!(
        "{}\r\n\n{}\n3 0 1 2 1.5\n\n",
        line.join(" "),
        line.join("  ")
    ));
    let ascii = ascii.replace("end_header\n", "end_header\r\n");
    let scene = read_ply_bytes(ascii.as_bytes(), "ascii", &ReadOptions::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.len(), 2);
    check_base(&scene, 0);
    check_base(&scene, 1);
}

#[test]
fn f_rest_is_channel_major() {
    // Degree 1: K = 3 rest coefficients per channel; f_rest value = 10·c + j.
    let mut props: Vec<String> = BASE.iter().map(|s| s.to_string()).collect();
    props.extend((0..9).map(|j| format!("f_rest_{j}")));
    let props: Vec<&str> = props.iter().map(|s| s.as_str()).collect();
    let mut row = BASE_ROW.to_vec();
    row.extend((0..3).flat_map(|c| (0..3).map(move |j| (10 * c + j) as f32)));
    let scene = read_ply_bytes(
        &binary_file("1", &props, &[&row]),
        "rest",
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(scene.sh_degree, 1);
    assert_eq!(
        scene.sh_of(0),
        &[
            [0.1, 0.2, 0.3],
            [0.0, 10.0, 20.0],
            [1.0, 11.0, 21.0],
            [2.0, 12.0, 22.0]
        ]
    );
}

/// Writes scenes with our writer, dumps their values as JSON, and lets `plyfile_check.py` compare.
#[test]
fn plyfile_reads_our_files() {
    let has_plyfile = std::process::Command::new("python3")
        .args(["-c", "import plyfile"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_plyfile {
        println!("skipping the plyfile check: python3 with the `plyfile` package is not available");
        return;
    }
    let d = dir("plyfile");
    let mut args = vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/plyfile_check.py")];
    for degree in 0..=3 {
        let scene = random_scene(if degree == 0 { 1 } else { 9 }, degree, 77 + degree as u64);
        let ply = d.join(format!("deg{degree}.ply"));
        write_ply(&ply, &scene).unwrap();
        let json = d.join(format!("deg{degree}.json"));
        std::fs::write(&json, scene_json(&scene)).unwrap();
        args.extend([ply, json]);
    }
    let out = std::process::Command::new("python3")
        .args(&args)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "plyfile_check.py failed:\n{text}");
    assert_eq!(
        text.lines().filter(|l| l.starts_with("ok ")).count(),
        4,
        "{text}"
    );
}

/// The activated values, as JSON (Rust's float formatting is valid JSON and round-trips).
fn scene_json(s: &GaussianScene) -> String {
    fn list<T: AsRef<[f32]>>(rows: &[T]) -> String {
        let rows: Vec<String> = rows
            .iter()
            .map(|r| {
                format!(
                    "[{}]",
                    r.as_ref()
                        .iter()
                        .map(|v| format!("{v:?}"))
                        .collect::<Vec<_>>()
                        .join(",")
                )
            })
            .collect();
        format!("[{}]", rows.join(","))
    }
    let opacities: Vec<[f32; 1]> = s.opacities.iter().map(|&o| [o]).collect();
    format!(
        "{{\"sh_degree\":{},\"means\":{},\"scales\":{},\"rotations\":{},\"opacities\":{},\"sh\":{}}}",
        s.sh_degree,
        list(&s.means),
        list(&s.scales),
        list(&s.rotations),
        list(&opacities),
        list(&s.sh)
    )
}
