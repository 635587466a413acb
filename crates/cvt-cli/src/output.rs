//! Standard output that a reader closing it early (`icvt info m.obj --json | head`) ends
//! quietly, with the shell's code for a broken pipe, instead of panicking as `println!` does.

use std::io::{self, Write};

/// Like `println!`, to standard output; a closed pipe exits quietly with code 141.
macro_rules! outln {
    () => {
        $crate::output::line(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::output::line(format_args!($($arg)*))
    };
}

/// The exit code of a command whose standard output was closed early: 128 + SIGPIPE (13),
/// what a shell reports for a program the signal ended.
pub(crate) const BROKEN_PIPE: u8 = 141;

/// Writes one line to standard output (the body of `outln!`).
pub(crate) fn line(args: std::fmt::Arguments<'_>) {
    let mut out = io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        failed(&e);
    }
}

/// Ends the process after a failed write to standard output: quietly with
/// [`BROKEN_PIPE`] when the reader went away, with an error message and code 1 otherwise.
/// Outputs are written to a temporary file and renamed into place, and standard output is
/// only written between outputs, so no half-written output file is left.
pub(crate) fn failed(e: &io::Error) -> ! {
    if e.kind() == io::ErrorKind::BrokenPipe {
        std::process::exit(i32::from(BROKEN_PIPE));
    }
    eprintln!("error: writing to standard output: {e}");
    std::process::exit(1);
}

/// Whether an error came from writing to a reader that went away.
pub(crate) fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<io::Error>()
            .is_some_and(|io| io.kind() == io::ErrorKind::BrokenPipe)
    })
}
