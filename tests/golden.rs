//! Golden outputs of the CLI: snapshots of `reproduce`, `simulate` and `surface`, and the
//! Table 1 of `docs/table1.md` checked against the command that page names.
//!
//! The snapshots live in `tests/snapshots/`. After an intended change of output, review and
//! rewrite them with `INSTA_UPDATE=always cargo test --test integration golden` (insta is
//! built without its default features, so there is no `cargo insta review`); with `CI=true`
//! a mismatch fails instead of writing `.snap.new` files.

use std::{path::PathBuf, process::Command};

/// A fresh path in the temporary directory for this test process.
fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("twinworm-{}-golden-{name}", std::process::id()))
}

/// Runs the CLI, asserts that it succeeded, and returns its stdout (stderr carries timings
/// and is left out of every comparison).
fn stdout_of(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(args)
        .output()
        .expect("the twinworm binary runs");
    assert!(
        out.status.success(),
        "twinworm {} failed ({}): {}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("stdout is UTF-8")
}

#[test]
fn reproduce_of_a_small_plan_prints_and_writes_the_golden_table() {
    let json = temp("reproduce.json");
    let stdout = stdout_of(&[
        "reproduce",
        "--seed",
        "1",
        "--targets",
        "2",
        "--repeats",
        "2",
        "--quiet",
        "--json",
        json.to_str().expect("temp path is UTF-8"),
    ]);
    let written = std::fs::read_to_string(&json).expect("reproduce wrote the JSON file");
    std::fs::remove_file(&json).unwrap();
    // The JSON holds real tables, not just any text: it parses, and each plant's table
    // (rigid and compliant: both by default) holds the 12 rows.
    let value: serde_json::Value = serde_json::from_str(&written).expect("the JSON parses");
    for plant in ["rigid", "compliant"] {
        assert_eq!(
            value[plant]["rows"].as_array().map(Vec::len),
            Some(12),
            "{plant}: {written}"
        );
    }
    insta::assert_snapshot!("reproduce_small_stdout", stdout);
    insta::assert_snapshot!("reproduce_small_json", written);
}

#[test]
fn simulate_with_default_arguments_prints_the_golden_summary() {
    insta::assert_snapshot!("simulate_default_stdout", stdout_of(&["simulate"]));
}

#[test]
fn surface_prints_the_golden_rule_surfaces() {
    insta::assert_snapshot!("surface_stdout", stdout_of(&["surface"]));
}

/// The line of the page that names the Table 1 command, and the start of that command.
const COMMAND_LINE: &str = "`cargo run --release --";

/// The arguments of the Table 1 command a page names (the text between the backticks
/// after `cargo run --release --`) and the ```text block that follows that line.
fn page_table(readme: &str) -> Result<(Vec<String>, String), String> {
    let mut lines = readme.lines();
    let command = lines
        .by_ref()
        .find(|l| l.starts_with(COMMAND_LINE))
        .ok_or(format!(
            "the page has no line starting with {COMMAND_LINE:?}"
        ))?;
    let rest = &command[COMMAND_LINE.len()..];
    let end = rest.find('`').ok_or(format!(
        "the page's command has no closing backtick: {command:?}"
    ))?;
    let args: Vec<String> = rest[..end].split_whitespace().map(String::from).collect();
    if args.is_empty() {
        return Err(format!(
            "the page's command names no subcommand: {command:?}"
        ));
    }
    // The first fence after the command line must open the ```text block of the table.
    let fence = lines
        .by_ref()
        .find(|l| l.trim_start().starts_with("```"))
        .ok_or(format!("the page has no code block after {command:?}"))?;
    if fence.trim() != "```text" {
        return Err(format!(
            "the code block after {command:?} opens with {fence:?}, not ```text"
        ));
    }
    let mut block = String::new();
    for line in lines {
        if line.trim_start().starts_with("```") {
            return Ok((args, block));
        }
        block.push_str(line);
        block.push('\n');
    }
    Err("the page's Table 1 ```text block is not closed".into())
}

/// Compares the page's block with what `command` printed, line by line (trailing
/// whitespace aside: editors strip it from Markdown); the error names the first differing
/// line and gives the text the page should hold.
fn compare_block(readme: &str, actual: &str, command: &str) -> Result<(), String> {
    let readme_lines: Vec<&str> = readme.lines().map(str::trim_end).collect();
    let actual_lines: Vec<&str> = actual.lines().map(str::trim_end).collect();
    let first_difference = readme_lines
        .iter()
        .zip(&actual_lines)
        .position(|(r, a)| r != a);
    let what = match first_difference {
        Some(k) => format!(
            "line {} of the block differs:\n  page:    {}\n  program: {}",
            k + 1,
            readme_lines[k],
            actual_lines[k]
        ),
        None if readme_lines.len() != actual_lines.len() => format!(
            "the block has {} lines, the program prints {}",
            readme_lines.len(),
            actual_lines.len()
        ),
        None => return Ok(()),
    };
    Err(format!(
        "docs/table1.md's Table 1 is not the output of `{command}`: {what}\n\
         The block in docs/table1.md should read:\n```text\n{actual}```"
    ))
}

#[test]
fn the_table_1_page_is_the_output_of_the_command_it_names() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/table1.md"))
        .expect("docs/table1.md is readable");
    let (mut args, block) = page_table(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        block.starts_with("Table 1, simulated"),
        "the page's block after the command is not Table 1:\n{block}"
    );
    if !args.iter().any(|a| a == "--quiet") {
        args.push("--quiet".into());
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let actual = stdout_of(&args);
    let command = format!("twinworm {}", args.join(" "));
    if let Err(e) = compare_block(&block, &actual, &command) {
        panic!("{e}");
    }
}

#[test]
fn the_page_check_reads_the_named_arguments_and_catches_a_changed_line() {
    let readme = "intro\n\
        `cargo run --release -- reproduce --seed 7 --targets 3` (seed 7)\n\
        \n\
        ```text\n\
        Table 1, simulated\n\
        a  1\n\
        \n\
        b  2\n\
        ```\n\
        after\n";
    let (args, block) = page_table(readme).unwrap();
    assert_eq!(args, ["reproduce", "--seed", "7", "--targets", "3"]);
    assert_eq!(block, "Table 1, simulated\na  1\n\nb  2\n");
    assert_eq!(
        compare_block(&block, "Table 1, simulated\na  1  \n\nb  2\n", "c"),
        Ok(())
    );
    let changed =
        compare_block(&block, "Table 1, simulated\na  1\n\nb  3\n", "twinworm x").unwrap_err();
    assert!(
        changed.contains("`twinworm x`: line 4 of the block differs"),
        "{changed}"
    );
    assert!(
        changed.contains("page:    b  2\n  program: b  3"),
        "{changed}"
    );
    assert!(
        changed.ends_with("```text\nTable 1, simulated\na  1\n\nb  3\n```"),
        "{changed}"
    );
    let longer = compare_block(&block, "Table 1, simulated\na  1\n\nb  2\nc\n", "c");
    assert!(
        longer
            .unwrap_err()
            .contains("the block has 4 lines, the program prints 5")
    );
    // A page whose command is not followed by a text block is an error, not a pass.
    let no_block = "`cargo run --release -- reproduce`\n```sh\nls\n```\n";
    assert!(page_table(no_block).unwrap_err().contains("not ```text"));
}
