//! One module per `quadsim` subcommand.

pub mod model;
pub mod progress;
pub mod run;
pub mod sweep;

/// Writes `text` to standard output. A closed pipe (`quadsim run | head -3`) ends the program
/// quietly with success, as Unix tools do: the reader wants no more, and every file is already
/// written. Any other write error ends it with a message.
pub fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing to standard output: {e}");
        std::process::exit(1);
    }
}

/// `println!` through [`emit`].
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::commands::emit(&format!("{}\n", format_args!($($t)*)))
    };
}
pub(crate) use outln;
