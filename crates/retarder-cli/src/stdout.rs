//! Standard output that ends quietly when its reader goes away (`retarder study --list | head`).
//!
//! `println!` panics on a closed pipe; these print the same text and, on a broken pipe, remove
//! this run's partial folders and end with status 0, as command-line tools do when `head` has
//! read enough. Any other write error to standard output ends the run with status 1.

use std::io::{self, Write};

/// Like `print!`, on standard output.
macro_rules! out {
    ($($t:tt)*) => { $crate::stdout::write(format_args!($($t)*), false) };
}

/// Like `println!`, on standard output.
macro_rules! outln {
    ($($t:tt)*) => { $crate::stdout::write(format_args!($($t)*), true) };
}

/// Writes `args` (and a newline) to standard output; see the module's doc for the errors.
pub fn write(args: std::fmt::Arguments, newline: bool) {
    let mut o = io::stdout().lock();
    let r = o.write_fmt(args).and_then(|()| if newline { o.write_all(b"\n") } else { Ok(()) });
    if let Err(e) = r {
        drop(o);
        retarder_io::output::remove_partials();
        if e.kind() == io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: standard output: {e}");
        std::process::exit(i32::from(crate::EXIT_RUN));
    }
}
