//! The `upright` binary: parse the arguments, run, map failures to exit statuses
//! (0 the run completed, balanced or not; 2 bad input; 1 anything else).

use clap::Parser;

fn main() {
    // A panic is a bug, never the user's fault: say so plainly, without a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("upright: internal error ({info}). This is a bug; please report it with the command you ran.");
    }));
    let cli = upright_cli::args::Cli::parse();
    if let Err(e) = upright_cli::run(&cli) {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
