//! `baker`: the command line of the translucent project.

use clap::{Parser, Subcommand};

/// Bakes, checks and measures the tables and models of the `translucent` kernel.
///
/// Lengths are in mean free paths; η = n_inside / n_outside; the medium is z < 0 with the
/// normal +z pointing out.
#[derive(Parser)]
#[command(name = "baker", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print each optical primitive of the kernel for a few inputs, and its worst error against
    /// the f64 reference over a dense sweep of its domain.
    Primitives,
}

fn main() {
    let cli = Cli::parse();
    match cli.command {
        Command::Primitives => primitives(),
    }
}

fn primitives() {
    use translucent as k;
    println!("Henyey-Greenstein p(cos, g) [1/sr]");
    println!(
        "{:>8} {:>12} {:>12} {:>12} {:>12}",
        "g", "cos=-1", "cos=0", "cos=0.5", "cos=1"
    );
    for g in [-0.9f32, -0.5, 0.0, 0.3, 0.9, 0.99] {
        print!("{g:>8}");
        for c in [-1.0f32, 0.0, 0.5, 1.0] {
            print!(" {:>12.6e}", k::henyey_greenstein(c, g));
        }
        println!();
    }
    println!("\nFresnel reflectance F(cos_i, eta)");
    println!(
        "{:>8} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "eta", "0 deg", "30 deg", "60 deg", "80 deg", "89.9 deg"
    );
    for eta in [1.0f32, 1.3, 1.5, 1.0 / 1.3] {
        print!("{eta:>8.4}");
        for deg in [0.0f32, 30.0, 60.0, 80.0, 89.9] {
            print!(
                " {:>10.6}",
                k::fresnel_dielectric(deg.to_radians().cos(), eta)
            );
        }
        println!();
    }
    println!("\nWorst error against the f64 reference");
    println!(
        "{:<44} {:>9} {:>11} {:>9} {:>9}  at",
        "primitive", "metric", "worst", "target", "points"
    );
    let mut failed = false;
    for r in baker::accuracy::primitive_errors() {
        let ok = r.worst <= r.target;
        failed |= !ok;
        println!(
            "{:<44} {:>9} {:>11.3e} {:>9.0e} {:>9}  {}{}",
            r.name,
            r.metric,
            r.worst,
            r.target,
            r.points,
            r.at,
            if ok { "" } else { "  ABOVE TARGET" }
        );
    }
    if failed {
        std::process::exit(1);
    }
}
