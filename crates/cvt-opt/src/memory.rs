//! The process's memory, for [`crate::Options::max_resident`]: its resident set size and the
//! machine's total memory, read from `/proc` (Linux; `None` elsewhere). No allocator hook:
//! the workspace forbids unsafe code.

/// The `NAME:  VALUE kB` field of a `/proc` status-like file, in bytes.
fn proc_kb_field(path: &str, name: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kb: u64 = line[name.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    kb.checked_mul(1024)
}

/// This process's resident set size in bytes (`VmRSS` of `/proc/self/status`); `None` where
/// it cannot be read.
pub fn resident_bytes() -> Option<u64> {
    proc_kb_field("/proc/self/status", "VmRSS:")
}

/// The machine's total memory in bytes (`MemTotal` of `/proc/meminfo`); `None` where it
/// cannot be read.
pub fn total_memory_bytes() -> Option<u64> {
    proc_kb_field("/proc/meminfo", "MemTotal:")
}

/// Bytes per mesh face in [`estimate_bytes`].
pub const ESTIMATE_BYTES_PER_FACE: u64 = 4_000;
/// Bytes per site in [`estimate_bytes`].
pub const ESTIMATE_BYTES_PER_SITE: u64 = 16_000;
/// Bytes of a run besides its faces and sites in [`estimate_bytes`].
pub const ESTIMATE_BYTES_BASE: u64 = 48 << 20;

/// The peak resident size a remesh of `faces` faces with `sites` sites typically reaches:
/// [`ESTIMATE_BYTES_BASE`] + [`ESTIMATE_BYTES_PER_FACE`] per face +
/// [`ESTIMATE_BYTES_PER_SITE`] per site, the three constants fitted to the peak resident
/// sizes of whole runs on shared meshes of 7k to 1.55M faces and 500 to 20,000 sites
/// (docs/RELIABILITY.md, "Bounded memory", lists them against the estimate). Most of it is
/// one evaluation's kept windows and diagram pieces, held at once. The windows per face
/// vary from mesh to mesh, so a run can take up to about 1.7× this or half of it. Saturates
/// instead of overflowing.
pub fn estimate_bytes(faces: usize, sites: usize) -> u64 {
    ESTIMATE_BYTES_BASE
        .saturating_add((faces as u64).saturating_mul(ESTIMATE_BYTES_PER_FACE))
        .saturating_add((sites as u64).saturating_mul(ESTIMATE_BYTES_PER_SITE))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_grows_with_faces_and_sites_and_saturates() {
        let base = estimate_bytes(0, 0);
        assert_eq!(base, ESTIMATE_BYTES_BASE);
        assert_eq!(
            estimate_bytes(1000, 0) - base,
            1000 * ESTIMATE_BYTES_PER_FACE
        );
        assert_eq!(
            estimate_bytes(0, 1000) - base,
            1000 * ESTIMATE_BYTES_PER_SITE
        );
        assert_eq!(estimate_bytes(usize::MAX, usize::MAX), u64::MAX);
    }

    #[test]
    fn resident_size_is_positive_and_below_the_machine_total_on_linux() {
        if !cfg!(target_os = "linux") {
            eprintln!("skipped: /proc is Linux's");
            return;
        }
        let (rss, total) = (resident_bytes().unwrap(), total_memory_bytes().unwrap());
        assert!(rss > 0 && rss < total, "{rss} of {total}");
        // Touching 64 MiB raises the resident size by about that much.
        // black_box: an optimised build would otherwise drop the unused block.
        let block = std::hint::black_box(vec![1u8; 64 << 20]);
        let after = resident_bytes().unwrap();
        assert!(after >= rss + (48 << 20), "{rss} -> {after}");
        drop(block);
    }
}
