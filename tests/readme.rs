//! The README stays a newcomer's front door: at most 250 lines, and its library example is
//! `examples/quickstart.rs` as it is (which CI runs).

#![allow(clippy::unwrap_used, clippy::expect_used)]

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[test]
fn the_readme_shows_the_quickstart_example_and_is_short() {
    let readme = std::fs::read_to_string(format!("{ROOT}/README.md")).unwrap();
    assert!(
        readme.lines().count() <= 250,
        "{} lines",
        readme.lines().count()
    );
    let start = readme.find("```rust\n").expect("a Rust example") + "```rust\n".len();
    let end = start + readme[start..].find("```").unwrap();
    let example = std::fs::read_to_string(format!("{ROOT}/examples/quickstart.rs")).unwrap();
    let code: Vec<&str> = example.lines().filter(|l| !l.starts_with("//!")).collect();
    assert_eq!(readme[start..end].trim(), code.join("\n").trim());
    assert!(code.len() <= 30, "the example has {} lines", code.len());
}
