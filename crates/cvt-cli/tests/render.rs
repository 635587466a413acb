//! Pictures and plots: `icvt render`, the `--preview` of `voronoi`, `geodesic` and
//! `remesh`, `remesh --plot`, coloured cell exports, and the errors of the view options.
//! The PNGs are decoded and their content checked: not blank, plausible silhouette,
//! the cell colours present, a colour gradient with iso-lines.

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use tiny_skia::Pixmap;

mod common;
use common::{icvt, s};
use test_support::fixture_path;

fn ok(args: &[&str]) -> String {
    let (code, out, err) = icvt(args);
    assert_eq!(code, 0, "icvt {args:?}\nstdout: {out}\nstderr: {err}");
    out
}

/// The opaque RGB pixels of a PNG.
fn pixels(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let img = Pixmap::load_png(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let px = img
        .pixels()
        .iter()
        .map(|p| {
            assert_eq!(p.alpha(), 255, "the picture is opaque");
            [p.red(), p.green(), p.blue()]
        })
        .collect();
    (img.width(), img.height(), px)
}

const BACKGROUND: [u8; 3] = [255, 255, 255];

/// Share of pixels that are not background.
fn coverage(px: &[[u8; 3]]) -> f64 {
    px.iter().filter(|&&p| p != BACKGROUND).count() as f64 / px.len() as f64
}

/// The cell palette of `icvt voronoi` (crates/cvt-cli/src/voronoi.rs).
const PALETTE: [[u8; 3]; 12] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [188, 189, 34],
    [23, 190, 207],
    [174, 199, 232],
    [255, 187, 120],
    [152, 223, 138],
];

/// Pixels per palette colour: a pixel counts for colour c when it is c scaled by a
/// shading factor in 0.45..=1 (the headlight), within a few units per channel.
fn palette_counts(px: &[[u8; 3]]) -> HashMap<usize, usize> {
    let mut counts = HashMap::new();
    for p in px {
        let pf = p.map(f64::from);
        for (i, c) in PALETTE.iter().enumerate() {
            let cf = c.map(f64::from);
            let k = (pf[0] * cf[0] + pf[1] * cf[1] + pf[2] * cf[2])
                / (cf[0] * cf[0] + cf[1] * cf[1] + cf[2] * cf[2]);
            if !(0.45..=1.02).contains(&k) {
                continue;
            }
            if (0..3).all(|j| (pf[j] - k * cf[j]).abs() <= 4.0) {
                *counts.entry(i).or_insert(0) += 1;
                break;
            }
        }
    }
    counts
}

fn visible_cell_colours(px: &[[u8; 3]]) -> usize {
    palette_counts(px).values().filter(|&&n| n >= 30).count()
}

#[test]
fn voronoi_preview_shows_every_cell_colour_bisectors_and_a_plausible_silhouette() {
    let dir = tempfile::tempdir().unwrap();
    let (one, four) = (dir.path().join("one.png"), dir.path().join("four.png"));
    let cells = dir.path().join("cells.ply");
    let out = ok(&[
        "voronoi",
        s(&fixture_path("icosphere.obj")),
        "--sites",
        "12",
        "--out",
        s(&cells),
        "--preview",
        s(&one),
        "--size",
        "400x300",
        "--json",
    ]);
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["colors"], 12, "twelve cells, twelve colours");
    let (w, h, px) = pixels(&one);
    assert_eq!((w, h), (400, 300));
    let cover = coverage(&px);
    assert!((0.2..0.9).contains(&cover), "silhouette covers {cover}");
    let seen = visible_cell_colours(&px);
    assert!(seen >= 7, "{seen} cell colours seen from the default view");
    // Bisectors and sites: dark pixels inside the silhouette.
    let dark = px.iter().filter(|p| p.iter().all(|&c| c < 60)).count();
    assert!(dark > 200, "{dark} dark pixels");

    ok(&[
        "voronoi",
        s(&fixture_path("icosphere.obj")),
        "--sites",
        "12",
        "--out",
        s(&cells),
        "--preview",
        s(&four),
        "--views",
        "4",
        "--size",
        "600x600",
    ]);
    let (_, _, px4) = pixels(&four);
    assert_eq!(visible_cell_colours(&px4), 12, "{:?}", palette_counts(&px4));
    // Four panels: the top-left and bottom-right quarters both show the sphere.
    let quarter = |x0: usize, y0: usize| {
        let mut n = 0;
        for y in y0..y0 + 300 {
            for x in x0..x0 + 300 {
                n += usize::from(px4[y * 600 + x] != BACKGROUND);
            }
        }
        n as f64 / 90_000.0
    };
    for (x, y) in [(0, 0), (300, 0), (0, 300), (300, 300)] {
        let c = quarter(x, y);
        assert!((0.2..0.9).contains(&c), "panel at {x},{y} covers {c}");
    }
}

#[test]
fn voronoi_cells_as_glb_carry_one_colour_per_piece() {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("cells.glb");
    ok(&[
        "voronoi",
        s(&fixture_path("icosphere.obj")),
        "--sites",
        "12",
        "--out",
        s(&glb),
    ]);
    let (doc, buffers, _) = gltf::import(&glb).unwrap();
    let mut colours = BTreeSet::new();
    let mut vertices = 0;
    for mesh in doc.meshes() {
        for prim in mesh.primitives() {
            let reader = prim.reader(|b| Some(&buffers[b.index()]));
            let c: Vec<[u8; 3]> = reader
                .read_colors(0)
                .expect("COLOR_0")
                .into_rgb_u8()
                .collect();
            let n = reader.read_positions().unwrap().count();
            assert_eq!(c.len(), n);
            // Unwelded: each triangle's three corners have the same colour.
            let idx: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
            for t in idx.chunks(3) {
                assert_eq!(c[t[0] as usize], c[t[1] as usize]);
                assert_eq!(c[t[0] as usize], c[t[2] as usize]);
            }
            vertices += n;
            colours.extend(c);
        }
    }
    assert!(vertices > 0);
    assert_eq!(colours.len(), 12, "{colours:?}");
}

#[test]
fn geodesic_preview_is_a_colour_gradient_with_iso_lines() {
    let dir = tempfile::tempdir().unwrap();
    let (with, without) = (dir.path().join("iso.png"), dir.path().join("plain.png"));
    let args = |p: &Path, iso: &str| {
        ok(&[
            "geodesic",
            s(&fixture_path("torus.obj")),
            "--source",
            "v:0",
            "--preview",
            s(p),
            "--iso",
            iso,
            "--size",
            "320x320",
        ])
    };
    args(&with, "10");
    args(&without, "0");
    let (_, _, a) = pixels(&with);
    let (_, _, b) = pixels(&without);
    let distinct: BTreeSet<[u8; 3]> = b.iter().copied().collect();
    assert!(distinct.len() > 300, "{} distinct colours", distinct.len());
    let cover = coverage(&b);
    assert!((0.2..0.9).contains(&cover), "silhouette covers {cover}");
    let dark = |px: &[[u8; 3]]| px.iter().filter(|p| p.iter().all(|&c| c < 25)).count();
    let (da, db) = (dark(&a), dark(&b));
    assert!(
        da > db + 300,
        "iso-lines: {da} dark pixels with, {db} without"
    );
}

#[test]
fn remesh_preview_plot_and_marked_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.ply");
    let preview = dir.path().join("remesh.png");
    let plot = dir.path().join("plot.svg");
    let cells = dir.path().join("cells.glb");
    let (code, stdout, stderr) = icvt(&[
        "remesh",
        s(&fixture_path("icosphere.obj")),
        "--sites",
        "80",
        "--method",
        "both",
        "--max-iter",
        "8",
        "--out",
        s(&out),
        "--mark-irregular",
        "--preview",
        s(&preview),
        "--plot",
        s(&plot),
        "--cells-out",
        s(&cells),
        "--size",
        "300x300",
        "--quiet",
    ]);
    assert!(code == 0 || code == 3, "{code}\n{stdout}\n{stderr}");
    let (_, _, px) = pixels(&preview);
    let cover = coverage(&px);
    assert!((0.2..0.9).contains(&cover), "silhouette covers {cover}");
    // Wireframe: many dark pixels; shaded grey surface between them.
    let dark = px.iter().filter(|p| p.iter().all(|&c| c < 70)).count();
    let grey = px
        .iter()
        .filter(|p| p[0] == p[1] && p[1] == p[2] && (100..=200).contains(&p[0]))
        .count();
    assert!(dark > 1000 && grey > 5000, "dark {dark}, grey {grey}");

    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("Lloyd") && svg.contains("L-BFGS"), "both runs");
    assert!(svg.contains("diagram evaluations"));
    assert!(
        svg.matches("<polyline").count() >= 4,
        "two charts, two lines each"
    );

    let bytes = std::fs::read(&out).unwrap();
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(400)]).into_owned();
    assert!(head.contains("property uchar red"), "{head}");
    assert!(head.contains("property int valence"), "{head}");
    assert!(std::fs::metadata(&cells).unwrap().len() > 1000);
    assert_no_temporaries(dir.path());
}

#[test]
fn remesh_plot_as_png_has_both_runs_and_readable_labels() {
    let dir = tempfile::tempdir().unwrap();
    let plot = dir.path().join("plot.png");
    let (code, stdout, stderr) = icvt(&[
        "remesh",
        s(&fixture_path("icosphere.obj")),
        "--sites",
        "40",
        "--method",
        "both",
        "--max-iter",
        "4",
        "--out",
        s(&dir.path().join("out.obj")),
        "--plot",
        s(&plot),
        "--quiet",
    ]);
    assert!(code == 0 || code == 3, "{code}\n{stdout}\n{stderr}");
    let (w, h, px) = pixels(&plot);
    assert_eq!((w, h), (800, 940), "three charts");
    // The two runs' colours (Tableau blue for Lloyd, orange for L-BFGS) draw the curves.
    let count = |c: [u8; 3]| px.iter().filter(|p| **p == c).count();
    let (blue, orange) = (count([31, 119, 180]), count([255, 127, 14]));
    assert!(blue > 200 && orange > 200, "blue {blue}, orange {orange}");
    // The title band holds nothing but the title's glyphs: dark pixels there mean text
    // was rasterised from the embedded font.
    let title_dark = px[..(w * 28) as usize]
        .iter()
        .filter(|p| p.iter().all(|&c| c < 110))
        .count();
    assert!(
        title_dark > 100,
        "{title_dark} dark pixels in the title band"
    );
    assert_no_temporaries(dir.path());
}

#[test]
fn render_any_mesh_plain_with_file_colours_or_a_scalar() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain.png");
    ok(&[
        "render",
        s(&fixture_path("spring.obj")),
        "--out",
        s(&plain),
        "--size",
        "240x200",
        "--up",
        "z",
        "--wireframe",
    ]);
    let (w, h, px) = pixels(&plain);
    assert_eq!((w, h), (240, 200));
    let cover = coverage(&px);
    assert!((0.1..0.9).contains(&cover), "spring covers {cover}");
    assert!(
        px.iter().all(|p| p[0] == p[1] && p[1] == p[2]),
        "plain grey"
    );

    // The cells PLY written by voronoi keeps its face colours through `render`.
    let cells = dir.path().join("cells.ply");
    ok(&[
        "voronoi",
        s(&fixture_path("icosphere.obj")),
        "--sites",
        "12",
        "--out",
        s(&cells),
    ]);
    let coloured = dir.path().join("cells.png");
    ok(&[
        "render",
        s(&cells),
        "--out",
        s(&coloured),
        "--size",
        "300x300",
        "--views",
        "4",
    ]);
    let (_, _, px) = pixels(&coloured);
    assert_eq!(visible_cell_colours(&px), 12);

    // A scalar per vertex: the geodesic CSV.
    let csv = dir.path().join("d.csv");
    ok(&[
        "geodesic",
        s(&fixture_path("flat_grid.obj")),
        "--source",
        "v:0",
        "--out",
        s(&csv),
    ]);
    let scalar = dir.path().join("scalar.png");
    ok(&[
        "render",
        s(&fixture_path("flat_grid.obj")),
        "--scalar",
        s(&csv),
        "--out",
        s(&scalar),
        "--size",
        "200x200",
        "--up",
        "z",
        "--view",
        "0,90",
    ]);
    let (_, _, px) = pixels(&scalar);
    let distinct: BTreeSet<[u8; 3]> = px.iter().copied().collect();
    assert!(distinct.len() > 200, "{}", distinct.len());
    let cover = coverage(&px);
    assert!(
        cover > 0.5,
        "a grid seen from above fills the frame: {cover}"
    );
}

#[test]
fn bad_view_options_exit_1_with_a_clear_message_and_leave_the_target_alone() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("keep.png");
    std::fs::write(&target, b"old").unwrap();
    let mesh = fixture_path("icosphere.obj");
    for (opt, value, says) in [
        ("--size", "800", "WIDTHxHEIGHT"),
        ("--size", "0x100", "16 to 4096"),
        ("--size", "99999x10", "16 to 4096"),
        ("--view", "10", "AZIMUTH,ELEVATION"),
        ("--view", "10,100", "elevation"),
        ("--view", "a,b", "AZIMUTH,ELEVATION"),
        ("--views", "0", "1 to 16"),
        ("--zoom", "0", "0.1 to 100"),
    ] {
        let (code, _, err) = icvt(&["render", s(&mesh), "--out", s(&target), opt, value]);
        assert_eq!(code, 1, "{opt} {value}: {err}");
        assert!(
            err.contains(opt) && err.contains(says),
            "{opt} {value}: {err}"
        );
        let (code, _, err) = icvt(&[
            "voronoi",
            s(&mesh),
            "--sites",
            "5",
            "--out",
            s(&dir.path().join("c.ply")),
            "--preview",
            s(&target),
            opt,
            value,
        ]);
        assert_eq!(code, 1, "voronoi {opt} {value}: {err}");
        assert!(err.contains(opt), "{err}");
    }
    assert_eq!(std::fs::read(&target).unwrap(), b"old");

    let (code, _, err) = icvt(&["render", s(&mesh), "--out", s(&dir.path().join("x.jpg"))]);
    assert_eq!(code, 1);
    assert!(err.contains(".png"), "{err}");
    let (code, _, err) = icvt(&[
        "remesh",
        s(&mesh),
        "--sites",
        "10",
        "--out",
        s(&dir.path().join("o.obj")),
        "--plot",
        s(&dir.path().join("p.jpg")),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains(".svg or .png"), "{err}");
    // An unwritable target: exit 1, nothing left behind.
    let missing = dir.path().join("no/such/dir/x.png");
    let (code, _, err) = icvt(&["render", s(&mesh), "--out", s(&missing)]);
    assert_eq!(code, 1, "{err}");
    assert!(!missing.exists());
    assert_no_temporaries(dir.path());
}

#[test]
fn pictures_are_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
    for p in [&a, &b] {
        ok(&[
            "render",
            s(&fixture_path("genus3.obj")),
            "--out",
            s(p),
            "--size",
            "128x96",
        ]);
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

fn assert_no_temporaries(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with(".icvt-"), "temporary file {name} left");
    }
}
