//! `cargo xtask gallery`: the pictures of docs/gallery, made by the release `icvt` binary.
//!
//! Each picture is one `icvt` command line (printed as it runs, and listed in
//! docs/gallery/README.md). The CVT cells and the remeshed dual use the shared mesh
//! `bunny.obj` when `<workspace>/../shared/meshes` exists, else the `genus3` fixture; the
//! open scan is the shared `face_open.obj`, left out where it is missing.

use anyhow::{Context, Result, bail, ensure};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The workspace root.
pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

/// The default output folder: `<workspace>/docs/gallery`.
pub fn default_dir() -> PathBuf {
    root().join("docs").join("gallery")
}

/// One command of the gallery: the `icvt` arguments, with `{out}` standing for the output
/// folder and `{tmp}` for a scratch folder.
struct Step {
    what: &'static str,
    args: Vec<String>,
}

fn step(what: &'static str, args: &[&str]) -> Step {
    Step {
        what,
        args: args.iter().map(|s| s.to_string()).collect(),
    }
}

/// Builds the release `icvt` binary of the workspace at `root` and returns its path.
pub(crate) fn build_icvt(root: &Path) -> Result<PathBuf> {
    let status = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(["build", "--release", "-p", "cvt-cli", "--bin", "icvt"])
        .current_dir(root)
        .status()
        .context("running cargo build")?;
    ensure!(status.success(), "building icvt failed");
    Ok(root.join("target/release/icvt"))
}

/// Builds `icvt` (release) and runs every step; `meshes` overrides the shared mesh folder.
pub fn run(out: &Path, meshes: Option<PathBuf>) -> Result<()> {
    let root = root();
    let icvt = build_icvt(&root)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let tmp = std::env::temp_dir().join(format!("icvt-gallery-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;

    let shared = meshes.unwrap_or_else(|| root.join("../shared/meshes"));
    let bunny = shared.join("bunny.obj");
    let (model, model_args): (String, &[&str]) = if bunny.is_file() {
        (
            bunny.display().to_string(),
            &["--view", "20,15", "--zoom", "1.05"],
        )
    } else {
        eprintln!(
            "note: {} not found: using the genus3 fixture for the cells and the dual",
            bunny.display()
        );
        (
            "fixtures/genus3.obj".to_string(),
            &["--up", "z", "--view", "30,35"],
        )
    };
    let fx = |name: &str| format!("fixtures/{name}");
    let mut steps = vec![
        step(
            "CVT of the model (L-BFGS), its dual with irregular vertices marked",
            &[
                "remesh",
                &model,
                "--sites",
                "500",
                "--init",
                "fps",
                "--max-iter",
                "60",
                "--out",
                "{tmp}/model_dual.obj",
                "--sites-out",
                "{tmp}/model_sites.csv",
                "--preview",
                "{out}/model_remesh.png",
                "--size",
                "480x480",
                "--quiet",
            ],
        ),
        step(
            "the CVT cells of those sites",
            &[
                "voronoi",
                &model,
                "--sites",
                "{tmp}/model_sites.csv",
                "--out",
                "{tmp}/model_cells.glb",
                "--preview",
                "{out}/model_cells.png",
                "--size",
                "480x480",
            ],
        ),
        step(
            "spring: the remeshed turns stay apart (close-up)",
            &[
                "remesh",
                &fx("spring.obj"),
                "--sites",
                "900",
                "--init",
                "fps",
                "--max-iter",
                "40",
                "--out",
                "{tmp}/spring_dual.obj",
                "--preview",
                "{out}/spring_remesh.png",
                "--up",
                "z",
                "--view",
                "30,20",
                "--zoom",
                "1.5",
                "--size",
                "480x480",
                "--quiet",
            ],
        ),
        step(
            "an open surface keeps its boundary loops",
            &[
                "remesh",
                &fx("sphere_holes.obj"),
                "--sites",
                "500",
                "--max-iter",
                "60",
                "--out",
                "{tmp}/holes_dual.obj",
                "--preview",
                "{out}/open_remesh.png",
                "--view",
                "30,65",
                "--size",
                "480x480",
                "--quiet",
            ],
        ),
        step(
            "a box keeps its creases",
            &[
                "remesh",
                &fx("box_jittered.obj"),
                "--sites",
                "500",
                "--creases",
                "60",
                "--max-iter",
                "80",
                "--out",
                "{tmp}/box_dual.obj",
                "--preview",
                "{out}/box_creases.png",
                "--view",
                "35,25",
                "--size",
                "480x480",
                "--quiet",
            ],
        ),
        step(
            "exact geodesic distance from one vertex, with iso-lines",
            &[
                "geodesic",
                &fx("torus.obj"),
                "--source",
                "v:0",
                "--preview",
                "{out}/torus_geodesic.png",
                "--up",
                "z",
                "--view",
                "20,50",
                "--iso",
                "12",
                "--size",
                "480x480",
            ],
        ),
        step(
            "L-BFGS against Lloyd at equal diagram evaluations",
            &[
                "remesh",
                &fx("double_torus.obj"),
                "--sites",
                "400",
                "--method",
                "both",
                "--max-iter",
                "40",
                "--out",
                "{tmp}/dt.obj",
                "--plot",
                "{out}/lbfgs_vs_lloyd.svg",
                "--quiet",
            ],
        ),
    ];
    // The open scan, a shared mesh: left out (with a note) where the folder is missing.
    let face = shared.join("face_open.obj");
    if face.is_file() {
        steps.insert(
            4,
            step(
                "an open scan keeps its jagged border",
                &[
                    "remesh",
                    &face.display().to_string(),
                    "--sites",
                    "500",
                    "--out",
                    "{tmp}/face_dual.obj",
                    "--preview",
                    "{out}/open_scan.png",
                    "--view",
                    "200,15",
                    "--size",
                    "480x480",
                    "--quiet",
                ],
            ),
        );
    } else {
        eprintln!("note: {} not found: no open_scan.png", face.display());
    }
    for s in &mut steps {
        for a in &mut s.args {
            *a = a
                .replace("{out}", &out.display().to_string())
                .replace("{tmp}", &tmp.display().to_string());
        }
        if s.args.iter().any(|a| a == &model) && s.args[0] != "geodesic" {
            s.args.extend(model_args.iter().map(|a| a.to_string()));
        }
    }
    let total = Instant::now();
    for s in &steps {
        println!("{}:\n  icvt {}", s.what, s.args.join(" "));
        let t = Instant::now();
        let status = Command::new(&icvt)
            .args(&s.args)
            .current_dir(&root)
            .stdout(std::process::Stdio::null())
            .status()
            .with_context(|| format!("running {}", icvt.display()))?;
        // Exit 3: the output was written but the dual has problems; still a picture.
        if !(status.success() || status.code() == Some(3)) {
            bail!("icvt {} failed: {status}", s.args.join(" "));
        }
        println!("  {:.1} s", t.elapsed().as_secs_f64());
    }
    let _ = std::fs::remove_dir_all(&tmp);
    let mut size = 0;
    for e in std::fs::read_dir(out)? {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.ends_with(".png") || name.ends_with(".svg") {
            size += e.metadata()?.len();
        }
    }
    println!(
        "wrote the gallery to {} ({} KB of pictures) in {:.1} s",
        out.display(),
        size / 1024,
        total.elapsed().as_secs_f64()
    );
    Ok(())
}
