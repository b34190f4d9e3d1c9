//! `hsmc`: run, compare and configure the paper's controllers.
//!
//! `args` declares the command line, `commands/` holds one file per
//! subcommand, `exit` the exit codes and the one-line error handling.

#[macro_use]
mod exit;
mod args;
mod commands;
mod ulog;

use args::{Cli, Command};
use clap::Parser;
use exit::{finish, one_line, UsageError, EXIT_USAGE};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    err!("{}", e.render());
                } else {
                    out!("{}", e.render().to_string().trim_end());
                }
                return ExitCode::from(finish(
                    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                        EXIT_USAGE
                    } else {
                        0
                    },
                ));
            }
            err!(
                "error: {}",
                hsmc_sim::error::tidy_message(one_line(&e).trim_start_matches("error: "))
            );
            return ExitCode::from(EXIT_USAGE);
        }
    };
    hsmc_sim::sim::lanes::set_enabled(!cli.no_simd);
    // Ctrl-C, SIGTERM and SIGHUP: the temporary files of outputs not yet in
    // place and the lock files go; finished outputs and a batch's
    // OUT.partial (for --resume) stay.
    let _ = ctrlc::set_handler(|| {
        hsmc_sim::output::remove_temporaries();
        eprintln!(
            "interrupted: temporary files removed (a batch's OUT.partial is kept for --resume)"
        );
        std::process::exit(130);
    });
    let res = match &cli.command {
        Command::Run(a) => commands::cmd_run(a),
        Command::Compare(a) => commands::cmd_compare(a),
        Command::Config(a) => commands::cmd_config(a),
        Command::Reproduce(a) => commands::cmd_reproduce(a),
        Command::Plot(a) => commands::cmd_plot(a),
        Command::Report(a) => commands::cmd_report(a),
        Command::Montecarlo(a) => commands::cmd_montecarlo(a),
        Command::McSummary(a) => commands::cmd_mc_summary(a),
        Command::Merge(a) => commands::cmd_merge(a),
        Command::Bench(a) => commands::cmd_bench(a),
        Command::Faults(a) => commands::cmd_faults(a),
        Command::Tune(a) => commands::cmd_tune(a),
        Command::Leaderboard(a) => commands::cmd_leaderboard(a),
        Command::Estimate(a) => commands::cmd_estimate(a),
    };
    let code = match res {
        Ok(code) => code,
        Err(e) => {
            let code = if e.is::<UsageError>() { EXIT_USAGE } else { 1 };
            err!(
                "error: {}",
                hsmc_sim::error::tidy_message(&format!("{e:#}"))
            );
            code
        }
    };
    ExitCode::from(finish(code))
}
