//! Golden files: whole outputs pinned byte for byte, so that a restructuring
//! shows every change it makes. An intended change is made by rewriting the file
//! (`RAILSTAB_BLESS=1 cargo test --release --workspace golden`) and stating the
//! difference in the commit.

use crate::root;

/// Compares `actual` with the golden file `name` (tests/it/golden/); with
/// `RAILSTAB_BLESS=1` it rewrites the file instead.
fn check(name: &str, actual: &str) {
    let path = root().join("tests/it/golden").join(name);
    if std::env::var_os("RAILSTAB_BLESS").is_some() {
        std::fs::write(&path, actual).expect("write golden file");
        return;
    }
    let expected = std::fs::read_to_string(&path).expect("read golden file");
    if expected != actual {
        let line = expected
            .lines()
            .zip(actual.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(expected.lines().count().min(actual.lines().count()));
        panic!(
            "{name} differs from the golden file from line {} on:\n  golden: {}\n  now:    {}\n(an intended change: RAILSTAB_BLESS=1, and state it in the commit)",
            line + 1,
            expected.lines().nth(line).unwrap_or("<end>"),
            actual.lines().nth(line).unwrap_or("<end>")
        );
    }
}

/// `railstab reproduce --json`, every case, byte for byte (the document
/// `reproduce --json` prints, `reproduce::json_text`, of the cases the chapter
/// snapshot reads too: evaluated once).
#[test]
fn reproduce_json_is_the_golden_file() {
    check(
        "reproduce.json",
        &railstab::report::reproduce::json_text(crate::cases()),
    );
}
