//! Sites for the Voronoi and remeshing commands: reading a sites file (the format of
//! [`halfedge::io::sites`]), and the `--sites FILE_OR_COUNT` argument that chooses between
//! it and random sites ([`halfedge::sampling::random_sites`]).

use anyhow::Context;
use halfedge::io::sites::parse_sites;
use halfedge::sampling::random_sites;
use halfedge::{IntrinsicGeometry, Mesh, SurfacePoint};
use std::path::Path;

/// Largest number of random sites `--sites COUNT` accepts.
pub(crate) const MAX_RANDOM_SITES: usize = 10_000_000;

/// Reads a sites file ([`halfedge::io::sites`] gives the format).
///
/// # Errors
/// When the file cannot be read, and as [`parse_sites`], naming the file.
pub(crate) fn parse_sites_file(path: &Path, mesh: &Mesh) -> anyhow::Result<Vec<SurfacePoint>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read sites file {}", path.display()))?;
    parse_sites(&text, mesh).with_context(|| path.display().to_string())
}

/// What a `--sites` argument names.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum SitesArg<'a> {
    /// That many random sites (see [`random_sites`]).
    Count(usize),
    /// A sites file (see [`parse_sites_file`]).
    File(&'a Path),
}

impl<'a> SitesArg<'a> {
    /// Classifies `arg`: a string of ASCII digits (optionally with a leading `+` or `-`)
    /// is a count, anything else a path. A file whose name is all digits can still be
    /// given as `./123`.
    ///
    /// # Errors
    /// A count of 0, a negative count, or more than [`MAX_RANDOM_SITES`].
    pub(crate) fn parse(arg: &'a str) -> anyhow::Result<Self> {
        let t = arg.trim();
        let digits = t.strip_prefix(['+', '-']).unwrap_or(t);
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return Ok(SitesArg::File(Path::new(arg)));
        }
        anyhow::ensure!(
            !t.starts_with('-'),
            "--sites {arg}: the number of random sites must be at least 1"
        );
        let n: usize = digits.parse().unwrap_or(usize::MAX);
        anyhow::ensure!(
            n >= 1,
            "--sites {arg}: the number of random sites must be at least 1 \
             (or give a sites file of `face,b0,b1,b2` lines)"
        );
        anyhow::ensure!(
            n <= MAX_RANDOM_SITES,
            "--sites {arg}: at most {MAX_RANDOM_SITES} random sites"
        );
        Ok(SitesArg::Count(n))
    }
}

/// The sites a `--sites FILE_OR_COUNT` argument asks for: `seed` is used for a count only.
///
/// # Errors
/// As [`SitesArg::parse`] and [`parse_sites_file`].
pub(crate) fn parse_sites_arg(
    arg: &str,
    mesh: &Mesh,
    geometry: &IntrinsicGeometry,
    seed: u64,
) -> anyhow::Result<Vec<SurfacePoint>> {
    match SitesArg::parse(arg)? {
        SitesArg::Count(n) => Ok(random_sites(mesh, geometry, n, seed)),
        SitesArg::File(path) => parse_sites_file(path, mesh),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use halfedge::FaceId;

    /// The L-shape fixture (a few dozen faces; the line-level rules are tested in
    /// `halfedge::io::sites`, here the file handling and the messages through `icvt`).
    fn mesh() -> Mesh {
        test_support::fixture("l_shape.obj").0
    }

    #[test]
    fn a_sites_file_is_read_with_its_header_comments_and_normalisation() {
        let mesh = mesh();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        std::fs::write(
            &p,
            "face,b0,b1,b2\n\n0,1,0,0\n# comment\n 2 , 0.2, 0.3 ,0.5000000001\n",
        )
        .unwrap();
        let s = parse_sites_file(&p, &mesh).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[1].face, FaceId(2));
        assert!((s[1].bary.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_sites_files_name_the_line_and_problem() {
        let mesh = mesh();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        for (body, line, what) in [
            ("0,1,0,0\n0,x,0,0\n", 2, "not a number"),
            ("0,1,0,0\n\n70000,1,0,0\n", 3, "face 70000 does not exist"),
            ("-1,1,0,0\n", 1, "not a whole number"),
            ("0,1.5,-0.5,0\n", 1, "negative"),
            ("0,NaN,0,0\n", 1, "finite"),
            ("0,inf,0,0\n", 1, "finite"),
            ("0,0.5,0.5,0.1\n", 1, "sum to"),
            ("0,0.5,0.5\n", 1, "4 comma-separated"),
            ("face,b0,b1,b2\nface,b0,b1,b2\n", 2, "not a whole number"),
        ] {
            std::fs::write(&p, body).unwrap();
            let e = format!("{:#}", parse_sites_file(&p, &mesh).unwrap_err());
            assert!(e.contains(&format!("line {line}:")), "{body:?}: {e}");
            assert!(e.contains(what), "{body:?}: {e}");
            assert!(e.contains("s.csv"), "{e}");
        }
        std::fs::write(&p, "face,b0,b1,b2\n\n").unwrap();
        let e = format!("{:#}", parse_sites_file(&p, &mesh).unwrap_err());
        assert!(e.contains("no site"), "{e}");
        let e = format!(
            "{:#}",
            parse_sites_file(&dir.path().join("none"), &mesh).unwrap_err()
        );
        assert!(e.contains("cannot read"), "{e}");
    }

    #[test]
    fn sites_argument_is_a_count_or_a_path() {
        assert_eq!(SitesArg::parse("60").unwrap(), SitesArg::Count(60));
        assert_eq!(SitesArg::parse("+2").unwrap(), SitesArg::Count(2));
        assert_eq!(
            SitesArg::parse("./60").unwrap(),
            SitesArg::File(Path::new("./60"))
        );
        assert_eq!(
            SitesArg::parse("s.csv").unwrap(),
            SitesArg::File(Path::new("s.csv"))
        );
        for bad in ["0", "-3", "10000001", "99999999999999999999999"] {
            assert!(SitesArg::parse(bad).is_err(), "{bad}");
        }
        assert_eq!(
            SitesArg::parse("10000000").unwrap(),
            SitesArg::Count(MAX_RANDOM_SITES)
        );
    }
}
