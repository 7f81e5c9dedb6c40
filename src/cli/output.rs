//! Writing to the terminal when the other end may be gone.
//!
//! Rust ignores SIGPIPE, so a write to a closed pipe (`unweave color list | head -n 1`,
//! `unweave render 2>&1 | head`) returns `ErrorKind::BrokenPipe`, on which `print!` and
//! `eprintln!` panic. We handle the error instead of restoring the default SIGPIPE action: a
//! reader that stops listening to the messages must not kill a render before it writes its
//! image (the output files are the product, the terminal text is a courtesy), and it keeps the
//! binary free of `unsafe` signal calls. Standard output ends quietly at a closed pipe;
//! messages on standard error are dropped when it cannot take them.

use std::io::{ErrorKind, Write};

/// Writes `text` to standard output; a closed pipe ends the output quietly (`Ok`).
///
/// # Errors
/// Any other write error, e.g. a full disk behind a redirection.
pub fn stdout(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != ErrorKind::BrokenPipe => {
            Err(anyhow::Error::new(e).context("writing to standard output"))
        }
        _ => Ok(()),
    }
}

/// `eprintln!` that never panics: the line is dropped when standard error is closed.
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}
pub(crate) use note;
