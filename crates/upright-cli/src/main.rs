//! The `upright` binary: parse the arguments, run, map failures to exit statuses
//! (0 the run completed, balanced or not; 2 bad input; 1 anything else).

use clap::Parser;
use upright_cli::errln;

fn main() {
    // A panic is a bug, never the user's fault: say so plainly, without a backtrace.
    std::panic::set_hook(Box::new(|info| {
        errln!("upright: internal error ({info}). This is a bug; please report it with the command you ran.");
    }));
    let cli = match upright_cli::args::Cli::try_parse() {
        Ok(cli) => cli,
        // Help, version and usage errors; `--help > /dev/full` is a failure too.
        Err(e) => {
            let code = e.exit_code();
            if let Err(io) = e.print() {
                if let Err(e) = upright_cli::output::streams::stdout_error(io) {
                    errln!("error: {e}");
                    std::process::exit(1);
                }
            }
            std::process::exit(code);
        }
    };
    if let Err(e) = upright_cli::run(&cli) {
        errln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
