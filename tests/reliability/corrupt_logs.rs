//! Corrupted and truncated MCAP logs: every single-bit flip over a sample chunk and cuts at
//! many offsets read in-process without a panic, keep what precedes the damage, and say
//! where it is; the CLI reports them without dying.

use super::{cli, stderr, temp};
use twinworm::mcap::read::{ReadError, Recording};

/// A log written by `twinworm simulate --mcap` (one move of 1,500 ticks).
fn simulated_log(name: &str) -> Vec<u8> {
    let path = temp(&format!("{name}.mcap"));
    let out = cli(&["simulate", "--mcap", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    bytes
}

/// The top-level records after the magic: `(offset, opcode, total length)`, up to the
/// data-end record, parsed independently of the reader under test.
fn records(bytes: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() {
        let op = bytes[at];
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, op, 9 + len));
        if op == 0x0F {
            break;
        }
        at += 9 + len;
    }
    out
}

/// The reader's verdict on `bytes`, which must be a prefix of `full`'s samples and moves.
fn check_prefix(bytes: &[u8], full: &Recording, what: &str) -> Option<Recording> {
    match Recording::from_bytes(bytes) {
        Ok(log) => {
            let n = log.samples.len();
            assert!(n <= full.samples.len(), "{what}");
            assert_eq!(log.samples[..], full.samples[..n], "{what}");
            assert_eq!(log.moves[..], full.moves[..log.moves.len()], "{what}");
            if let Some(why) = &log.truncated {
                assert!(why.starts_with("at byte "), "{what}: {why}");
                assert!(log.scan.damage_offset.is_some(), "{what}");
            }
            Some(log)
        }
        // A flip in the magic: named as such.
        Err(ReadError::NotMcap(why)) => {
            assert!(!why.is_empty(), "{what}");
            None
        }
        Err(e) => panic!("{what}: unexpected error {e}"),
    }
}

#[test]
fn every_bit_flip_over_a_sample_chunk_is_reported_or_harmless() {
    let bytes = simulated_log("flips");
    let full = Recording::from_bytes(&bytes).unwrap();
    assert_eq!(full.truncated, None);
    assert_eq!(full.samples.len(), 1500);
    let chunks: Vec<_> = records(&bytes)
        .into_iter()
        .filter(|r| r.1 == 0x06)
        .collect();
    // The configuration's chunk, then the move's samples and summary.
    assert!(chunks.len() >= 2, "{chunks:?}");
    let (start, _, len) = chunks[1];
    let mut flips = 0;
    let mut damaged = 0;
    // Every bit of the record header and chunk fields (opcode, lengths, times, size, CRC,
    // compression, records length), then every bit of 60 bytes spread over the payload.
    let header = 9 + 8 + 8 + 8 + 4 + 4 + 4 + 8;
    let spread = (0..60).map(|i| start + header + i * (len - header) / 60);
    for at in (start..start + header).chain(spread) {
        for bit in 0..8 {
            let mut b = bytes.clone();
            b[at] ^= 1 << bit;
            let what = format!("bit {bit} of byte {at}");
            let log = check_prefix(&b, &full, &what).unwrap();
            flips += 1;
            if log.truncated.is_some() {
                damaged += 1;
                // Nothing of the damaged chunk is trusted, everything before it is kept:
                // the configuration message of the first chunk.
                assert!(log.config.is_some(), "{what}");
            } else {
                // A flip that is not reported changed nothing a reader sees (the chunk's
                // start and end times are the only unchecked fields).
                assert_eq!(log.samples, full.samples, "{what}: silently lost samples");
                assert_eq!(log.moves, full.moves, "{what}");
            }
        }
    }
    assert!(flips >= 400, "{flips}");
    // Every bit but the 128 of the two time fields is detected.
    assert!(
        damaged >= flips - 128,
        "{damaged} of {flips} flips detected"
    );
}

#[test]
fn the_flip_that_used_to_abort_is_reported_with_its_offset() {
    let bytes = simulated_log("abort");
    let (start, _, _) = records(&bytes)
        .into_iter()
        .filter(|r| r.1 == 0x06)
        .nth(1)
        .unwrap();
    // The chunk's uncompressed size, its top byte: 2^56 and more bytes claimed.
    let at = start + 9 + 16 + 7;
    let mut b = bytes.clone();
    b[at] ^= 0x02;
    let log = Recording::from_bytes(&b).unwrap();
    let why = log.truncated.unwrap();
    assert_eq!(log.scan.damage_offset, Some(start as u64));
    assert!(why.contains(&format!("at byte {start}")), "{why}");
    assert!(why.contains("uncompressed bytes"), "{why}");
    assert!(log.samples.is_empty());
}

#[test]
fn truncations_at_many_offsets_keep_a_prefix_and_say_so() {
    let bytes = simulated_log("cuts");
    let full = Recording::from_bytes(&bytes).unwrap();
    let mut cuts = 0;
    for cut in (0..200).chain((200..bytes.len()).step_by(61)) {
        let what = format!("cut at {cut}");
        if let Some(log) = check_prefix(&bytes[..cut], &full, &what) {
            assert!(log.truncated.is_some(), "{what}");
            cuts += 1;
        } else {
            assert!(cut < 8, "{what}");
        }
    }
    assert!(cuts > 200, "{cuts}");
}

#[test]
fn inspect_reports_damage_and_survives_every_flip_of_a_chunk_header() {
    let bytes = simulated_log("inspect");
    let (start, _, _) = records(&bytes)
        .into_iter()
        .filter(|r| r.1 == 0x06)
        .nth(1)
        .unwrap();
    let path = temp("flipped.mcap");
    for at in start..start + 57 {
        let mut b = bytes.clone();
        b[at] ^= 0x02;
        std::fs::write(&path, &b).unwrap();
        let out = cli(&["inspect", path.to_str().unwrap()]);
        let text = String::from_utf8_lossy(&out.stdout);
        // Exit 0 with a report (the damage named, or nothing lost), never a signal.
        assert_eq!(out.status.code(), Some(0), "byte {at}: {}", stderr(&out));
        if text.contains("TRUNCATED") {
            assert!(text.contains("at byte"), "{text}");
        }
    }
    let _ = std::fs::remove_file(&path);
}

#[test]
fn inspect_refuses_an_endless_stream_at_once() {
    let out = cli(&["inspect", "/dev/zero"]);
    super::assert_refused(&out, &["/dev/zero", "not an MCAP file"]);
}

#[test]
fn a_cut_identification_log_is_identified_with_a_warning() {
    let log = temp("identify.mcap");
    let model = temp("identify.toml");
    let out = cli(&[
        "identify",
        "--mcap",
        log.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let bytes = std::fs::read(&log).unwrap();
    // Without its footer and summary: every period is there, the file is incomplete.
    let cut = temp("identify-cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 100]).unwrap();
    let again = temp("identify-again.toml");
    let out = cli(&[
        "identify",
        "--from-mcap",
        cut.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    let text = stderr(&out);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("warning:"), "{text}");
    assert!(text.contains("the log is incomplete (at byte"), "{text}");
    // The intact log identifies without one.
    let out = cli(&[
        "identify",
        "--from-mcap",
        log.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(!stderr(&out).contains("warning:"), "{}", stderr(&out));
    for p in [log, model, cut, again] {
        let _ = std::fs::remove_file(p);
    }
}
