//! The board's side of the link on arbitrary input: a line that carries garbage, truncated,
//! corrupted and oversized frames, and well-framed payloads that are not requests (the input
//! chooses, chunk by chunk, raw bytes or a payload framed with its correct CRC, so that the
//! fuzzer reaches the request decoder and every handler, not only the CRC). The control half
//! ticks between chunks on the simulated table. The host's decoder of the board's messages
//! and sample batches reads the same payloads.
//!
//! Properties: no panic, no abort, no hang; the board answers only with frames whose CRC
//! holds and that decode as messages; every frame the decoder hands out had a correct CRC.
#![no_main]

use libfuzzer_sys::fuzz_target;
use twinworm_link::{
    board::{Control, Link, Port, Queues, Shared, Table, sim::SimTable},
    frame::{self, Decoder, Fed, MAX_FRAME, MAX_PAYLOAD},
    samples::BatchReader,
    settings::Settings,
    wire::{Capabilities, Event, Float, Message, Source},
};

/// The line: what the fuzzer sends in, what the board sends out.
struct Line {
    input: Vec<u8>,
    at: usize,
    output: Vec<u8>,
}

impl Port for Line {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        let n = buf.len().min(self.input.len() - self.at);
        buf[..n].copy_from_slice(&self.input[self.at..self.at + n]);
        self.at += n;
        n
    }
    fn write(&mut self, bytes: &[u8]) -> usize {
        self.output.extend_from_slice(bytes);
        bytes.len()
    }
}

fn host_reads(payload: &[u8]) {
    if let Ok(Message::Event(Event::Samples(batch))) = postcard::from_bytes::<Message<'_>>(payload)
    {
        for s in BatchReader::new(&batch) {
            if s.is_err() {
                break;
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let caps = Capabilities {
        float: Float::F32,
        period_ns: 1_000_000,
        counts_per_rev: 200_000,
        motor_counts_per_rev: 0,
        torque_limit: 180.0,
        simulated: true,
        sample_capacity: 63,
    };
    let mut table = Table::new();
    let shared = Shared::new();
    let mut queues = Queues::<64>::new();
    let (c, l) = queues.split();
    let Ok(hw) = SimTable::rigid(twinworm_plant::Params::default(), 1) else {
        return;
    };
    let mut control = Control::new(hw, &caps, Settings::default(), c, &shared);
    let mut link = Link::new(
        "fuzz",
        caps,
        (Settings::default(), Source::Defaults),
        l,
        &shared,
        &mut table,
    );
    let mut line = Line {
        input: Vec::new(),
        at: 0,
        output: Vec::new(),
    };
    let mut scratch = vec![0u8; MAX_PAYLOAD + frame::CRC_LEN];
    let mut framed = vec![0u8; MAX_FRAME];
    let mut rest = data;
    while let Some((&head, tail)) = rest.split_first() {
        let len = usize::from(head >> 1).min(tail.len());
        let (chunk, next) = tail.split_at(len);
        rest = next;
        if head & 1 == 1 {
            host_reads(chunk);
            if let Ok(n) = frame::encode(chunk, &mut scratch, &mut framed) {
                line.input.extend_from_slice(&framed[..n]);
            }
        } else {
            line.input.extend_from_slice(chunk);
        }
        for _ in 0..4 {
            link.poll(&mut line);
            control.tick();
        }
    }
    for _ in 0..64 {
        link.poll(&mut line);
        control.tick();
    }
    // Everything the board said is well framed and decodes.
    let mut decoder = Decoder::new();
    for &b in &line.output {
        match decoder.feed(b) {
            Fed::Frame(payload) => {
                assert!(
                    postcard::from_bytes::<Message<'_>>(payload).is_ok(),
                    "an undecodable message"
                );
                host_reads(payload);
            }
            Fed::Rejected(why) => panic!("the board sent a bad frame: {why:?}"),
            Fed::Pending => {}
        }
    }
});
