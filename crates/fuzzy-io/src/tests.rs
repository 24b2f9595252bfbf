//! [`load`]: the size cap, checked while reading.

use super::*;

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("twinworm-fuzzy-io-{}-{name}", std::process::id()))
}

#[test]
fn an_endless_stream_is_refused_without_reading_it() {
    let t = std::time::Instant::now();
    let e = load(std::path::Path::new("/dev/zero")).unwrap_err();
    assert!(matches!(e, LoadError::TooLarge { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "fuzzy system file: /dev/zero is longer than 1048576 bytes: not a fuzzy system"
    );
    assert!(t.elapsed().as_secs_f64() < 2.0, "{:?}", t.elapsed());
}

#[test]
fn a_huge_file_is_refused_and_the_limit_is_exact() {
    // 200 MB (sparse: it costs no disk).
    let big = temp("big.fll");
    std::fs::File::create(&big)
        .and_then(|f| f.set_len(200_000_000))
        .unwrap();
    let e = load(&big).unwrap_err();
    assert!(
        matches!(
            e,
            LoadError::TooLarge {
                limit: MAX_FILE_BYTES,
                ..
            }
        ),
        "{e}"
    );
    // At the limit the file is read (and is no system: only comments), one byte more is not.
    let at = temp("at.fll");
    let text = |n: u64| format!("#{}\n", " ".repeat(n as usize - 2));
    std::fs::write(&at, text(MAX_FILE_BYTES)).unwrap();
    assert!(!matches!(load(&at), Err(LoadError::TooLarge { .. })));
    std::fs::write(&at, text(MAX_FILE_BYTES + 1)).unwrap();
    assert!(matches!(load(&at), Err(LoadError::TooLarge { .. })));
    for p in [big, at] {
        let _ = std::fs::remove_file(p);
    }
}
