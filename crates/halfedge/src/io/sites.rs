//! The sites file: surface points as CSV, one `face,b0,b1,b2` line each ([`parse_sites`]).
//!
//! `face` is a 0-based face index in file order and `b0,b1,b2` barycentric coordinates
//! weighting that face's corners in the order the mesh file lists them. An optional header
//! line (the first non-blank line, when it starts with a letter, e.g. `face,b0,b1,b2`),
//! blank lines and lines starting with `#` are ignored. This is the format `icvt` reads
//! with `--sites FILE` and writes with `--sites-out`.

use crate::{FaceId, Mesh, SurfacePoint};

/// How far from 1 the barycentric coordinates of a line may sum before the line is refused
/// (within it they are divided by their sum).
pub const BARY_SUM_TOLERANCE: f64 = 1e-9;

/// What is wrong with one line of a sites file (see [`SitesError::Line`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SiteLineProblem {
    /// The line does not have four comma-separated fields.
    #[error("expected 4 comma-separated fields `face,b0,b1,b2`, found {found}")]
    FieldCount {
        /// Fields found.
        found: usize,
    },
    /// The face field is not a whole number.
    #[error("face index `{field}` is not a whole number")]
    FaceNotANumber {
        /// The field as written.
        field: String,
    },
    /// The face index is past the mesh's faces.
    #[error("face {face} does not exist (the mesh has {faces} faces, 0..{faces})")]
    NoSuchFace {
        /// The index read.
        face: usize,
        /// The mesh's face count.
        faces: usize,
    },
    /// A coordinate field is not a number.
    #[error("barycentric coordinate b{index} `{field}` is not a number")]
    CoordinateNotANumber {
        /// Which coordinate (0, 1 or 2).
        index: usize,
        /// The field as written.
        field: String,
    },
    /// A coordinate is infinite or NaN.
    #[error("barycentric coordinate b{index} is {value} (must be finite)")]
    NonFiniteCoordinate {
        /// Which coordinate (0, 1 or 2).
        index: usize,
        /// The value read.
        value: f64,
    },
    /// A coordinate is negative (beyond rounding, -1e-12).
    #[error("barycentric coordinate b{index} = {value} is negative")]
    NegativeCoordinate {
        /// Which coordinate (0, 1 or 2).
        index: usize,
        /// The value read.
        value: f64,
    },
    /// The coordinates do not sum to 1 within [`BARY_SUM_TOLERANCE`].
    #[error("barycentric coordinates sum to {sum}, not 1 (allowed within {BARY_SUM_TOLERANCE})")]
    BadSum {
        /// Their sum.
        sum: f64,
    },
    /// The point was refused by [`SurfacePoint::new`].
    #[error("not a surface point of the mesh")]
    InvalidPoint(#[source] crate::Error),
}

/// Why a sites file was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SitesError {
    /// A bad line (the first one); the cause is its `problem`.
    #[error("line {line}: `{text}`")]
    Line {
        /// Its 1-based number.
        line: usize,
        /// The line, trimmed.
        text: String,
        /// What is wrong with it.
        #[source]
        problem: SiteLineProblem,
    },
    /// No line holds a site.
    #[error("the sites file holds no site (expected lines `face,b0,b1,b2`)")]
    NoSites,
}

/// The sites of a sites file's `text` on `mesh` (see the module documentation).
///
/// # Errors
/// [`SitesError::Line`] for the first bad line, [`SitesError::NoSites`] when no line holds a
/// site.
pub fn parse_sites(text: &str, mesh: &Mesh) -> Result<Vec<SurfacePoint>, SitesError> {
    let mut sites = Vec::new();
    let mut seen_content = false;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let first = !seen_content;
        seen_content = true;
        if first && line.starts_with(|c: char| c.is_ascii_alphabetic()) {
            continue; // header
        }
        let site = parse_site_line(line, mesh).map_err(|problem| SitesError::Line {
            line: i + 1,
            text: line.to_owned(),
            problem,
        })?;
        sites.push(site);
    }
    if sites.is_empty() {
        return Err(SitesError::NoSites);
    }
    Ok(sites)
}

/// One `face,b0,b1,b2` line.
fn parse_site_line(line: &str, mesh: &Mesh) -> Result<SurfacePoint, SiteLineProblem> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    if fields.len() != 4 {
        return Err(SiteLineProblem::FieldCount {
            found: fields.len(),
        });
    }
    let face: usize = fields[0]
        .parse()
        .map_err(|_| SiteLineProblem::FaceNotANumber {
            field: fields[0].to_owned(),
        })?;
    if face >= mesh.n_faces() {
        return Err(SiteLineProblem::NoSuchFace {
            face,
            faces: mesh.n_faces(),
        });
    }
    let mut bary = [0.0; 3];
    for (index, (b, field)) in bary.iter_mut().zip(&fields[1..]).enumerate() {
        let value: f64 = field
            .parse()
            .map_err(|_| SiteLineProblem::CoordinateNotANumber {
                index,
                field: (*field).to_owned(),
            })?;
        if !value.is_finite() {
            return Err(SiteLineProblem::NonFiniteCoordinate { index, value });
        }
        // The same rounding allowance as `SurfacePoint::new`; clamped to 0 here.
        if value < -1e-12 {
            return Err(SiteLineProblem::NegativeCoordinate { index, value });
        }
        *b = value.max(0.0);
    }
    let sum: f64 = bary.iter().sum();
    if !((sum - 1.0).abs() <= BARY_SUM_TOLERANCE) {
        return Err(SiteLineProblem::BadSum { sum });
    }
    let bary = bary.map(|b| b / sum);
    SurfacePoint::new(mesh, FaceId(face as u32), bary).map_err(SiteLineProblem::InvalidPoint)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TriangleSoup;

    fn square() -> Mesh {
        TriangleSoup::from_positions(
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [1.0, 1.0, 0.0],
                [3.0, 0.0, 0.0],
            ],
            vec![[0, 1, 3], [0, 3, 2], [1, 4, 3]],
        )
        .to_mesh()
        .unwrap()
        .0
    }

    #[test]
    fn sites_text_with_header_blank_lines_comments_and_normalisation() {
        let mesh = square();
        let s = parse_sites(
            "face,b0,b1,b2\n\n0,1,0,0\n# comment\n 2 , 0.2, 0.3 ,0.5000000001\n1,-0,0.5,0.5\n",
            &mesh,
        )
        .unwrap();
        assert_eq!(s.len(), 3);
        assert_eq!(s[0].bary, [1.0, 0.0, 0.0]);
        assert_eq!(s[1].face, FaceId(2));
        assert!((s[1].bary.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_sites_lines_are_typed_errors_with_their_line() {
        let mesh = square();
        let line_problem = |text: &str| match parse_sites(text, &mesh) {
            Err(SitesError::Line { line, problem, .. }) => (line, problem),
            other => panic!("{text:?}: {other:?}"),
        };
        assert_eq!(
            line_problem("0,1,0,0\n\n7,1,0,0\n"),
            (3, SiteLineProblem::NoSuchFace { face: 7, faces: 3 })
        );
        assert_eq!(
            line_problem("0,0.5,0.5\n"),
            (1, SiteLineProblem::FieldCount { found: 3 })
        );
        assert!(matches!(
            line_problem("0,NaN,0,0\n"),
            (1, SiteLineProblem::NonFiniteCoordinate { index: 0, .. })
        ));
        assert!(matches!(
            line_problem("0,1,0,0\n0,1.5,-0.5,0\n"),
            (2, SiteLineProblem::NegativeCoordinate { index: 1, .. })
        ));
        assert!(matches!(
            line_problem("face,b0,b1,b2\nface,b0,b1,b2\n"),
            (2, SiteLineProblem::FaceNotANumber { .. })
        ));
        assert_eq!(
            parse_sites("face,b0,b1,b2\n\n", &mesh),
            Err(SitesError::NoSites)
        );
    }
}
