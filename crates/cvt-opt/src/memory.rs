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

#[cfg(test)]
mod tests {
    use super::*;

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
