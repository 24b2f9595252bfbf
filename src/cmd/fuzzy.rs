//! `twinworm fuzzy`: fuzzy systems from FIS, FCL and FLL files — evaluate one point, print a
//! surface, convert between the formats, or generate a `no_std` Rust module for a board.

use std::path::PathBuf;

use clap::{Args as ClapArgs, Subcommand};
use twinworm::lab::limits;
use twinworm_fuzzy_io::codegen::Precision;
use twinworm_fuzzy_io::{Model, System};

/// Arguments of `twinworm fuzzy`.
#[derive(ClapArgs, Debug)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Evaluate a system at one point: `--input name=value` per input.
    Eval {
        /// The system (.fis, .fcl or .fll), or `paper` for the paper's two-input system.
        file: String,
        /// `name=value`, one per input.
        #[arg(long = "input", short = 'i', value_name = "NAME=VALUE")]
        inputs: Vec<String>,
    },
    /// Print a system with one or two inputs as a table of its first output (an empty cell:
    /// no rule fired).
    Surface {
        /// The system, or `paper`.
        file: String,
        /// Rows (points of the first input), 1 to 1000.
        #[arg(long, default_value_t = 11, value_parser = super::count_in(&limits::SURFACE_ROWS))]
        rows: usize,
        /// Columns (points of the second input), 1 to 1000.
        #[arg(long, default_value_t = 11, value_parser = super::count_in(&limits::SURFACE_COLUMNS))]
        columns: usize,
    },
    /// Convert a system to another format, chosen by the extension of OUT.
    Convert {
        /// The system, or `paper`.
        input: String,
        /// Where to write it (.fis, .fcl or .fll).
        output: PathBuf,
    },
    /// Print a `no_std` Rust module with the system as `static` tables and `evaluate`.
    Codegen {
        /// The system, or `paper`.
        file: String,
        /// The number type of the tables and of `evaluate`: `f64` (the same bits as the
        /// file's system) or `f32` (each number rounded to the nearest `f32`, for a board
        /// with a single-precision FPU).
        #[arg(long = "float", value_enum, default_value_t = Float::F64)]
        float: Float,
    },
}

/// The `--float` of `fuzzy codegen`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Float {
    /// `f64`.
    F64,
    /// `f32`.
    F32,
}

fn open(file: &str) -> Result<System, Box<dyn std::error::Error>> {
    if file == "paper" {
        return Ok(System::new(twinworm_fuzzy_io::fixed::paper_two_input())?);
    }
    Ok(twinworm_fuzzy_io::load(std::path::Path::new(file))?)
}

fn show(v: Option<f64>) -> String {
    v.map_or_else(|| "none".to_string(), |y| format!("{y}"))
}

fn inputs(m: &Model, given: &[String]) -> Result<Vec<f64>, String> {
    let mut x = vec![None; m.inputs.len()];
    for g in given {
        let (name, value) = g
            .split_once('=')
            .ok_or_else(|| format!("`{g}`: expected NAME=VALUE"))?;
        let k = m
            .inputs
            .iter()
            .position(|v| v.name == name)
            .ok_or_else(|| format!("`{name}` is not an input (inputs: {})", names(m)))?;
        // The readers' one number rule: `inf`, `nan` and `1e999` are not input values.
        x[k] = Some(
            twinworm_fuzzy_io::number(value.trim())
                .ok_or_else(|| format!("`{g}`: `{value}` is not a finite decimal number"))?,
        );
    }
    x.iter()
        .zip(&m.inputs)
        .map(|(v, d)| v.ok_or_else(|| format!("missing --input {}=VALUE", d.name)))
        .collect()
}

fn names(m: &Model) -> String {
    m.inputs
        .iter()
        .map(|v| v.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Point `k` of `n` evenly spaced over `[lo, hi]`, both ends included (`hi − lo` is finite
/// for a valid system; the fraction is taken first so that the product cannot overflow).
fn grid(lo: f64, hi: f64, n: usize, k: usize) -> f64 {
    if n <= 1 {
        lo
    } else if k + 1 >= n {
        hi
    } else {
        lo + (hi - lo) * (k as f64 / (n - 1) as f64)
    }
}

/// `x` with `decimals` decimals, or in exponent form (`decimals` digits after the point)
/// when it is below 1e-3 or from 1e6 on in magnitude, so that every label and cell stays a
/// few characters wide.
fn number(x: f64, decimals: usize) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.decimals$e}")
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> super::Result {
    match args.command {
        Command::Eval {
            file,
            inputs: given,
        } => {
            let s = open(&file)?;
            let x = inputs(s.model(), &given)?;
            for (v, y) in s.model().outputs.iter().zip(s.evaluate(&x)) {
                println!("{} = {}", v.name, show(y));
            }
        }
        Command::Surface {
            file,
            rows,
            columns,
        } => {
            let s = open(&file)?;
            let m = s.model();
            let out = m.outputs.first().ok_or("the system has no output")?;
            match m.inputs.as_slice() {
                [a] => {
                    println!("{:>12} {:>12}", a.name, out.name);
                    for i in 0..rows {
                        let x = grid(a.range.0, a.range.1, rows, i);
                        println!(
                            "{:>12} {:>12}",
                            number(x, 4),
                            s.evaluate(&[x])[0].map_or(String::new(), |y| number(y, 4))
                        );
                    }
                }
                [a, b] => {
                    print!("{:>10}", format!("{}\\{}", a.name, b.name));
                    for j in 0..columns {
                        print!(" {:>9}", number(grid(b.range.0, b.range.1, columns, j), 3));
                    }
                    println!();
                    for i in 0..rows {
                        let x = grid(a.range.0, a.range.1, rows, i);
                        print!("{:>10}", number(x, 3));
                        for j in 0..columns {
                            let y = s.evaluate(&[x, grid(b.range.0, b.range.1, columns, j)])[0];
                            print!(" {:>9}", y.map_or(String::new(), |y| number(y, 4)));
                        }
                        println!();
                    }
                }
                _ => return Err("surface needs a system with one or two inputs".into()),
            }
        }
        Command::Convert { input, output } => {
            let s = open(&input)?;
            let text = twinworm_fuzzy_io::to_text(s.model(), &output)?;
            super::write_output("convert", &output, text)?;
        }
        Command::Codegen { file, float } => {
            let s = open(&file)?;
            let name = if s.model().name.is_empty() {
                file.clone()
            } else {
                s.model().name.clone()
            };
            let module = twinworm_fuzzy_io::codegen::rust_in(
                &s,
                &format!("The fuzzy system `{name}`."),
                match float {
                    Float::F64 => Precision::F64,
                    Float::F32 => Precision::F32,
                },
            )
            .map_err(|e| format!("{file}: {e}"))?;
            print!("{module}");
        }
    }
    Ok(())
}
